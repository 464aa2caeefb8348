#!/usr/bin/env bash
# tools/compare_designs.py for real on its tiny grid (one cell per design): one "ok" row per design
# asked for, whose fps is 1000 / sim_ms_per_frame and whose frame time is the one `gisim run` gives
# for the same cell; the chart beside it. Then how it finds gisim: GISIM naming no program, and a
# copy of the tools with no build beside them and GISIM unset, each exit 2 naming what was tried
# (no traceback); a --designs value outside the choices exits 64.
#   test_compare_designs.sh GISIM
set -u
. "$(dirname "$0")/tool_test_lib.sh"
gisim=${1:?usage: test_compare_designs.sh GISIM}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cd "$dir" || exit 1
if GISIM="$gisim" "$python" "$tools/compare_designs.py" --grid tiny --designs master_blocking,peer_to_peer --out out > log 2>&1; then
  echo "ok: compare_designs.py --grid tiny ran"
else
  fail "compare_designs.py --grid tiny: $(cat log)"
fi
"$python" - out/designs.csv <<'PY' || fail "designs.csv is not as expected"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert [r["design"] for r in rows] == ["master_blocking", "peer_to_peer"], [r["design"] for r in rows]
for r in rows:
    assert r["status"] == "ok" and r["traffic"] == "physical", r
    assert (r["scene"], r["platform"], r["slaves"], r["photons"]) == ("cornell_mirror_glass", "vm_alpha_calibrated", "2", "1000"), r
    ms, fps = float(r["sim_ms_per_frame"]), float(r["fps"])
    assert ms > 0 and abs(fps * ms / 1000 - 1) < 1e-3, (ms, fps)
    assert int(r["bytes_per_frame"]) > 0, r
print("ok: designs.csv: one ok row per design, fps = 1000 / ms per frame, bytes sent")
PY
[ "$(head -c 8 out/fps_cornell_mirror_glass.png 2>/dev/null | od -An -c | tr -d ' ')" = '211PNG\r\n032\n' ] && echo "ok: the chart is written" || fail "no fps_cornell_mirror_glass.png"

# The same master_blocking cell straight from gisim: the tool reports the run's frame time.
printf '{"name": "same_cell", "platform": "%s/platforms/vm_alpha_calibrated.json",
 "scene": "%s/scenarios/scenes/cornell_mirror_glass.json",
 "devices": {"master": "%s/platforms/devices/cpu_core.json", "slave": "%s/platforms/devices/gtx680.json"},
 "cycle": {"traffic": "physical", "bounce_limit": 5, "frames": 2, "wire_format": "float", "seed": 1,
           "distribution": "master", "variant": "blocking"},
 "sweep": {"machines": [2], "photons": [1000]}}\n' "$root" "$root" "$root" "$root" > same.json
"$gisim" run same.json --output same > same.log 2>&1 || fail "gisim run same.json: $(cat same.log)"
want=$("$python" -c 'import csv,sys; print(next(csv.DictReader(open(sys.argv[1])))["mean_frame_ms"])' same/cells.csv 2>/dev/null)
got=$("$python" -c 'import csv,sys; print(next(csv.DictReader(open(sys.argv[1])))["sim_ms_per_frame"])' out/designs.csv 2>/dev/null)
[ -n "$want" ] && [ "$want" = "$got" ] && echo "ok: master_blocking's $got ms per frame is gisim's" ||
  fail "master_blocking: compare_designs.py says '$got' ms per frame, gisim run '$want'"

expect 2 "GISIM=$dir/nothing: not an executable file" -- env GISIM="$dir/nothing" "$python" "$tools/compare_designs.py" --grid tiny --out never
expect 2 "--gisim=$dir/nothing: not an executable file" -- "$python" "$tools/compare_designs.py" --gisim "$dir/nothing" --grid tiny --out never
mkdir -p copy
cp -r "$tools" copy/tools
out=$(env -u GISIM "$python" copy/tools/compare_designs.py --grid tiny --out never 2>&1); rc=$?
if [ $rc -eq 2 ] && ! grep -q Traceback <<<"$out" && grep -qF "no gisim found; tried: --gisim (not given), GISIM (not set), $dir/copy/build/sim/gisim" <<<"$out"; then
  echo "ok: no gisim to be found: exit 2 naming what was tried"
else
  fail "no gisim to be found: exit $rc: $out"
fi
expect 64 "--designs: 'fastest': allowed designs are master_blocking" -- "$python" "$tools/compare_designs.py" --designs fastest
[ ! -e never ] || fail "a refused call wrote its output"
finish
