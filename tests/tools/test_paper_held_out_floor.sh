#!/usr/bin/env bash
# tools/paper_held_out_floor.py on synthetic tables whose answers are known: frame times affine in
# photons are predicted exactly by every reference and need no cell outside the goal's band; one
# held-out cell doubled is the one cell a line must miss; a run's error table is summarised as
# given; bad input is refused with the file named and exit status 2.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
tool="/usr/bin/python3 $root/tools/paper_held_out_floor.py"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# Tables of 20 rows x 3 machine counts (so 6 and 9 parameters for the line and the parabola): ms = 4 + m + 0.005 x photons; Table 5 is 1000 / ms.
# `spike` doubles the ms of one held-out cell (5,000 photons, 2 machines) in both tables.
make_tables() {  # folder spike(0|1)
  mkdir -p "$1"
  /usr/bin/python3 - "$1" "$2" <<'PY'
import sys
out, spike = sys.argv[1], sys.argv[2] == "1"
head = "photons,machines_1,machines_2,machines_3\n"
ms_rows, fps_rows = [head], [head]
for p in range(1000, 21000, 1000):
    ms = [4 + m + 0.005 * p for m in (1, 2, 3)]
    if spike and p == 5000:
        ms[1] *= 2
    ms_rows.append(f"{p}," + ",".join(f"{v:.6f}" for v in ms) + "\n")
    fps_rows.append(f"{p}," + ",".join(f"{1000 / v:.6f}" for v in ms) + "\n")
open(f"{out}/table6_ms.csv", "w").writelines(ms_rows)
open(f"{out}/table5_fps.csv", "w").writelines(fps_rows)
PY
}

make_tables "$dir/affine" 0
$tool "$dir/affine" "$dir/affine.md"
for ref in "neighbours (measured fitted rows) | none" "affine per machine count | 6" "quadratic per machine count | 9"; do
  grep -qF "| $ref | 0.0% | 0.0% | 0.0% | 0.0% | yes |" "$dir/affine.md" || fail "$ref is not exact on affine tables"
done
[ "$(grep -c '| 0: none |' "$dir/affine.md")" = 2 ] || fail "affine tables need no cell outside the band"

make_tables "$dir/spike" 1
# A run whose errors are 10% in every cell but one held-out cell at -30%.
/usr/bin/python3 - "$dir/run" <<'PY'
import os, sys
os.makedirs(sys.argv[1])
for name in ("table6_ms_error.csv", "table5_fps_error.csv"):
    with open(os.path.join(sys.argv[1], name), "w") as f:
        f.write("photons,machines_1,machines_2,machines_3\n")
        for p in range(1000, 21000, 1000):
            f.write(f"{p}," + ",".join("-0.3" if (p, m) == (7000, 3) else "0.1" for m in (1, 2, 3)) + "\n")
PY
$tool "$dir/spike" "$dir/spike.md" "synthetic run=$dir/run"
grep -qF "| Table 6 (ms) | 1: 2 x 5000 | 30 | 3 |" "$dir/spike.md" || fail "the doubled cell is not the one a line must miss"
grep -qF "| Table 5 (FPS) | 1: 2 x 5000 | 30 | 3 |" "$dir/spike.md" || fail "the doubled cell is not the one a line must miss in Table 5"
# 30 held-out cells, 29 at 10% and one at 30%: the 90th percentile sits at sorted position 26.1 of
# 0-29, between two 10% values, so median and p90 are 10.0%.
grep -qF "| gisim: synthetic run | see its report | 10.0% | 10.0% | 10.0% | 10.0% | no |" "$dir/spike.md" ||
  fail "the run's error table is not summarised as given"

# Bad input: exit status 2, the file named.
set +e
out=$($tool "$dir/missing" "$dir/x.md" 2>&1); rc=$?
[ $rc = 2 ] && grep -qF "$dir/missing/table6_ms.csv: cannot read" <<<"$out" || fail "a missing table: rc $rc: $out"
cut -d, -f1-3 "$dir/affine/table5_fps.csv" > "$dir/t5" && mkdir "$dir/narrow" && cp "$dir/affine/table6_ms.csv" "$dir/narrow/" &&
  mv "$dir/t5" "$dir/narrow/table5_fps.csv"
out=$($tool "$dir/narrow" "$dir/x.md" 2>&1); rc=$?
[ $rc = 2 ] && grep -qF "$dir/narrow/table5_fps.csv: rows or columns differ" <<<"$out" || fail "tables that differ: rc $rc: $out"
mkdir "$dir/words" && cp "$dir/affine/table5_fps.csv" "$dir/words/" && sed '3s/,[0-9.]*$/,fast/' "$dir/affine/table6_ms.csv" > "$dir/words/table6_ms.csv"
out=$($tool "$dir/words" "$dir/x.md" 2>&1); rc=$?
[ $rc = 2 ] && grep -qF "$dir/words/table6_ms.csv: not a table of numbers" <<<"$out" || fail "a word in a table: rc $rc: $out"
out=$($tool "$dir/affine" "$dir/x.md" "no-equals-sign" 2>&1); rc=$?
[ $rc = 2 ] && grep -qF "expected LABEL=RUN_DIR" <<<"$out" || fail "a run without a label: rc $rc: $out"
cp "$dir/spike/table6_ms.csv" "$dir/kept.csv"
out=$($tool "$dir/spike" "$dir/spike/table6_ms.csv" 2>&1); rc=$?
[ $rc = 2 ] && grep -qF "OUT.md $dir/spike/table6_ms.csv is $dir/spike/table6_ms.csv, one of the files it reads" <<<"$out" &&
  cmp -s "$dir/kept.csv" "$dir/spike/table6_ms.csv" || fail "a report over its input table: rc $rc: $out"
[ ! -e "$dir/x.md" ] || fail "a refused call wrote its report"
set -e
echo "paper_held_out_floor: all checks passed"
