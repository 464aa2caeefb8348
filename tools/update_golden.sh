#!/usr/bin/env bash
# Rewrites the expected outputs of the shipped scenarios, tests/golden/{corner_cells,full_sweep}/
# <scenario>.{cells,physical_cells}.csv, from the current build, by running the very tests that
# compare them (GISIM_UPDATE_GOLDEN=1 makes them write instead of compare). Only after an intended
# model change: the commit must say what changed and why.
#   tools/update_golden.sh [BUILD_DIR]    (default build)
#   tools/update_golden.sh --help         this text
# Exit status: 0 done, 64 a bad argument, 2 no such build folder; else ctest's.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
. "$here/lib/cli.sh"
case "${1:-}" in -h|--help) tool_help "$0"; exit 0 ;; -*) usage_error "unknown option '$1'" ;; esac
[ $# -le 1 ] || usage_error "one argument at most (BUILD_DIR), got $#"
cd "$here/.."
build=${1:-build}
[ -f "$build/CTestTestfile.cmake" ] || bad_input "BUILD_DIR $build: not a configured build folder"
GISIM_UPDATE_GOLDEN=1 ctest --test-dir "$build" -R '^test_sim_shipped_scenarios:shipped scenario' -j"$(nproc)" \
  --output-on-failure
git status --short tests/golden
