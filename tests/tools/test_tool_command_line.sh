#!/usr/bin/env bash
# One tool's command line, as every tool must answer it: --help exits 0 and names every option and
# argument the tool has (the list given here is the tool's interface), an unknown option exits 64
# naming it, and, for a Python tool, each module it needs, hidden from the interpreter, gives the
# message naming the interpreter and the Debian package, exit 2, and no traceback.
#   test_tool_command_line.sh TOOL "OPTION ..." ["MODULE ..."] ["ARGUMENT ..."]
# ARGUMENTs (none unless given) go before the unknown option, for tools that would first miss them.
# TOOL is a file in tools/. A module is hidden by a package of its name earlier on PYTHONPATH whose
# import raises ImportError, as a missing one does; the tool's own code is not told.
set -u
. "$(dirname "$0")/tool_test_lib.sh"
tool=${1:?usage: test_tool_command_line.sh TOOL "OPTION ..." ["MODULE ..."]}
options=${2:?list of options}
modules=${3:-}
read -r -a before <<<"${4:-}"
path=$tools/$tool
[ -f "$path" ] || { echo "FAIL: no tool $path"; exit 1; }
case "$tool" in
  *.py) run() { "$python" "$path" "$@"; } ;;
  *) run() { bash "$path" "$@"; } ;;
esac
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT

help=$(run --help 2>&1); rc=$?
[ $rc -eq 0 ] || fail "$tool --help exits $rc: $help"
[ -n "$help" ] || fail "$tool --help prints nothing"
for o in $options; do
  case "$tool" in
    # argparse's list of options and arguments, not the usage text above it: a line of its own.
    *.py) grep -qE -- "^  +(-[a-zA-Z], )?${o//./\\.}( |,|$)" <<<"$help" || fail "$tool --help lists no $o" ;;
    *) grep -qF -- "$o" <<<"$help" || fail "$tool --help does not name $o" ;;
  esac
done
echo "ok: $tool --help names: $options"
expect 64 "no-such-option" -- run "${before[@]}" --no-such-option

for m in $modules; do
  rm -rf "$dir/hide" && mkdir -p "$dir/hide/$m"
  echo "raise ImportError('No module named $m (hidden by test_tool_command_line.sh)')" > "$dir/hide/$m/__init__.py"
  out=$(PYTHONPATH="$dir/hide${PYTHONPATH:+:$PYTHONPATH}" "$python" "$path" --help 2>&1); rc=$?
  if [ $rc -ne 2 ] || grep -q Traceback <<<"$out" || ! grep -qE "needs the Python module\(s\) ([a-z]+, )*$m(, [a-z]+)*, which $python cannot import" <<<"$out" ||
     ! grep -qF "apt-get install python3-$m" <<<"$out"; then
    fail "$tool without $m: exit $rc (want 2, the interpreter and python3-$m named, no traceback):"
    sed 's/^/    /' <<<"$out"
  else
    echo "ok: $tool without $m: exit 2, names $python and python3-$m"
  fi
done
finish
