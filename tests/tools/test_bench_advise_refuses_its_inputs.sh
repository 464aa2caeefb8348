#!/usr/bin/env bash
# bench_advise.sh refuses an --out that is one of its inputs (a scene or a platform), exit 2 naming
# it, before it runs anything, and leaves the input as it was.
set -u
root=$(cd "$(dirname "$0")/../.." && pwd)
scene=$root/scenarios/physical_cornell_gigabit.json
failures=0
check() {  # OUT EXTRA_ARGS...
  local out=$1; shift
  local before after message status
  before=$(sha256sum "$out")
  message=$(GISIM=/nonexistent bash "$root/tools/bench_advise.sh" --scenes "$scene" "$@" --out "$out" 2>&1)
  status=$?
  after=$(sha256sum "$out")
  if [ "$status" -eq 2 ] && [[ $message == *"would write over the input $out"* ]] && [ "$before" = "$after" ]; then
    echo "ok: --out $out refused"
  else
    echo "FAIL: --out $out: exit $status, '$message'"; failures=$((failures + 1))
  fi
}
check "$scene"
check "$root/platforms/gigabit_cluster.json" --platforms gigabit_cluster
echo "$failures failure(s)"
[ "$failures" -eq 0 ]
