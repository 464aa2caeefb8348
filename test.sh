#!/usr/bin/env bash
# Runs the gisim test suite: installs what is missing, builds, then ctest.
#   ./test.sh           the fast suite (every entry but those labelled "slow")
#   ./test.sh --slow    the slow entries only: every shipped scenario's full sweep
# CI (.ci/run) runs both. Further arguments go to ctest.
set -euo pipefail
cd "$(dirname "$0")"
labels=(-LE slow)
if [ "${1:-}" = "--slow" ]; then
  labels=(-L slow)
  shift
fi
tools/install_deps.sh
tools/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc)" "${labels[@]}" "$@"
