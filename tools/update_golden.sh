#!/usr/bin/env bash
# Rewrites the expected outputs of the shipped scenarios, tests/golden/{corner_cells,full_sweep}/
# <scenario>.{cells,physical_cells}.csv, from the current build, by running the very tests that
# compare them (GISIM_UPDATE_GOLDEN=1 makes them write instead of compare). Only after an intended
# model change: the commit must say what changed and why.
#   tools/update_golden.sh [BUILD_DIR]    (default build)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
GISIM_UPDATE_GOLDEN=1 ctest --test-dir "$build" -R '^test_sim_shipped_scenarios:shipped scenario' -j"$(nproc)" \
  --output-on-failure
git status --short tests/golden
