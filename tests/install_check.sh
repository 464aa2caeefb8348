#!/usr/bin/env bash
# Installs gisim under a scratch prefix and checks that the installed gisim works from an unrelated
# folder with no gisim environment variable set, that no installed program names the source or
# build tree, and that the man page and bash completion are installed as the installed gisim makes them.
#   tests/install_check.sh CMAKE BUILD_DIR SOURCE_DIR SCRATCH [quick|default-job|user]
# quick (the fast suite): validates the installed default job (its scenario, platform and the paper's
# tables, found under share/gisim) and runs a 2 x 2-cell version of it, compared with a 2 x 2 cut of
# the installed paper tables, through the installed frame-cycle program.
#   Then the installed tools: there, beside their shared module and not the developer scripts; run
#   from an empty folder with GISIM unset, compare_designs.py (its tiny grid, one design) and the
#   shell tools' locate_gisim find the installed gisim, whose --help says where the tools are.
# default-job (labelled slow): runs the installed default job itself, `gisim run` with no scenario.
# user: as a user who is not root (nobody, through setpriv) in an empty folder of its own, with no
#   gisim variable set: `gisim run` of a shipped scenario named by its data path (4 cells, ~1 s),
#   `gisim validate`, `gisim render` of another, an installed tool on the map it wrote, and the installed Python package
#   (run, load, photon map, query); then checks that nothing under PREFIX changed. Exit 77 (skipped,
#   saying why) when not run as root, who alone can become another user.
set -euo pipefail
cmake=$1 build=$2 source=$3 scratch=$4 mode=${5:-quick}
if [ "$mode" = user ] && [ "$(id -u)" -ne 0 ]; then
  echo "SKIP: install_check user: runs as root, to become a user who is not (nobody); this is uid $(id -u)"
  exit 77
fi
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
for f in "$tools/compare_designs.py" "$tools/scale_designs.py" "$tools/slurm_shards.sh" "$tools/read_photon_map.py" "$tools/plot_paper_tables.py" \
         "$tools/gisim_tools/locate.py" "$tools/gisim_tools/cli.py" "$tools/lib/locate_gisim.sh" "$tools/requirements.txt" \
         "$data/python/gisim/__init__.py" "$data/python/gisim/_locate.py"; do
  [ -e "$f" ] || { echo "install_check: $f was not installed"; exit 1; }
done
for f in build.sh check_format.sh update_golden.sh sanitize_tests.sh; do
  [ ! -e "$tools/$f" ] || { echo "install_check: the developer script $f was installed"; exit 1; }
done
for f in "$prefix/bin/gisim" "$prefix"/libexec/gisim/* $(find "$tools" "$data/python" -type f); do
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
if [ "$mode" = user ]; then
  # The user's own empty folder; everything else (the prefix) stays root's, as under /usr/local.
  home=$scratch/home
  mkdir -p "$home/empty"
  chown -R nobody "$home"
  chmod -R go+rX "$prefix"
  listing() { find "$prefix" -printf '%p %s %T@ %m\n' | sort; }
  listing > "$scratch/prefix.before"
  as_user() {  # COMMAND...: as nobody, in $home/empty, with a plain environment
    (cd "$home/empty" && env -i HOME="$home" PATH=/usr/bin:/bin LANG=C.UTF-8 \
      setpriv --reuid=nobody --regid=nogroup --clear-groups "$@")
  }
  as_user id -un | grep -qx nobody || { echo "install_check: setpriv did not make the user nobody"; exit 1; }
  as_user "$prefix/bin/gisim" validate scenarios/paper_vm_sweep.json
  as_user "$prefix/bin/gisim" render scenarios/analytic_caustic.json --photons 2000 --out caustic.png
  [ -s "$home/empty/caustic.png" ] || { echo "install_check: the user's render wrote no caustic.png"; exit 1; }
  as_user "$prefix/bin/gisim" run scenarios/analytic_point_plane.json
  run=$home/empty/results/runs/analytic_point_plane
  hits=$run/photon_maps/cell0.hits
  [ -s "$hits" ] || { echo "install_check: the user's run wrote no $hits: $(ls -R "$home/empty" 2>&1)"; exit 1; }
  as_user "$tools/read_photon_map.py" "$hits" | grep -q " hits from 10000 emitted photons" ||
    { echo "install_check: the installed read_photon_map.py did not read $hits as the user"; exit 1; }
  as_user env PYTHONPATH="$prefix/share/gisim/python" /usr/bin/python3 -c '
import os, sys
import gisim
assert gisim.find_gisim() == sys.argv[1], (gisim.find_gisim(), sys.argv[1])
s = gisim.load_scenario("scenarios/analytic_point_plane.json")
s["name"], s["sweep"] = "point_plane_from_python", {"machines": [1], "photons": [10000]}
r = gisim.run(s)
assert r.folder == os.path.join(os.getcwd(), "results", "runs", "point_plane_from_python"), r.folder
assert len(r.cells) == 1 and len(r.frames) == 1
m = gisim.load(sys.argv[2]).photon_map(0)
e = gisim.query(m, [[0, 0, 0, 0, 1, 0]])
assert len(m) > 0 and e["irradiance_r"][0] > 0, e
print("install_check: the installed package ran", r.folder, "and read", m)
' "$prefix/bin/gisim" "$run"
  listing > "$scratch/prefix.after"
  if ! cmp -s "$scratch/prefix.before" "$scratch/prefix.after"; then
    echo "install_check: the user's commands changed $prefix:"
    diff "$scratch/prefix.before" "$scratch/prefix.after" | head -20
    exit 1
  fi
  echo "install_check: as nobody in an empty folder, the installed gisim validated and ran a shipped scenario," \
    "read_photon_map.py read its map and the Python package ran, loaded and queried; nothing under $prefix changed"
  exit 0
fi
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
tr -d '\r' < designs/designs.csv | grep -q '^master_blocking,cornell_mirror_glass,vm_alpha_calibrated,2,1000,.*,ok,physical$' ||
  { echo "install_check: the installed compare_designs.py gave no ok row:"; cat designs/designs.csv; exit 1; }
installed_gisim --help | grep -qF "../share/gisim/tools beside bin/gisim" ||
  { echo "install_check: gisim --help does not say where the tools are"; exit 1; }
echo "install_check: the installed gisim validated the default job and ran a 2 x 2-cell version from $scratch/elsewhere;" \
  "the installed compare_designs.py ran it from $scratch/empty"
