#!/usr/bin/env bash
# Checks (or with --fix, applies) the C++ format of every tracked source against .clang-format.
#   tools/check_format.sh          exit 1 naming the files that differ (CI runs this)
#   tools/check_format.sh --fix    rewrite them in place
#   tools/check_format.sh --help   this text
# Exit status: 0 all match, 1 files differ, 2 no clang-format, 64 an unknown argument.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
. "$here/lib/cli.sh"
case "${1:-}" in -h|--help) tool_help "$0"; exit 0 ;; --fix|"") ;; *) usage_error "unknown argument '$1' (--fix)" ;; esac
[ $# -le 1 ] || usage_error "one argument at most, got $#"
cd "$here/.."
command -v clang-format >/dev/null || { echo "check_format: clang-format is not installed (apt-get install clang-format)" >&2; exit 2; }
mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.cu' '*.cuh')
if [ "${1:-}" = "--fix" ]; then
  clang-format -i "${files[@]}"
  exit 0
fi
differ=()
for f in "${files[@]}"; do
  clang-format --dry-run -Werror "$f" >/dev/null 2>&1 || differ+=("$f")
done
if [ ${#differ[@]} -gt 0 ]; then
  printf 'check_format: %d files differ from .clang-format (tools/check_format.sh --fix):\n' "${#differ[@]}" >&2
  printf '  %s\n' "${differ[@]}" >&2
  exit 1
fi
echo "check_format: ${#files[@]} files match .clang-format ($(clang-format --version | head -1))"
