#!/usr/bin/env bash
# Regenerates the committed reproduction in results/paper_reproduction/ from the shipped
# scenarios (run tools/build.sh first). Everything written here is on the simulated clock and
# byte-for-byte reproducible; wall-clock figures come from tools/bench_sweep.sh instead.
#   tools/regenerate_results.sh           regenerate (gisim: $GISIM, else the source tree's build/sim/gisim)
#   tools/regenerate_results.sh --help    this text
# Exit status: 0 done, 64 an argument given, 2 no gisim; else the failing step's.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
. "$here/lib/cli.sh"
. "$here/lib/locate_gisim.sh"
case "${1:-}" in -h|--help) tool_help "$0"; exit 0 ;; "") ;; *) usage_error "takes no arguments, got '$1'" ;; esac
gisim=$(locate_gisim regenerate_results.sh) || exit $EXIT_BAD_INPUT
cd "$here/.."
dest=results/paper_reproduction
for scenario in paper_vm_sweep paper_gigabit_sweep; do
  run=results/runs/$scenario
  "$gisim" run scenarios/$scenario.json --output "$run" > /dev/null 2>&1
  mkdir -p "$dest/$scenario"
  for f in cells.csv table5_fps.csv table6_ms.csv table5_fps_error.csv table6_ms_error.csv comparison.md summary.json; do
    [ -f "$run/$f" ] && cp "$run/$f" "$dest/$scenario/$f"
  done
done
/usr/bin/python3 tools/plot_paper_tables.py results/runs/paper_vm_sweep scenarios/paper "$dest/paper_vm_sweep" \
  "VM platform (calibrated)"
/usr/bin/python3 tools/plot_gigabit_vs_vm.py "$dest/paper_vm_sweep" "$dest/paper_gigabit_sweep" scenarios/paper \
  "$dest/paper_gigabit_sweep"
# The physical cycle on real scenes, with the scenarios' GTX 680 slaves and, on the VM platform,
# with H100-class slaves too.
phys=results/physical
copy_physical() {  # run-folder destination-name
  mkdir -p "$phys/$2"
  for f in cells.csv physical_cells.csv table5_fps.csv table6_ms.csv summary.json; do cp "$1/$f" "$phys/$2/$f"; done
}
for f in scenarios/physical_*.json; do
  name=$(basename "$f" .json)
  "$gisim" run "$f" --output "results/runs/$name" > /dev/null 2>&1
  copy_physical "results/runs/$name" "$name"
done
for name in physical_cornell_vm physical_cornell_spheres_vm physical_specular_room_vm; do
  "$gisim" run "scenarios/$name.json" --slave-device platforms/devices/h100.json --output "results/runs/${name}_h100" \
    > /dev/null 2>&1
  copy_physical "results/runs/${name}_h100" "${name}_h100"
done
/usr/bin/python3 tools/plot_physical.py "$phys"
/usr/bin/python3 tools/paper_consistency.py scenarios/paper "$dest/paper_vm_sweep" "$dest/paper_consistency.md"
# The polling calibration's sweep is results/calibration/paper_vm_sweep_polling/ (results/fidelity/README.md).
/usr/bin/python3 tools/paper_held_out_floor.py scenarios/paper "$dest/held_out_floor.md" \
  "vm_alpha_calibrated.json, 4 parameters (the default job)=$dest/paper_vm_sweep" \
  "vm_alpha_polling_calibrated.json, 5 parameters (with the poll slice)=results/calibration/paper_vm_sweep_polling"
# Speed against accuracy on the analytic scenes (about 20 minutes of wall time on 2 busy cores) and the
# renders of the shipped scenes.
/usr/bin/python3 tools/speed_vs_accuracy.py --gisim "$gisim"
GISIM=$gisim tools/render_scenes.sh
echo "regenerated $dest"
