#!/usr/bin/env bash
# tools/fidelity_summary.py: the goal figures of a table whose errors are known (the calibrated
# model takes the token bucket where a cell has it, else the trains), the errors it refuses with, and
# the committed table's figures as results/fidelity/README.md and README.md quote them.
set -u
. "$(dirname "$0")/tool_test_lib.sh"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
csv=$dir/t.csv
{
  echo "setting,model,cycle,slaves,photons,error_pct,measured_utc,bucket_bytes,ucx_protocol"
  echo "testbed_1gbit,network,physical,1,1000,-40.0,2026-12-25T11:05Z,50000,eager"
  echo "testbed_1gbit,network_trains,physical,1,1000,-20.0,2026-12-25T11:05Z,50000,eager"
  echo "testbed_1gbit,network_token_bucket,physical,1,1000,2.0,2026-12-25T11:05Z,50000,eager"
  echo "testbed_1gbit,network,physical,1,5000,8.0,2026-12-25T11:05Z,16000,eager"
  echo "testbed_1gbit,network_trains,physical,1,5000,-12.0,2026-12-25T11:05Z,16000,eager"
  echo "localhost,network,physical,2,1000,30.0,2026-12-21T18:17Z,,eager"
} > "$csv"
out=$("$python" "$tools/fidelity_summary.py" "$csv" --settings testbed_1gbit) || fail "exit $?: $out"
grep -qF "| network | 2 | 24.0 % | 1 | 40.0 % |" <<<"$out" || fail "network row: $out"
grep -qF "| network_trains | 2 | 16.0 % | 0 | 20.0 % |" <<<"$out" || fail "trains row: $out"
grep -qF "| calibrated | 2 | 7.0 % | 1 | 12.0 % |" <<<"$out" || fail "calibrated row (bucket 2 %, trains 12 %): $out"
out=$("$python" "$tools/fidelity_summary.py" "$csv" --since 2026-12-22 --slaves 1) || fail "exit $?: $out"
grep -qF "| network | 2 |" <<<"$out" || fail "--since and --slaves keep the two testbed cells: $out"
echo "ok: known errors summarised"
expect 2 "no rows left" -- "$python" "$tools/fidelity_summary.py" "$csv" --settings testbed_100gbit
printf 'setting,cycle,slaves,photons\na,b,1,2\n' > "$dir/short.csv"
expect 2 "short.csv: no column error_pct" -- "$python" "$tools/fidelity_summary.py" "$dir/short.csv"
expect 2 "nothing.csv" -- "$python" "$tools/fidelity_summary.py" "$dir/nothing.csv"
# The committed table gives the figures the READMEs quote.
out=$("$python" "$tools/fidelity_summary.py" "$root/results/fidelity/prediction_vs_real.csv" --settings testbed_1gbit)
grep -qF "| calibrated | 48 | 3.2 % | 44 | 26.5 % |" <<<"$out" || fail "committed table: $out"
grep -qF "median |error| 3.2%, 44 within 10%" "$root/README.md" || fail "README.md no longer quotes 3.2% and 44"
grep -qF "have median |error| 3.2 %, and 44 of the 48 are within 10 %" "$root/results/fidelity/README.md" ||
  fail "results/fidelity/README.md no longer quotes 3.2 % and 44 of 48"
echo "ok: the committed table's figures are the READMEs'"
finish
