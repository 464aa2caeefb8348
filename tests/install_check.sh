#!/usr/bin/env bash
# Installs gisim under a scratch prefix and checks that the installed gisim works from an unrelated
# folder with no gisim environment variable set, that no installed program names the source or
# build tree, and that the man page and bash completion are installed as the installed gisim makes them.
#   tests/install_check.sh CMAKE BUILD_DIR SOURCE_DIR SCRATCH [quick|default-job]
# quick (the fast suite): validates the installed default job (its scenario, platform and the paper's
# tables, found under share/gisim) and runs a 2 x 2-cell version of it, compared with a 2 x 2 cut of
# the installed paper tables, through the installed frame-cycle program.
#   Then the installed tools: there, beside their shared module and not the developer scripts; run
#   from an empty folder with GISIM unset, compare_designs.py (its tiny grid, one design) and the
#   shell tools' locate_gisim find the installed gisim, whose --help says where the tools are.
# default-job (labelled slow): runs the installed default job itself, `gisim run` with no scenario.
set -euo pipefail
cmake=$1 build=$2 source=$3 scratch=$4 mode=${5:-quick}
rm -rf "$scratch"
mkdir -p "$scratch/elsewhere"
"$cmake" --install "$build" --prefix "$scratch/prefix" > "$scratch/install.log"
prefix=$scratch/prefix
data=$prefix/share/gisim
for f in "$prefix/bin/gisim" "$prefix/libexec/gisim/gisim_cycle_smpi.so" "$data/scenarios/paper_vm_sweep.json" \
         "$data/platforms/vm_alpha_calibrated.json" "$data/scenarios/paper/table6_ms.csv"; do
  [ -e "$f" ] || { echo "install_check: $f was not installed"; exit 1; }
done
tools=$data/tools
for f in "$tools/compare_designs.py" "$tools/slurm_shards.sh" "$tools/read_photon_map.py" "$tools/plot_paper_tables.py" \
         "$tools/gisim_tools/locate.py" "$tools/gisim_tools/cli.py" "$tools/lib/locate_gisim.sh" "$tools/requirements.txt"; do
  [ -e "$f" ] || { echo "install_check: $f was not installed"; exit 1; }
done
for f in build.sh check_format.sh update_golden.sh sanitize_tests.sh; do
  [ ! -e "$tools/$f" ] || { echo "install_check: the developer script $f was installed"; exit 1; }
done
for f in "$prefix/bin/gisim" "$prefix"/libexec/gisim/* $(find "$tools" -type f); do
  for tree in "$(realpath "$source")" "$(realpath "$build")"; do
    if grep -q -a -F "$tree" "$f"; then echo "install_check: $f names $tree"; exit 1; fi
  done
done
cd "$scratch/elsewhere"
installed_gisim() { env -u GISIM_DATA_DIR -u GISIM_CYCLE_SMPI -u GISIM_CYCLE_MPICH "$prefix/bin/gisim" "$@"; }
# The man page and the bash completion, installed as the installed gisim makes them.
man_page=$prefix/share/man/man1/gisim.1 completion=$prefix/share/bash-completion/completions/gisim
[ -s "$man_page" ] && cmp -s <(installed_gisim man-page) "$man_page" ||
  { echo "install_check: $man_page is missing or differs from gisim man-page"; exit 1; }
[ -s "$completion" ] && cmp -s <(installed_gisim completion bash) "$completion" ||
  { echo "install_check: $completion is missing or differs from gisim completion bash"; exit 1; }
expect_results() {  # FOLDER
  [ -s "$1/cells.csv" ] || { echo "install_check: no $1/cells.csv"; exit 1; }
  [ -s "$1/comparison.md" ] || { echo "install_check: no comparison with the paper in $1"; exit 1; }
}
if [ "$mode" = default-job ]; then
  installed_gisim run
  expect_results results/runs/paper_vm_sweep
  echo "install_check: the installed gisim ran the default job from $scratch/elsewhere"
  exit 0
fi
installed_gisim validate "$data/scenarios/paper_vm_sweep.json"
# The paper's tables cut to the tiny sweep's grid: 1,000 and 2,000 photons on 1 and 2 slaves.
for table in table5_fps table6_ms; do
  head -n 3 "$data/scenarios/paper/$table.csv" | cut -d, -f1-3 > "$table.csv"
done
cat > tiny_default_job.json <<EOF
{
  "name": "tiny_default_job",
  "platform": "$data/platforms/vm_alpha_calibrated.json",
  "cycle": {"traffic": "worst_case", "variant": "blocking", "bounce_limit": 3, "frames": 2},
  "sweep": {"machines": [1, 2], "photons": [1000, 2000]},
  "compare": {"table5_fps": "table5_fps.csv", "table6_ms": "table6_ms.csv"}
}
EOF
installed_gisim run tiny_default_job.json
expect_results results/runs/tiny_default_job
[ "$(wc -l < results/runs/tiny_default_job/cells.csv)" -eq 5 ] || { echo "install_check: cells.csv has not 4 cells"; exit 1; }
# The installed plotting module (share/gisim/tools/plot_results.py): report.html always; the plots
# where the interpreter gisim picks has matplotlib.
[ -s results/runs/tiny_default_job/report.html ] || { echo "install_check: no report.html"; exit 1; }
if /usr/bin/python3 -c "import matplotlib" 2>/dev/null && [ -z "${GISIM_PYTHON:-}" ]; then
  [ -s results/runs/tiny_default_job/scaling.png ] ||
    { echo "install_check: the installed gisim drew no scaling.png though /usr/bin/python3 has matplotlib"; exit 1; }
fi
mkdir "$scratch/empty" && cd "$scratch/empty"
found=$(env -u GISIM bash -c ". '$tools/lib/locate_gisim.sh' && locate_gisim install_check")
[ "$found" = "$prefix/bin/gisim" ] || { echo "install_check: the installed tools find '$found', not $prefix/bin/gisim"; exit 1; }
# Under the interpreter the tool tests use (tests/tools/tool_test_lib.sh): the tool needs matplotlib,
# which `python3` on PATH may lack.
env -u GISIM -u GISIM_DATA_DIR -u GISIM_CYCLE_SMPI -u GISIM_CYCLE_MPICH \
  "${GISIM_TEST_PYTHON:-/usr/bin/python3}" "$tools/compare_designs.py" --grid tiny --designs master_blocking --out designs
tr -d '\r' < designs/designs.csv | grep -q '^master_blocking,cornell_mirror_glass,vm_alpha_calibrated,2,1000,.*,ok$' ||
  { echo "install_check: the installed compare_designs.py gave no ok row:"; cat designs/designs.csv; exit 1; }
installed_gisim --help | grep -qF "../share/gisim/tools beside bin/gisim" ||
  { echo "install_check: gisim --help does not say where the tools are"; exit 1; }
echo "install_check: the installed gisim validated the default job and ran a 2 x 2-cell version from $scratch/elsewhere;" \
  "the installed compare_designs.py ran it from $scratch/empty"
