#!/usr/bin/env bash
# tools/speed_vs_accuracy.py for real on its shortest study, the caustic's focus (--caustic-only
# --quick: 1,000 to 100,000 photons on 1 slave, each map asked under the four density rules by
# `gisim query`): caustic_focus.csv holds the 12 estimates, each positive with its radius, and the
# chart is a PNG, all in --out; a gisim that fails ends the tool with exit 1 naming the command.
#   test_speed_vs_accuracy.sh GISIM
set -u
. "$(dirname "$0")/tool_test_lib.sh"
gisim=${1:?usage: test_speed_vs_accuracy.sh GISIM}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cd "$dir" || exit 1
"$python" "$tools/speed_vs_accuracy.py" --gisim "$gisim" --caustic-only --quick --out out > log 2>&1 ||
  fail "speed_vs_accuracy.py --caustic-only --quick: $(cat log)"
"$python" - out/caustic_focus.csv <<'PY' || fail "caustic_focus.csv is not as expected"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
cells = sorted((int(r["photons"]), r["density_rule"]) for r in rows)
want = sorted((n, rule) for n in (1000, 10000, 100000) for rule in
              ("fixed_k(50)", "growing_k(20@1000^0.5)", "fixed_radius(0.01)", "shrinking_radius(0.02@1000^0.667)"))
assert cells == want, cells
for r in rows:
    assert float(r["irradiance_at_focus_W_m2"]) > 0 and float(r["radius_m"]) > 0 and int(r["found"]) > 0, r
print("ok: caustic_focus.csv: 3 photon counts x 4 rules, every estimate positive")
PY
[ "$(head -c 4 out/caustic_focus.png 2>/dev/null | od -An -tx1 | tr -d ' \n')" = 89504e47 ] && echo "ok: the chart is a PNG" ||
  fail "no caustic_focus.png"
# A gisim that fails: the tool names the command and stops, exit 1 (the run failed), no traceback.
printf '#!/bin/sh\necho "broken gisim" >&2\nexit 1\n' > broken && chmod +x broken
expect 1 "speed_vs_accuracy.py: error: $dir/broken run .*: exit status 1: broken gisim" -- \
  "$python" "$tools/speed_vs_accuracy.py" --gisim "$dir/broken" --caustic-only --quick --out never
finish
