#!/usr/bin/env bash
# Runs the gisim test suite: installs what is missing, builds, then ctest.
#   ./test.sh           the fast suite (every entry but those labelled "slow"): the edit loop, meant to
#                       take under a minute after the build on a 2-core machine (--fast says the same)
#   ./test.sh --all     every entry: the fast suite and the slow ones (minutes); CI (.ci/run) runs this
#   ./test.sh --slow    the slow entries only: every shipped scenario's full sweep, the installed
#                       gisim running the whole default job and the live network testbed
# Further arguments go to ctest.
set -euo pipefail
cd "$(dirname "$0")"
labels=(-LE slow)
case "${1:-}" in
  --fast) shift ;;
  --all) labels=(); shift ;;
  --slow) labels=(-L slow); shift ;;
esac
tools/install_deps.sh
tools/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc)" ${labels[@]+"${labels[@]}"} "$@"
