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
# same_table A.csv B.csv: the same rows and columns, numbers equal to 12 significant digits (a cell's
# last bits come from the SimGrid clock it starts at, which differs between a shard and a whole sweep).
same_table() {
  "$python" - "$1" "$2" <<'PY'
import csv, sys
a, b = (list(csv.reader(open(f))) for f in sys.argv[1:3])
def same(x, y):
    try:
        return float("%.12g" % float(x)) == float("%.12g" % float(y))
    except ValueError:
        return x == y
sys.exit(0 if len(a) == len(b) and all(len(r) == len(s) and all(map(same, r, s)) for r, s in zip(a, b)) else 1)
PY
}
finish() {
  echo "$failures failure(s)"
  [ "$failures" -eq 0 ]
}
