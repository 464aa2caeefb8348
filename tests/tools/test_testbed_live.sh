#!/usr/bin/env bash
# tools/testbed.sh for real: master + 1 slave at 100 Mbit/s, the MPICH ping-pong across the
# namespaces, then nothing of the testbed left. Skips (exit 77) without root or namespaces.
# usage: test_testbed_live.sh PINGPONG_MPICH_PROGRAM
set -u
program=${1:?usage: test_testbed_live.sh PINGPONG_MPICH_PROGRAM}
tools="$(cd "$(dirname "$0")/../.." && pwd)/tools"
name=tblive$$
name=${name:0:8}
if [ "$(id -u)" -ne 0 ]; then echo "SKIP: needs root (network namespaces, tc)"; exit 77; fi
if ! ip netns add "${name}-probe" 2>/dev/null; then echo "SKIP: this machine cannot create network namespaces"; exit 77; fi
ip netns delete "${name}-probe"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
# Every hydra and UCX option the testbed needs, as gisim would pass them.
args=(-f "/run/$name/hostfile" -launcher rsh -launcher-exec "$tools/testbed_rsh.sh" -iface eth0
      -genv UCX_TLS tcp,self -genv UCX_NET_DEVICES eth0 -genv UCX_RNDV_THRESH inf -genv GISIM_TESTBED_NAME "$name")
timeout 60 "$tools/testbed.sh" with 1 100mbit --name "$name" -- \
  mpiexec.mpich "${args[@]}" -n 2 "$program" "$out/pp.json" 1000,1000000 3
rc=$?
failures=0
if [ "$rc" -eq 124 ] && [ -f "$out/pp.json" ]; then
  # UCX's TCP transport can hang in MPI_Finalize (openucx/ucx#8738) after the measurement is
  # complete (written and renamed into place first); the testbed is what this test checks.
  echo "note: mpiexec did not end within 60 s after a complete measurement (UCX finalize hang); stopped"
elif [ "$rc" -ne 0 ]; then
  echo "FAIL: the ping-pong on the testbed exited $rc"
  failures=$((failures + 1))
fi
left=$(ps -eo pid= | while read -r p; do ip netns identify "$p" 2>/dev/null; done | grep -c "^$name-")
[ "$left" -eq 0 ] || { echo "FAIL: $left processes left in namespaces of $name"; failures=$((failures + 1)); }
left=$(ip netns list | grep -c "^$name-")
[ "$left" -eq 0 ] || { echo "FAIL: $left namespaces of $name left after 'with'"; failures=$((failures + 1)); }
[ ! -e "/run/$name" ] || { echo "FAIL: /run/$name left after 'with'"; failures=$((failures + 1)); }
if [ -f "$out/pp.json" ]; then
  # 1 MB at 100 Mbit/s (12.5 MB/s) takes at least 80 ms one way; load can only make it slower.
  python3 - "$out/pp.json" <<'PY' || failures=$((failures + 1))
import json, sys
d = json.load(open(sys.argv[1]))
big = [s for s in d["sizes"] if s["bytes"] == 1000000][0]
t = big["one_way_median_s"]
print(f"1 MB one way on the 100 Mbit/s testbed: {t*1e3:.1f} ms wall (shaping floor 80 ms, 79 ms allowed for two 5000-byte buckets)")
sys.exit(0 if t >= 0.079 else 1)
PY
else
  echo "FAIL: no ping-pong output"; failures=$((failures + 1))
fi
[ "$failures" -eq 0 ]
