#!/usr/bin/env bash
# An emulated cluster on one machine: N+1 Linux network namespaces (one per MPI rank: the master
# and N slaves), each joined to a bridge by a veth pair, every link shaped by tc's token bucket
# (tbf) in both directions. This kernel has tbf but no netem, so the rate comes from tbf and the
# latency is the veth path's own. MPICH (ch4:ucx) is launched from the master's namespace with
# hydra's rsh launcher pointed at tools/testbed_rsh.sh, which runs each proxy with `ip netns exec`
# in the namespace that owns the target address; UCX is forced onto TCP over that namespace's eth0.
#
# usage: tools/testbed.sh up SLAVES RATE [--name NAME] [--bucket BYTES] [--dry-run]
#        tools/testbed.sh down [--name NAME] [--dry-run]
#        tools/testbed.sh run [--name NAME] -- COMMAND [ARGS...]   COMMAND runs in the master's namespace
#        tools/testbed.sh with SLAVES RATE [--name NAME] [--bucket BYTES] -- COMMAND [ARGS...]   up, run, down (always)
#        tools/testbed.sh mpich-args [--name NAME] [--ucx-protocol PROTOCOL]   gisim options that place ranks on the testbed
#        tools/testbed.sh --help                     this text
# SLAVES: 1..32. RATE: tc rate, a number and a unit among kbit mbit gbit (e.g. 1gbit, 100mbit).
# NAME:   a prefix for what it creates (letters, digits; at most 8), default gisimtb.
# BYTES:  tbf's bucket, 1600 to 16777216 bytes; default 0.4 ms of RATE, at least 4542 (see rate_bytes).
# PROTOCOL: UCX's protocol choice, eager (every size eager: UCX_RNDV_THRESH=inf, the default here)
#         or default (UCX's own selection: rendezvous above its threshold).
# Needs root (network namespaces, tc). Creates nothing outside its namespaces except the state
# folder /run/NAME (hostfile, launcher script's map); `down` removes exactly what `up` recorded.
# Exit status: 0 done, 64 a usage error (a bad or missing argument, as gisim's), 3 not root,
# 1 a command failed (what was created is removed).
set -u

usage() {  # to stdout for --help (exit 0), else to stderr as the usage error it is
  if [ "${1:-}" = help ]; then
    sed -n '/^# usage:/,/^# Exit status/p' "$0" | sed 's/^# \{0,1\}//'
    exit 0
  fi
  sed -n '/^# usage:/,/^# Exit status/p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 64
}
fail_args() {
  echo "testbed.sh: error: $* (testbed.sh --help)" >&2
  exit 64
}

here=$(cd "$(dirname "$0")" && pwd)
cmd=${1:-}
[ -n "$cmd" ] || usage
shift
case "$cmd" in up | down | run | with | mpich-args) ;; -h | --help) usage help ;; *) fail_args "unknown command '$cmd' (up, down, run, with, mpich-args)" ;; esac

slaves="" rate="" name=gisimtb dry=0 bucket_arg= protocol=eager
if [ "$cmd" = up ] || [ "$cmd" = with ]; then
  [ $# -ge 2 ] || fail_args "$cmd needs SLAVES and RATE (e.g. $cmd 1 1gbit)"
  slaves=$1 rate=$2
  shift 2
  [[ "$slaves" =~ ^[0-9]+$ ]] && [ "$slaves" -ge 1 ] && [ "$slaves" -le 32 ] ||
    fail_args "SLAVES must be a whole number from 1 to 32, got '$slaves'"
  [[ "$rate" =~ ^[0-9]+(\.[0-9]+)?(kbit|mbit|gbit)$ ]] && ! [[ "$rate" =~ ^0+(\.0+)?[kmg]bit$ ]] ||
    fail_args "RATE must be a positive number followed by kbit, mbit or gbit (e.g. 1gbit, 100mbit), got '$rate'"
fi
command_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --name)
      [ $# -ge 2 ] || fail_args "--name needs a value"
      name=$2
      shift 2
      ;;
    --bucket)
      [ $# -ge 2 ] || fail_args "--bucket needs a value"
      bucket_arg=$2
      shift 2
      ;;
    --ucx-protocol)
      [ $# -ge 2 ] || fail_args "--ucx-protocol needs a value"
      protocol=$2
      shift 2
      [ "$cmd" = mpich-args ] || fail_args "--ucx-protocol is for mpich-args, not $cmd"
      [ "$protocol" = eager ] || [ "$protocol" = default ] ||
        fail_args "--ucx-protocol must be eager or default, got '$protocol'"
      ;;
    --dry-run)
      dry=1
      shift
      ;;
    --)
      shift
      command_args=("$@")
      break
      ;;
    *) fail_args "unexpected argument '$1' for $cmd" ;;
  esac
done
[[ "$name" =~ ^[a-z][a-z0-9]{0,7}$ ]] || fail_args "--name must be a lowercase letter then up to 7 letters or digits, got '$name'"
if [ -n "$bucket_arg" ]; then
  [ "$cmd" = up ] || [ "$cmd" = with ] || fail_args "--bucket is for up and with, not $cmd"
  [[ "$bucket_arg" =~ ^[0-9]+$ ]] && [ "$bucket_arg" -ge 1600 ] && [ "$bucket_arg" -le 16777216 ] ||
    fail_args "--bucket must be a whole number of bytes from 1600 to 16777216, got '$bucket_arg'"
fi
if [ "$cmd" = run ] || [ "$cmd" = with ]; then
  [ ${#command_args[@]} -gt 0 ] || fail_args "$cmd needs a command after --"
fi

state=/run/$name
switch_ns=$name-sw
host_ns() { echo "$name-ns$1"; }
address() { echo "10.231.0.$(($1 + 1))"; }

# The rate in bytes per second. The default bucket is 0.4 ms of it, at least three full-size
# frames (4542 B): every byte of bucket is a burst at the veth's speed, which no real link has, and
# 0.4 ms is the least that kept the rate here across the kernel's timer wake-ups (1gbit, one-way
# ping-pong bandwidth at 2 MB: 16 KB 92 MB/s, 32 KB 116, 48 KB 120; the TCP goodput of a 1500-byte
# MTU is 95.6% of the rate, 119.5 MB/s). A 1 ms bucket (125 KB) let 134 MB/s through, more than the
# line rate. tbf cuts segmentation-offload packets larger than the bucket into segments.
rate_bytes() {
  local n=${rate%[kmg]bit} unit=${rate: -4}
  local mult
  case "$unit" in kbit) mult=125 ;; mbit) mult=125000 ;; gbit) mult=125000000 ;; esac
  awk -v n="$n" -v m="$mult" 'BEGIN { printf "%d", n * m }'
}

run_or_echo() {
  if [ $dry -eq 1 ]; then
    echo "$*"
  else
    "$@" || {
      echo "testbed.sh: failed: $*" >&2
      return 1
    }
  fi
}

need_root() {
  [ $dry -eq 1 ] && return 0
  if [ "$(id -u)" -ne 0 ]; then
    echo "testbed.sh: needs root: it creates network namespaces, veth pairs and tc queues (run it with sudo)" >&2
    exit 3
  fi
}

teardown() {
  # Only what `up` recorded in the state folder, so a foreign namespace is never touched.
  if [ $dry -eq 1 ]; then
    echo "ip netns delete $switch_ns"
    echo "ip netns delete $(host_ns 0) ... (every namespace listed in $state/namespaces)"
    echo "rm -r $state"
    return 0
  fi
  [ -f "$state/namespaces" ] || {
    echo "testbed.sh: nothing to tear down for '$name' (no $state/namespaces)" >&2
    return 0
  }
  local ns pids
  while read -r ns; do
    [ -n "$ns" ] || continue
    # Processes still inside (a hung MPI rank) would keep the namespace alive and spin a core.
    pids=$(ip netns pids "$ns" 2>/dev/null)
    if [ -n "$pids" ]; then
      echo "testbed.sh: stopping processes left in $ns: $pids" >&2
      kill $pids 2>/dev/null
      sleep 1
      kill -9 $(ip netns pids "$ns" 2>/dev/null) 2>/dev/null
    fi
    ip netns delete "$ns" 2>/dev/null
  done <"$state/namespaces"
  rm -f "$state/namespaces" "$state/hostfile" "$state/hosts" "$state/rate"
  rmdir "$state" 2>/dev/null
  echo "testbed.sh: '$name' torn down"
}

setup() {
  if [ $dry -eq 0 ] && [ -e "$state" ]; then
    echo "testbed.sh: '$name' is already up ($state exists); run: tools/testbed.sh down --name $name" >&2
    exit 1
  fi
  local bucket=$bucket_arg
  if [ -z "$bucket" ]; then
    bucket=$(($(rate_bytes) * 4 / 10000))
    [ "$bucket" -ge 4542 ] || bucket=4542
  fi
  run_or_echo mkdir -p "$state" || return 1
  record() { [ $dry -eq 1 ] || echo "$1" >>"$state/namespaces"; }
  run_or_echo ip netns add "$switch_ns" && record "$switch_ns" || return 1
  run_or_echo ip -n "$switch_ns" link add br0 type bridge || return 1
  run_or_echo ip -n "$switch_ns" link set br0 up || return 1
  [ $dry -eq 1 ] || : >"$state/hostfile"
  local i ns
  for i in $(seq 0 "$slaves"); do
    ns=$(host_ns "$i")
    run_or_echo ip netns add "$ns" && record "$ns" || return 1
    run_or_echo ip -n "$switch_ns" link add "p$i" type veth peer name eth0 netns "$ns" || return 1
    run_or_echo ip -n "$switch_ns" link set "p$i" master br0 up || return 1
    run_or_echo ip -n "$ns" addr add "$(address "$i")/24" dev eth0 || return 1
    run_or_echo ip -n "$ns" link set eth0 up || return 1
    run_or_echo ip -n "$ns" link set lo up || return 1
    # Both directions of the link: the host's egress and the switch port's egress towards it.
    run_or_echo ip netns exec "$ns" tc qdisc add dev eth0 root tbf rate "$rate" burst "$bucket" latency 100ms || return 1
    run_or_echo ip netns exec "$switch_ns" tc qdisc add dev "p$i" root tbf rate "$rate" burst "$bucket" latency 100ms || return 1
    if [ $dry -eq 0 ]; then
      echo "$(address "$i")" >>"$state/hostfile"
      echo "$(address "$i") $ns" >>"$state/hosts"
    fi
  done
  [ $dry -eq 1 ] || echo "$rate" >"$state/rate"
  echo "testbed.sh: '$name' up: master + $slaves slaves at $rate (tbf bucket $bucket B), hostfile $state/hostfile" >&2
}

mpich_args() {
  # hydra: rsh launcher through the namespace script, control traffic over the master's eth0;
  # UCX: TCP only, over eth0 (no shared memory between namespaces); eager at every size unless
  # PROTOCOL is default: UCX's TCP rendezvous stalls when the receive is posted late (measured on
  # this testbed: a 1-slave, 1,000-photon worst-case frame took 350-400 ms wall with rendezvous,
  # 34 ms median without).
  local eager=""
  [ "$protocol" = eager ] && eager="--launcher-arg=-genv --launcher-arg=UCX_RNDV_THRESH --launcher-arg=inf"
  echo "--hostfile $state/hostfile --launcher-arg=-launcher --launcher-arg=rsh" \
    "--launcher-arg=-launcher-exec --launcher-arg=$here/testbed_rsh.sh --launcher-arg=-iface --launcher-arg=eth0" \
    "--launcher-arg=-genv --launcher-arg=UCX_TLS --launcher-arg=tcp,self" \
    "--launcher-arg=-genv --launcher-arg=UCX_NET_DEVICES --launcher-arg=eth0" \
    $eager "--launcher-arg=-genv --launcher-arg=GISIM_TESTBED_NAME --launcher-arg=$name"
}

run_inside() {
  if [ $dry -eq 1 ]; then
    echo "ip netns exec $(host_ns 0) env GISIM_TESTBED_NAME=$name ${command_args[*]}"
    return 0
  fi
  [ -f "$state/hosts" ] || {
    echo "testbed.sh: '$name' is not up (no $state/hosts); run: tools/testbed.sh up SLAVES RATE --name $name" >&2
    return 1
  }
  ip netns exec "$(host_ns 0)" env GISIM_TESTBED_NAME="$name" UCX_TLS=tcp,self UCX_NET_DEVICES=eth0 "${command_args[@]}"
}

case "$cmd" in
  up)
    need_root
    setup || {
      teardown
      exit 1
    }
    ;;
  down)
    need_root
    teardown
    ;;
  run)
    need_root
    run_inside
    exit $?
    ;;
  with)
    need_root
    trap teardown EXIT
    trap 'exit 130' INT TERM
    setup || exit 1
    run_inside
    exit $?
    ;;
  mpich-args) mpich_args ;;
esac
