#!/usr/bin/env bash
# tools/testbed.sh's argument handling: every bad argument exits 64 (a usage error, as gisim's) with a message naming it,
# a non-root caller gets exit 3 and "needs root", and --dry-run shows what `up` would create.
# Needs no root: nothing is created.
set -u
tb="$(cd "$(dirname "$0")/../.." && pwd)/tools/testbed.sh"
failures=0
expect() {  # expect STATUS PATTERN -- ARGS...
  local status=$1 pattern=$2
  shift 3
  local out rc
  out=$("$@" 2>&1)
  rc=$?
  if [ "$rc" -ne "$status" ] || ! grep -qE -- "$pattern" <<<"$out"; then
    echo "FAIL: $* -> exit $rc (want $status), output:"
    echo "$out" | sed 's/^/    /'
    echo "    (wanted a line matching: $pattern)"
    failures=$((failures + 1))
  else
    echo "ok: $* -> $rc"
  fi
}
expect 64 'usage: tools/testbed.sh up SLAVES RATE' -- "$tb"
expect 0 'usage: tools/testbed.sh up SLAVES RATE' -- "$tb" --help
expect 64 "unknown command 'sideways'" -- "$tb" sideways
expect 64 'up needs SLAVES and RATE' -- "$tb" up 2
for s in 0 33 abc -1 1.5; do expect 64 "SLAVES must be a whole number from 1 to 32, got '$s'" -- "$tb" up "$s" 1gbit; done
for r in fast 0mbit 100 1Gbit 10mbps 0.0gbit; do expect 64 "RATE must be a positive number.*got '$r'" -- "$tb" up 1 "$r"; done
for n in Upper toolongname ../x 1abc; do expect 64 '--name must be' -- "$tb" down --name "$n"; done
expect 64 '--name needs a value' -- "$tb" down --name
expect 64 "unexpected argument 'extra' for down" -- "$tb" down extra
expect 64 'run needs a command after --' -- "$tb" run
expect 64 'with needs a command after --' -- "$tb" with 1 1gbit --
# Not root: a clear refusal before anything is created.
if [ "$(id -u)" -eq 0 ]; then
  expect 3 'needs root' -- setpriv --reuid=65534 --regid=65534 --clear-groups "$tb" up 1 1gbit --name argtest
else
  expect 3 'needs root' -- "$tb" up 1 1gbit --name argtest
fi
# Dry run: master + 3 slaves and the switch = 5 namespaces; each of the 4 links shaped both ways.
out=$("$tb" up 3 100mbit --name argtest --dry-run 2>&1)
[ "$(grep -c '^ip netns add ' <<<"$out")" -eq 5 ] || { echo "FAIL: dry run should add 5 namespaces:"; echo "$out"; failures=$((failures + 1)); }
[ "$(grep -c 'tbf rate 100mbit burst 5000 ' <<<"$out")" -eq 8 ] || { echo "FAIL: dry run should shape 8 link ends at 100mbit:"; echo "$out"; failures=$((failures + 1)); }
grep -q 'ip netns add argtest-ns3' <<<"$out" || { echo "FAIL: no namespace argtest-ns3 in dry run"; failures=$((failures + 1)); }
out=$("$tb" up 1 1gbit --name argtest --dry-run 2>&1)
grep -q 'tbf rate 1gbit burst 50000 ' <<<"$out" || { echo "FAIL: 1gbit should get a 50000-byte bucket (0.4 ms):"; echo "$out"; failures=$((failures + 1)); }
out=$("$tb" up 1 10mbit --name argtest --dry-run 2>&1)
grep -q 'tbf rate 10mbit burst 4542 ' <<<"$out" || { echo "FAIL: 10mbit should get the 4542-byte floor:"; echo "$out"; failures=$((failures + 1)); }
out=$("$tb" up 1 1gbit --name argtest --bucket 20000 --dry-run 2>&1)
[ "$(grep -c 'tbf rate 1gbit burst 20000 ' <<<"$out")" -eq 4 ] || { echo "FAIL: --bucket 20000 should shape 4 link ends with it:"; echo "$out"; failures=$((failures + 1)); }
expect 64 '--bucket must be a whole number of bytes from 1600 to 16777216' -- "$tb" up 1 1gbit --bucket 1599 --dry-run
expect 64 '--bucket must be a whole number of bytes from 1600 to 16777216' -- "$tb" up 1 1gbit --bucket 16777217 --dry-run
expect 64 '--bucket must be a whole number of bytes from 1600 to 16777216' -- "$tb" with 1 1gbit --bucket 2k -- true
expect 64 '--bucket needs a value' -- "$tb" up 1 1gbit --bucket
expect 64 '--bucket is for up and with, not down' -- "$tb" down --bucket 20000
[ ! -e /run/argtest ] || { echo "FAIL: a dry run created /run/argtest"; failures=$((failures + 1)); }
expect 0 'UCX_TLS --launcher-arg=tcp,self' -- "$tb" mpich-args --name argtest
expect 0 '^--hostfile /run/argtest/hostfile ' -- "$tb" mpich-args --name argtest
echo "$failures failure(s)"
[ "$failures" -eq 0 ]
