#!/usr/bin/env bash
# Runs the whole gisim test suite: installs what is missing, builds, then ctest.
set -euo pipefail
cd "$(dirname "$0")"
tools/install_deps.sh
tools/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc)" "$@"
# The core and kernels tests and the fuzz CI run again under ASan + UBSan (issue 14).
if [[ "${GISIM_SKIP_SANITIZE:-0}" != 1 ]]; then tools/sanitize_tests.sh; fi
