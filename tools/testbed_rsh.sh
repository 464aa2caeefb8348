#!/usr/bin/env bash
# hydra's "rsh" for tools/testbed.sh: `testbed_rsh.sh HOST COMMAND...` runs COMMAND in the
# network namespace that owns address HOST (listed in /run/$GISIM_TESTBED_NAME/hosts).
# Internal: tools/testbed.sh mpich-args points hydra at it. Exit status: 64 no host given, 1 an
# unknown host; else COMMAND's.
set -u
case "${1:-}" in -h|--help) sed -n '2,5s/^# \{0,1\}//p' "$0"; exit 0 ;; esac
[ $# -ge 1 ] || { echo "testbed_rsh.sh: error: no host given (testbed_rsh.sh HOST COMMAND...)" >&2; exit 64; }
name=${GISIM_TESTBED_NAME:-gisimtb}
host=$1
shift
ns=$(awk -v h="$host" '$1 == h { print $2 }' "/run/$name/hosts" 2>/dev/null)
if [ -z "$ns" ]; then
  echo "testbed_rsh.sh: $host is not a host of testbed '$name' (/run/$name/hosts)" >&2
  exit 1
fi
# hydra passes the proxy's command line as words of one shell command.
exec ip netns exec "$ns" sh -c "$*"
