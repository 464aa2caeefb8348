#!/usr/bin/env bash
# Regenerates the committed what-if results: the Tables 5/6 sweep extrapolated to 1-4,096 slaves on
# the three what-if clusters (scenarios/whatif/), into results/whatif/<name>/, and copies each one's
# scaling analysis to results/scaling/<name>.csv (+ .png, drawn by tools/plot_results.py). About 16 min wall per platform on the
# shared 2-core machine (load ~10), most of it in the 4,096-slave cells.
#   tools/regenerate_whatif.sh            run the three sweeps, then copy
#   tools/regenerate_whatif.sh --copy     only copy from results/whatif/ (after runs made elsewhere,
#                                         e.g. merged from shards: tools/slurm_shards.sh)
#   tools/regenerate_whatif.sh --help     this text
# gisim: $GISIM, else the source tree's build/sim/gisim. Exit status: 0 done, 64 an unknown
# argument, 2 a missing input (no gisim, a result to copy); else gisim's.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
. "$here/lib/cli.sh"
. "$here/lib/locate_gisim.sh"
copy_only=0
case "${1:-}" in -h|--help) tool_help "$0"; exit 0 ;; --copy) copy_only=1 ;; "") ;; *) usage_error "unknown argument '$1' (--copy)" ;; esac
[ $# -le 1 ] || usage_error "one argument at most, got $#"
cd "$here/.."
names=(paper_sweep_gigabit_4096 paper_sweep_ten_gbe_4096 paper_sweep_infiniband_4096)
if [ $copy_only = 0 ]; then
  gisim=$(locate_gisim regenerate_whatif.sh) || exit $EXIT_BAD_INPUT
  for n in "${names[@]}"; do "$gisim" run "scenarios/whatif/$n.json" --output "results/whatif/$n"; done
fi
mkdir -p results/scaling
for n in "${names[@]}"; do
  src=results/whatif/$n
  [ -f "$src/scaling.csv" ] || { echo "regenerate_whatif: $src/scaling.csv missing (run without --copy)" >&2; exit 2; }
  cp "$src/scaling.csv" "results/scaling/$n.csv"
  cp "$src/scaling.png" "results/scaling/$n.png"
  echo "results/scaling/$n.csv"
done
