# Sourced by the tool tests: where the tools are, the interpreter they run under, and expect().
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
tools=$root/tools
# Debian's interpreter holds the modules the tools need (python3-numpy, python3-matplotlib, python3-scipy);
# `python3` on PATH may not.
python=${GISIM_TEST_PYTHON:-/usr/bin/python3}
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
# expect STATUS PATTERN -- COMMAND...: COMMAND exits STATUS and its output (stdout and stderr) has a
# line matching the extended regex PATTERN; prints the output otherwise.
expect() {
  local status=$1 pattern=$2
  shift 3
  local out rc
  out=$("$@" 2>&1)
  rc=$?
  if [ "$rc" -ne "$status" ] || ! grep -qE -- "$pattern" <<<"$out"; then
    fail "$* -> exit $rc (want $status and a line matching: $pattern); output:"
    sed 's/^/    /' <<<"$out" | head -40
  else
    echo "ok: exit $rc: $*"
  fi
}
finish() {
  echo "$failures failure(s)"
  [ "$failures" -eq 0 ]
}
