#!/usr/bin/env bash
# Configures and builds gisim in build/ (Release). nvcc is used when present, never required.
#   tools/build.sh           configure (preset release) and build
#   tools/build.sh --help    this text
# Exit status: 0 built, 64 an argument given; else cmake's.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
. "$here/lib/cli.sh"
case "${1:-}" in -h|--help) tool_help "$0"; exit 0 ;; "") ;; *) usage_error "takes no arguments, got '$1'" ;; esac
cd "$here/.."
cmake --preset release >/dev/null
cmake --build --preset release -j"$(nproc)"
