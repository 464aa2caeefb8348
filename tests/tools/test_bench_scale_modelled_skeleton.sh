#!/usr/bin/env bash
# tools/bench_scale.sh stage 1 at a tiny size, for real: the skeleton run with the platform's
# modelled compute must reproduce gisim's simulated frame times (what makes it the baseline of
# gisim's own cost), and the script says so; the plain skeleton's line, the options check and the
# allocator gisim ran with (and the skeleton run with it too) are there.
#   test_bench_scale_modelled_skeleton.sh GISIM BUILD_DIR
set -u
. "$(dirname "$0")/tool_test_lib.sh"
gisim=${1:?usage: test_bench_scale_modelled_skeleton.sh GISIM BUILD_DIR}
build=${2:?usage: test_bench_scale_modelled_skeleton.sh GISIM BUILD_DIR}
log=$(mktemp)
trap 'rm -f "$log"' EXIT
GISIM="$gisim" BUILD="$build" WC_SLAVES=5 WC_PHOTONS=23 STAGES=1 bash "$tools/bench_scale.sh" > "$log" 2>&1 ||
  fail "bench_scale.sh failed: $(cat "$log")"
grep -q "5 slaves: gisim .* s wall, .* s CPU, .* GB; skeleton .* s wall" "$log" || fail "no gisim/skeleton line: $(cat "$log")"
grep -q "its simulated frame times equal gisim's (within 1e-9): yes$" "$log" ||
  fail "the modelled skeleton's frame times are not gisim's: $(cat "$log")"
grep -q "gisim/that skeleton (gisim's own code" "$log" || fail "no ratio against the modelled skeleton: $(cat "$log")"
grep -q "the same smpirun options as gisim ran with (its summary.json): yes" "$log" || fail "options differ: $(cat "$log")"
grep -q "gisim's simulation ran with the allocator: \(jemalloc (/.*)\|system\)$" "$log" ||
  fail "no allocator line read from gisim's wall_clock.json: $(cat "$log")"
if grep -q "ran with the allocator: jemalloc" "$log"; then
  grep -q "skeleton with gisim's allocator (LD_PRELOAD=/.*): .* s wall" "$log" ||
    fail "gisim preloaded jemalloc but the skeleton was not run with it: $(cat "$log")"
fi
[ "$failures" -gt 0 ] || echo "ok: bench_scale.sh: the modelled skeleton gives gisim's simulated frame times"
finish
