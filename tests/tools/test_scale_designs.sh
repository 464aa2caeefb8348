#!/usr/bin/env bash
# tools/scale_designs.py for real on a small space: two designs x 1, 2, 4 slaves x one photon count on
# one scene and platform, one run each. Checked: every cell has a row, its frame time is the one in the
# design's own run folder and its speedup that run's scaling.csv (against the design's fewest slaves:
# replicated runs from 2); optima.csv names the fastest cell; a count above --most-slaves is a row
# that says so; each cell's line names its log; the charts are written; a second call with one more
# design keeps the finished runs.
# Bad arguments exit 64 and write nothing.
#   test_scale_designs.sh GISIM
set -u
. "$(dirname "$0")/tool_test_lib.sh"
gisim=${1:?usage: test_scale_designs.sh GISIM}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cd "$dir" || exit 1
if GISIM="$gisim" "$python" "$tools/scale_designs.py" --scenes cornell_mirror_glass --platforms gigabit_cluster \
  --designs peer_to_peer,replicated --slaves 1,2,4 --photons 5000 --most-slaves peer_to_peer=2 --out out > log 2>&1; then
  echo "ok: scale_designs.py ran"
else
  fail "scale_designs.py: $(cat log)"
fi
"$python" - out <<'PY' || fail "designs_scaling.csv or optima.csv is not as expected"
import csv, os, sys
out = sys.argv[1]
rows = list(csv.DictReader(open(os.path.join(out, "designs_scaling.csv"))))
got = [(r["design"], r["slaves"], r["status"].split(":")[0]) for r in rows]
assert got == [("peer_to_peer", "1", "ok"), ("peer_to_peer", "2", "ok"), ("peer_to_peer", "4", "not run"),
               ("replicated", "1", "not run"), ("replicated", "2", "ok"), ("replicated", "4", "ok")], got
for design, base in (("peer_to_peer", "1"), ("replicated", "2")):
    run = os.path.join(out, "cornell_mirror_glass", "gigabit_cluster", design, "run")
    cells = {r["machines"]: r for r in csv.DictReader(open(os.path.join(run, "cells.csv")))}
    scaling = {r["slaves"]: r for r in csv.DictReader(open(os.path.join(run, "scaling.csv")))}
    mine = [r for r in rows if r["design"] == design and r["status"] == "ok"]
    for r in mine:
        assert r["sim_ms_per_frame"] == cells[r["slaves"]]["mean_frame_ms"], (r, cells[r["slaves"]])
        assert r["speedup"] == scaling[r["slaves"]]["speedup"] and r["baseline_slaves"] == base, r
        assert r["traffic"] == "sampled" and float(r["wall_s_per_cell"]) > 0, r
    best = min(mine, key=lambda r: float(r["sim_ms_per_frame"]))
    optimum = [o for o in csv.DictReader(open(os.path.join(out, "optima.csv"))) if o["design"] == design]
    assert len(optimum) == 1 and optimum[0]["optimum_slaves"] == best["slaves"], (optimum, best)
    assert optimum[0]["most_slaves_run"] == max(r["slaves"] for r in mine), optimum
    assert os.path.isfile(os.path.join(run, "..", "scaling.png")), design
print("ok: a row per cell with its run's frame and speedup, the optimum, the capped and undividable counts")
PY
# Each cell's line names its log, which holds gisim's own output for that shard.
shard_log=$(sed -n 's/^running replicated .* (progress: \(.*\))$/\1/p' log | head -1)
[ -n "$shard_log" ] && grep -q 'gisim run' "$shard_log" &&
  echo "ok: a cell's line names its log, which holds gisim's output" || fail "no shard log named, or empty: $(cat log)"
# Again, with one more design: the two finished runs are kept, not run again, and their rows stay.
cp out/designs_scaling.csv first.csv
if GISIM="$gisim" "$python" "$tools/scale_designs.py" --scenes cornell_mirror_glass --platforms gigabit_cluster \
  --designs peer_to_peer,replicated,image_space --slaves 1,2,4 --photons 5000 --most-slaves peer_to_peer=2 --out out > log2 2>&1 &&
  [ "$(grep -c '^kept' log2)" = 2 ] && ! grep -q '^running peer_to_peer\|^running replicated' log2 &&
  [ "$(grep -c '^image_space,' out/designs_scaling.csv)" = 3 ] &&
  [ "$(grep -v '^image_space,' out/designs_scaling.csv)" = "$(cat first.csv)" ]; then
  echo "ok: a second call keeps the finished runs and adds the new design's"
else
  fail "a second call: $(cat log2)"
fi
[ "$(head -c 8 out/scaling_cornell_mirror_glass.png 2>/dev/null | od -An -c | tr -d ' ')" = '211PNG\r\n032\n' ] &&
  echo "ok: the chart is written" || fail "no scaling_cornell_mirror_glass.png"
grep -q '"peer_counts": "routed"' out/cornell_mirror_glass/gigabit_cluster/peer_to_peer/scenario.json &&
  echo "ok: peer_to_peer routes its counts" || fail "peer_to_peer's scenario does not route its counts"
# An interrupted call: a run whose merged results are gone but whose shards are there merges them again
# without running a cell.
rm -rf out/cornell_mirror_glass/gigabit_cluster/image_space/run
if GISIM="$gisim" "$python" "$tools/scale_designs.py" --scenes cornell_mirror_glass --platforms gigabit_cluster \
  --designs image_space --slaves 1,2,4 --photons 5000 --out out > log3 2>&1 && ! grep -q '^running' log3 &&
  [ -f out/cornell_mirror_glass/gigabit_cluster/image_space/run/scaling.csv ]; then
  echo "ok: published shards are kept and merged again"
else
  fail "the shards of an interrupted call: $(cat log3)"
fi
expect 64 "--slaves: '4,4': comma-separated whole numbers >= 1, none twice" -- \
  "$python" "$tools/scale_designs.py" --slaves 4,4 --out never
expect 64 "--most-slaves: 'token_ring=4'" -- "$python" "$tools/scale_designs.py" --most-slaves token_ring=4 --out never
expect 64 "--designs: 'fastest': allowed designs are master_blocking" -- "$python" "$tools/scale_designs.py" --designs fastest --out never
expect 2 "--jobs 0: at least 1" -- "$python" "$tools/scale_designs.py" --jobs 0 --out never
[ ! -e never ] || fail "a refused call wrote its output"
finish
