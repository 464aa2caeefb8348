#!/usr/bin/env bash
# Installs gisim under a scratch prefix and checks that the installed gisim works from an unrelated
# folder with no gisim environment variable set, that no installed program names the source or
# build tree, and that the man page and bash completion are installed as the installed gisim makes them.
#   tests/install_check.sh CMAKE BUILD_DIR SOURCE_DIR SCRATCH [quick|default-job]
# quick (the fast suite): validates the installed default job (its scenario, platform and the paper's
# tables, found under share/gisim) and runs a 2 x 2-cell version of it, compared with a 2 x 2 cut of
# the installed paper tables, through the installed frame-cycle program.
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
for f in "$prefix/bin/gisim" "$prefix"/libexec/gisim/*; do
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
echo "install_check: the installed gisim validated the default job and ran a 2 x 2-cell version from $scratch/elsewhere"
