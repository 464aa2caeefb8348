#!/usr/bin/env bash
# hydra's "rsh" for tools/testbed.sh: `testbed_rsh.sh HOST COMMAND...` runs COMMAND in the
# network namespace that owns address HOST (listed in /run/$GISIM_TESTBED_NAME/hosts).
set -u
name=${GISIM_TESTBED_NAME:-gisimtb}
host=${1:?testbed_rsh.sh: no host given}
shift
ns=$(awk -v h="$host" '$1 == h { print $2 }' "/run/$name/hosts" 2>/dev/null)
if [ -z "$ns" ]; then
  echo "testbed_rsh.sh: $host is not a host of testbed '$name' (/run/$name/hosts)" >&2
  exit 1
fi
# hydra passes the proxy's command line as words of one shell command.
exec ip netns exec "$ns" sh -c "$*"
