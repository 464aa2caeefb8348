#!/usr/bin/env bash
# Runs the gisim test suite: installs what is missing, builds, then ctest. CI (.ci/run) runs this.
#   ./test.sh           every entry: the fast suite and the entries labelled "slow" (minutes)
#   ./test.sh --fast    the fast suite only (every entry but those labelled "slow"): the edit loop,
#                       meant to take under 30 s after the build on a 2-core machine
#   ./test.sh --slow    the slow entries only: every shipped scenario's full sweep, the installed
#                       gisim running the whole default job and the live network testbed
# Further arguments go to ctest.
set -euo pipefail
cd "$(dirname "$0")"
labels=()
case "${1:-}" in
  --fast) labels=(-LE slow); shift ;;
  --slow) labels=(-L slow); shift ;;
esac
tools/install_deps.sh
tools/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc)" ${labels[@]+"${labels[@]}"} "$@"
