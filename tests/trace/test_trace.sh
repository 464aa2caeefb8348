#!/usr/bin/env bash
# gisim run --trace on a shipped physical scenario (physical_cornell_vm, cut to one small cell: 2
# slaves, 1,000 photons, 2 frames), on one back end: trace.json must be valid against the trace-event
# schema and agree with frames.jsonl (tests/trace/check_trace.py: each rank's spans add up to its
# breakdown within TOLERANCE of the frame time). Modes:
#   smpi     the simulated clock (tolerance 1e-6: the spans are the breakdown's own readings), and
#            frames.jsonl the same as an untraced run's
#   mpich    the wall clock, real ranks (the same tolerance)
#   timeline the plotting module draws timeline.png from trace.json (plot_results.py)
#   paje     SimGrid's own Paje trace (tracing:yes, tracing/smpi:yes) in the results folder, read by pj_dump -z
#   refusals --trace and tracing/filename values out of range: exit 64 or 2, naming the option
# Skipped (exit 77, with the reason) where python3-jsonschema or pj_dump is missing.
# usage: test_trace.sh GISIM MODE
set -uo pipefail
gisim=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
mode=$2
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
python=${GISIM_TEST_PYTHON:-/usr/bin/python3}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# The shipped scenario with its paths made absolute and its sweep cut to one small cell.
"$python" - "$root/scenarios/physical_cornell_vm.json" "$dir/scenario.json" "$dir/out" <<'PY'
import json, os, sys
src, dst, out = sys.argv[1:4]
s = json.load(open(src))
base = os.path.dirname(os.path.abspath(src))
absolute = lambda p: os.path.normpath(os.path.join(base, p))
s["platform"] = absolute(s["platform"])
s["scene"] = absolute(s["scene"])
s["devices"] = {k: absolute(v) for k, v in s["devices"].items()}
s["sweep"] = {"machines": {"from": 2, "to": 2}, "photons": {"from": 1000, "to": 1000}}
s["cycle"]["frames"] = 2
s["output"] = out
json.dump(s, open(dst, "w"), indent=1)
PY

case "$mode" in
  smpi|mpich)
    "$python" -c "import jsonschema" 2>/dev/null ||
      { echo "SKIP: python3-jsonschema is not installed (Debian: apt-get install python3-jsonschema)"; exit 77; }
    "$gisim" run "$dir/scenario.json" --backend "$mode" --trace 0:2 >"$dir/log" 2>&1 ||
      { cat "$dir/log"; fail "gisim run --backend $mode --trace 0:2"; }
    [ -f "$dir/out/trace.json" ] || fail "no trace.json in the results folder"
    [ ! -e "$dir/out.work" ] || fail "the scratch folder was left behind"
    "$python" "$here/check_trace.py" "$dir/out/trace.json" "$dir/out/frames.jsonl" "$here/trace_event_schema.json" \
      --tolerance 1e-6 || fail "trace.json does not agree with frames.jsonl ($mode)"
    want=$([ "$mode" = smpi ] && echo simulated || echo wall)
    "$python" -c "import json,sys; sys.exit(json.load(open('$dir/out/trace.json'))['otherData']['clock'] != '$want')" ||
      fail "trace.json does not say the $want clock"
    grep -q "^Trace: .*trace.json" "$dir/log" || fail "gisim run does not say where trace.json is"
    if [ "$mode" = smpi ]; then  # tracing reads the simulated clock without moving it
      "$gisim" run "$dir/scenario.json" --output "$dir/untraced" >"$dir/log2" 2>&1 || { cat "$dir/log2"; fail "gisim run untraced"; }
      cmp -s "$dir/out/frames.jsonl" "$dir/untraced/frames.jsonl" || fail "--trace changed frames.jsonl on the simulated clock"
    fi
    echo "ok: $mode trace.json checked"
    ;;
  timeline)
    "$python" -c "import matplotlib" 2>/dev/null ||
      { echo "SKIP: $python has no matplotlib (Debian: apt-get install python3-matplotlib)"; exit 77; }
    "$gisim" run "$dir/scenario.json" --trace 0:1 >"$dir/log" 2>&1 || { cat "$dir/log"; fail "gisim run --trace 0:1"; }
    "$python" "$root/tools/plot_results.py" "$dir/out" --out "$dir/plots" --no-report >"$dir/plot.log" 2>&1 ||
      { cat "$dir/plot.log"; fail "plot_results.py on the traced run"; }
    [ -s "$dir/plots/timeline.png" ] || fail "plot_results.py drew no timeline.png from trace.json"
    echo "ok: timeline.png drawn from trace.json"
    ;;
  paje)
    command -v pj_dump >/dev/null || { echo "SKIP: pj_dump is not installed (Debian: apt-get install pajeng)"; exit 77; }
    (cd "$dir" && "$gisim" run scenario.json --smpi-cfg tracing:yes --smpi-cfg tracing/smpi:yes >log 2>&1) ||
      { cat "$dir/log"; fail "gisim run with tracing:yes"; }
    [ -f "$dir/out/simgrid.trace" ] || fail "no simgrid.trace in the results folder"
    [ ! -e "$dir/simgrid.trace" ] || fail "simgrid.trace written into the current folder"
    # SimGrid 3.32 keys a message's link end by the receive's tag, MPI_ANY_TAG (-444) where a slave
    # receives any tag, and its start by the message's own: pj_dump finds those links incomplete, so
    # it reads with -z (--ignore-incomplete-links); the states are all there.
    pj_dump -z "$dir/out/simgrid.trace" >"$dir/dump" 2>"$dir/dump.err" || { cat "$dir/dump.err"; fail "pj_dump refused the trace"; }
    for state in PMPI_Send PMPI_Recv PMPI_Barrier; do
      grep -q "^State.*$state" "$dir/dump" || fail "pj_dump shows no $state state"
    done
    "$gisim" run "$dir/scenario.json" --output "$dir/named" --smpi-cfg tracing:yes --smpi-cfg tracing/filename:cycle.trace \
      >"$dir/log" 2>&1 || { cat "$dir/log"; fail "gisim run with tracing/filename:cycle.trace"; }
    [ -f "$dir/named/cycle.trace" ] || fail "tracing/filename:cycle.trace is not in the results folder"
    echo "ok: Paje trace read by pj_dump ($(grep -c '^State' "$dir/dump") states)"
    ;;
  refusals)
    expect() {  # STATUS PATTERN COMMAND...
      local status=$1 pattern=$2
      shift 2
      out=$("$@" 2>&1)
      rc=$?
      [ "$rc" -eq "$status" ] && grep -qE -- "$pattern" <<<"$out" || fail "$* -> exit $rc (want $status, /$pattern/): $out"
      echo "ok: exit $rc: ${*: -2}"
    }
    expect 64 "--trace \"1\".*CELL a whole number in 0\.\.0" "$gisim" validate "$dir/scenario.json" --trace 1
    expect 64 "--trace \"0:3\".*FRAMES in 1\.\.2" "$gisim" validate "$dir/scenario.json" --trace 0:3
    expect 64 "--trace \"x\"" "$gisim" run "$dir/scenario.json" --trace x
    expect 64 "put --trace after the scenario" "$gisim" run --trace "$dir/scenario.json"
    expect 64 "--trace.*worst_case traffic" "$gisim" validate "$root/scenarios/paper_vm_sweep.json" --trace
    expect 2 "tracing/filename.*plain file name" "$gisim" validate "$dir/scenario.json" --smpi-cfg tracing/filename:../x.trace
    expect 2 "tracing/filename.*ending in \.trace" "$gisim" validate "$dir/scenario.json" --smpi-cfg tracing/filename:frames.jsonl
    expect 2 "tracing/smpi/format.*allowed: Paje" "$gisim" validate "$dir/scenario.json" --smpi-cfg tracing/smpi/format:TI
    expect 64 "--shard: SimGrid's Paje trace" "$gisim" run "$dir/scenario.json" --shard 1/1 --smpi-cfg tracing:yes
    expect 64 "--trace traces a cell of a whole run" "$gisim" run "$dir/scenario.json" --shard 1/1 --trace
    [ ! -e "$dir/out" ] || fail "a refused command wrote the results folder"
    ;;
  *) echo "usage: test_trace.sh GISIM smpi|mpich|timeline|paje|refusals" >&2; exit 64 ;;
esac
