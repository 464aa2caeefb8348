#!/usr/bin/env bash
# Benchmark (not a test): wall seconds per simulated frame of the physical cycle on the Cornell box
# with mirror and glass spheres at 8 slaves x 20,000 photons, and the peak memory of the whole run
# (goal: >= 20 simulated frames per wall second). Median of N runs (default 5) of 10 frames.
#   tools/bench_physical.sh [RUNS]   (gisim: $GISIM, else the source tree's build/sim/gisim)
#   tools/bench_physical.sh --help   this text
# Exit status: 0 done, 64 a bad argument, 2 no gisim; else the failing step's.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
. "$here/lib/cli.sh"
. "$here/lib/locate_gisim.sh"
case "${1:-}" in -h|--help) tool_help "$0"; exit 0 ;; esac
[ $# -le 1 ] || usage_error "one argument at most (RUNS), got $#"
runs=${1:-5}
[[ $runs =~ ^[1-9][0-9]*$ ]] || usage_error "RUNS must be a whole number >= 1, got '$runs'"
gisim=$(locate_gisim bench_physical.sh) || exit $EXIT_BAD_INPUT
cd "$here/.."
tmp=$(mktemp -d)
# The shipped scenario with 10 frames and one cell, its paths made absolute so it runs from $tmp.
/usr/bin/python3 - scenarios/physical_cornell_spheres_vm.json "$tmp/bench.json" <<'PY'
import json, os, sys
src, dst = sys.argv[1], sys.argv[2]
s = json.load(open(src))
here = os.path.dirname(os.path.abspath(src))
absolute = lambda p: os.path.normpath(os.path.join(here, p))
s["cycle"]["frames"] = 10
s["sweep"] = {"machines": [8], "photons": [20000]}
s["platform"] = absolute(s["platform"])
s["scene"] = absolute(s["scene"])
s["devices"] = {role: absolute(path) for role, path in s["devices"].items()}
json.dump(s, open(dst, "w"), indent=2)
PY
for i in $(seq "$runs"); do
  /usr/bin/time -f "%M" -o "$tmp/rss$i" "$gisim" run "$tmp/bench.json" --output "$tmp/run$i" > /dev/null 2>&1
  /usr/bin/python3 -c 'import json,sys; w=json.load(open(sys.argv[1])); print(w["wall_s_per_frame"], w["launch_wall_s"], open(sys.argv[2]).read().strip())' \
    "$tmp/run$i/wall_clock.json" "$tmp/rss$i"
done | sort -n | /usr/bin/python3 -c '
import sys
rows = [tuple(map(float, l.split())) for l in sys.stdin]
mid = rows[len(rows) // 2]
print(f"physical cycle, Cornell box with spheres, 8 slaves x 20,000 photons, 10 frames, {len(rows)} runs:")
print(f"  wall time per simulated frame, median: {mid[0]*1e3:.1f} ms wall = {1/mid[0]:.1f} simulated frames per wall second")
print(f"  whole launch (setup + 10 frames), median: {mid[1]:.2f} s wall")
print(f"  peak resident memory of the run: {max(r[2] for r in rows)/1024:.0f} MiB")
verdict = "met" if 1 / mid[0] >= 20 else "NOT met"
print(f"  goal: >= 20 simulated frames per wall second -> {verdict}")'
rm -rf "$tmp"
