#!/usr/bin/env bash
# Benchmark (not a test): wall time of the full 160-cell, 10-frame VM sweep (goal: <= 20 s wall on
# 2 cores) and wall seconds per simulated frame, median of N runs (default 5).
#   tools/bench_sweep.sh [RUNS]   (gisim: $GISIM, else the source tree's build/sim/gisim)
#   tools/bench_sweep.sh --help   this text
# Exit status: 0 done, 64 a bad argument, 2 no gisim; else the failing step's.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
. "$here/lib/cli.sh"
. "$here/lib/locate_gisim.sh"
case "${1:-}" in -h|--help) tool_help "$0"; exit 0 ;; esac
[ $# -le 1 ] || usage_error "one argument at most (RUNS), got $#"
runs=${1:-5}
[[ $runs =~ ^[1-9][0-9]*$ ]] || usage_error "RUNS must be a whole number >= 1, got '$runs'"
gisim=$(locate_gisim bench_sweep.sh) || exit $EXIT_BAD_INPUT
cd "$here/.."
out=$(mktemp -d)
for i in $(seq "$runs"); do
  "$gisim" run scenarios/paper_vm_sweep.json --output "$out/run$i" > /dev/null 2>&1
  /usr/bin/python3 -c 'import json,sys; w=json.load(open(sys.argv[1])); print(w["launch_wall_s"], w["wall_s_per_frame"])' \
    "$out/run$i/wall_clock.json"
done | sort -n | /usr/bin/python3 -c '
import sys
rows = [tuple(map(float, l.split())) for l in sys.stdin]
mid = rows[len(rows) // 2]
print(f"paper_vm_sweep (160 cells x 10 frames = 1600 simulated frames), {len(rows)} runs:")
print(f"  sweep wall time, median: {mid[0]:.2f} s wall (min {rows[0][0]:.2f}, max {rows[-1][0]:.2f})")
print(f"  wall time per simulated frame, median run: {mid[1]*1e3:.3f} ms wall")
verdict = "met" if mid[0] <= 20 else "NOT met"
print(f"  goal: sweep <= 20 s wall -> {verdict}")'
rm -rf "$out"
