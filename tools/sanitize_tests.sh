#!/usr/bin/env bash
# Builds the `sanitize` preset (ASan + UBSan, CUDA off, build-sanitize/) and runs tests under it.
#   tools/sanitize_tests.sh        the core and kernels tests (what CI runs: .ci/run)
#   tools/sanitize_tests.sh --sim  also the sim tests. SimGrid's smpimain is not instrumented, so the
#                                  sanitizer runtimes are preloaded into every process the tests
#                                  start (LD_PRELOAD of libasan and libubsan) and leak detection is off:
#                                  SMPI ranks end without freeing what SimGrid owns.
# A finding stops the test that hit it (halt_on_error) and prints its stack.
#   tools/sanitize_tests.sh --help  this text
# Exit status: 0 every test passed, 64 an unknown argument; else cmake's or ctest's.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
. "$here/lib/cli.sh"
case "${1:-}" in -h|--help) tool_help "$0"; exit 0 ;; --sim|"") ;; *) usage_error "unknown argument '$1' (--sim)" ;; esac
[ $# -le 1 ] || usage_error "one argument at most, got $#"
cd "$here/.."
jobs="${GISIM_JOBS:-$(nproc)}"
export ASAN_OPTIONS="detect_leaks=0:abort_on_error=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
cmake --preset sanitize >/dev/null
# Every core and kernels test the build defines, so a new one is never left out. (The fuzz runner
# links the whole front end, so under the sanitizers it comes with --sim.)
core_targets=($(cmake --build build-sanitize --target help | grep -oE '\btest_(core|kernels)_[a-z0-9_]+\b' |
                grep -v '^test_kernels_gpu$' | sort -u))
if [[ "${1:-}" == "--sim" ]]; then
  cmake --build build-sanitize -j"$jobs"
  libasan="$(gcc -print-file-name=libasan.so)"
  libubsan="$(gcc -print-file-name=libubsan.so)"
  LD_PRELOAD="$libasan:$libubsan" ctest --test-dir build-sanitize --output-on-failure -j"$jobs" -LE gpu
else
  cmake --build build-sanitize -j"$jobs" --target "${core_targets[@]}"
  ctest --test-dir build-sanitize --output-on-failure -j"$jobs" -LE gpu -R '^(test_core_|test_kernels_)'
fi
