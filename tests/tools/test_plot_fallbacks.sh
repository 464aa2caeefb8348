#!/usr/bin/env bash
# gisim run's plotting fallbacks, each said in one line on the terminal while the run still succeeds
# with its CSVs and gisim's own report.html (the cells' table only):
#   GISIM_PYTHON naming no interpreter           "... could not run"
#   an interpreter without matplotlib            "... cannot import matplotlib" (PYTHONPATH hides it)
#   an interpreter that hangs (a stub sleeping)  "... did not finish within 2 s (wall clock)", and gisim
#                                                does not wait for it (GISIM_PLOT_TIMEOUT_S=2)
# usage: test_plot_fallbacks.sh GISIM
set -uo pipefail
. "$(dirname "$0")/tool_test_lib.sh"
gisim=$1
scenario=$root/scenarios/analytic_point_plane.json
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cd "$dir" || exit 1

# run_without_plots NAME PATTERN ENV...: gisim run exits 0, one "no plots" line matching PATTERN,
# the CSVs and the plain report.html written, no plot.
run_without_plots() {
  local name=$1 pattern=$2
  shift 2
  env -u GISIM_PLOTS "$@" "$gisim" run "$scenario" --output "$name" >"$name.log" 2>&1
  local rc=$?
  [ "$rc" -eq 0 ] || { fail "$name: gisim run exited $rc"; sed 's/^/    /' "$name.log" | tail -5; return; }
  [ "$(grep -c 'no plots' "$name.log")" = 1 ] || { fail "$name: want one 'no plots' line: $(grep 'no plots' "$name.log")"; return; }
  grep 'no plots' "$name.log" | grep -qE -- "$pattern" || { fail "$name: the line does not match /$pattern/: $(grep 'no plots' "$name.log")"; return; }
  for f in cells.csv scaling.csv report.html; do [ -f "$name/$f" ] || fail "$name: no $f"; done
  grep -q "cells' table only" "$name/report.html" || fail "$name: report.html is not gisim's own page"
  ls "$name"/*.png >/dev/null 2>&1 && fail "$name: a plot was drawn"
  echo "ok: $name: $(grep 'no plots' "$name.log")"
}

run_without_plots no_python "$dir/no/python3 could not run" GISIM_PYTHON="$dir/no/python3"

mkdir -p hide/matplotlib
echo 'raise ImportError("hidden by test_plot_fallbacks.sh")' >hide/matplotlib/__init__.py
run_without_plots no_matplotlib "cannot import matplotlib" GISIM_PYTHON="$python" PYTHONPATH="$dir/hide"

printf '#!/bin/sh\nsleep 60\n' >hung_python
chmod +x hung_python
start=$(date +%s)
run_without_plots hung "did not finish within 2 s \(wall clock\)" GISIM_PYTHON="$dir/hung_python" GISIM_PLOT_TIMEOUT_S=2
took=$(($(date +%s) - start))
[ "$took" -lt 30 ] || fail "gisim run waited $took s for a hung plotting module"
finish
