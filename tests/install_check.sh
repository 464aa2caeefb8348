#!/usr/bin/env bash
# Installs gisim under a scratch prefix and runs the default job with the installed gisim from an
# unrelated folder, with no gisim environment variable set; checks that no installed program names
# the source or build tree.
#   tests/install_check.sh CMAKE BUILD_DIR SOURCE_DIR SCRATCH
set -euo pipefail
cmake=$1 build=$2 source=$3 scratch=$4
rm -rf "$scratch"
mkdir -p "$scratch/elsewhere"
"$cmake" --install "$build" --prefix "$scratch/prefix" > "$scratch/install.log"
prefix=$scratch/prefix
for f in "$prefix/bin/gisim" "$prefix/libexec/gisim/gisim_cycle_smpi.so" "$prefix/share/gisim/scenarios/paper_vm_sweep.json" \
         "$prefix/share/gisim/platforms/vm_alpha_calibrated.json" "$prefix/share/gisim/scenarios/paper/table6_ms.csv"; do
  [ -e "$f" ] || { echo "install_check: $f was not installed"; exit 1; }
done
for f in "$prefix/bin/gisim" "$prefix"/libexec/gisim/*; do
  for tree in "$(realpath "$source")" "$(realpath "$build")"; do
    if grep -q -a -F "$tree" "$f"; then echo "install_check: $f names $tree"; exit 1; fi
  done
done
cd "$scratch/elsewhere"
env -u GISIM_DATA_DIR -u GISIM_CYCLE_SMPI -u GISIM_CYCLE_MPICH "$prefix/bin/gisim" run
[ -s results/runs/paper_vm_sweep/cells.csv ] || { echo "install_check: no results/runs/paper_vm_sweep/cells.csv"; exit 1; }
[ -s results/runs/paper_vm_sweep/comparison.md ] || { echo "install_check: no comparison with the paper"; exit 1; }
echo "install_check: the installed gisim ran the default job from $scratch/elsewhere"
