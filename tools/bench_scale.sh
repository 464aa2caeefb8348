#!/usr/bin/env bash
# Benchmark (not a test): gisim at large node counts against the goals of issue 11, with a plain
# SMPI skeleton of the same fan-out messages (tests/bench/fanout_skeleton.cpp) run in the same
# benchmark run on the same generated platform and smpirun options, as the baseline.
#
# Stages (sizes by environment variable; the defaults fit a shared 2-core machine, the goals' own
# sizes are given beside each figure, run them with the variables shown):
#   1. worst case, WC_SLAVES (default "1024 4096"; goal 16384) x WC_PHOTONS (20000) x 2 frames on
#      platforms/gigabit_cluster.json: gisim wall <= 2x the skeleton's; gisim memory <= 1 GB at 16,384;
#      and at 16,384 gisim wall and memory each <= 1.2x the skeleton's (issue 26). The skeleton runs on
#      the platform.xml, hostfile and smpirun options `gisim platform --slaves N` writes, which are what
#      gisim run generates for N slaves; the options gisim ran with (its summary.json) are checked
#      against them and the line says whether they match. CPU seconds (user + system) are shown beside
#      each wall figure: on a shared machine they move less with the load than wall seconds do. A third
#      run, the skeleton charging the platform's modelled compute where gisim does (its simulated frame
#      times checked equal to gisim's), separates gisim's own cost from what SimGrid costs for gisim's
#      simulated timeline. gisim's simulations preload jemalloc where it is installed
#      (sim/frontend/launch/smpi_allocator.hpp; its wall_clock.json says which allocator ran): the
#      skeleton runs as a plain SMPI program (glibc's allocator) and, where gisim's ran with another,
#      again with that one, and both ratios are shown.
#   2. physical, PHYS_BIG_SLAVES (default 256; goal 4096) slaves on the 1M-triangle scene: completes
#   3. physical, PHYS_SLAVES (default 256; goal 1024) x PHYS_PHOTONS (default 200000; goal 1000000)
#      on the Cornell box: gisim memory <= 4 GB
#   4. a worst-case sweep of 1-256 slaves x {20000, SWEEP_BIG_PHOTONS (default 200000; goal 1000000)}:
#      the share of the launch's wall spent outside frames (setup, allocation), goal < 50%
# STAGES (default "1 2 3 4") picks stages; REPEAT (default 1) runs each figure that many times and
# quotes the median. Memory is the peak resident set of the largest process (GNU time's maxrss;
# under SMPI every rank lives in the one simulation process). Each run is cut at CASE_TIMEOUT
# seconds of wall (default 1500) and then reported as not completed.
#
#   tools/bench_scale.sh [--long]
#   tools/bench_scale.sh --help    this text
# gisim: $GISIM, else BUILD's sim/gisim when BUILD is set, else the source tree's build/sim/gisim;
# the skeleton: BUILD (default build)'s tests/bench/fanout_skeleton.so.
# Exit status: 0 done, 64 an unknown argument, 2 no gisim or skeleton.
# --long: the goals' own sizes (long: tens of minutes on 2 cores): WC_SLAVES="1024 16384",
# PHYS_BIG_SLAVES=4096, PHYS_SLAVES=1024, PHYS_PHOTONS=1000000, SWEEP_BIG_PHOTONS=1000000 (each
# still overridable by its variable).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
. "$here/lib/cli.sh"
. "$here/lib/locate_gisim.sh"
case "${1:-}" in -h|--help) tool_help "$0"; exit 0 ;; esac
cd "$here/.."
if [ "${1:-}" = "--long" ]; then
  WC_SLAVES=${WC_SLAVES:-1024 16384}
  PHYS_BIG_SLAVES=${PHYS_BIG_SLAVES:-4096}
  PHYS_SLAVES=${PHYS_SLAVES:-1024}
  PHYS_PHOTONS=${PHYS_PHOTONS:-1000000}
  SWEEP_BIG_PHOTONS=${SWEEP_BIG_PHOTONS:-1000000}
  shift
fi
[ $# -eq 0 ] || usage_error "unknown argument '$1' (--long)"
case_timeout=${CASE_TIMEOUT:-1500}
build=${BUILD:-build}
gisim=$(GISIM=${GISIM:-${BUILD:+$BUILD/sim/gisim}} locate_gisim bench_scale.sh) || exit $EXIT_BAD_INPUT
skeleton=$build/tests/bench/fanout_skeleton.so
[ -f "$skeleton" ] || bad_input "$skeleton: no skeleton; build fanout_skeleton in $build first"
stages=${STAGES:-1 2 3 4}
repeat=${REPEAT:-1}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "bench_scale: $(date -u +%FT%TZ), load: $(uptime | sed 's/.*load average/load average/')"

# Runs "$@" REPEAT times; prints "median_wall_s median_maxrss_kB cpu_s" (GNU time; the CPU seconds,
# user + system, of the run with the median wall).
timed() {
  for _ in $(seq "$repeat"); do
    /usr/bin/time -f "%e %M %U %S" -o "$work/time" timeout "$case_timeout" "$@" > "$work/log" 2>&1 ||
      { echo "bench_scale: failed or cut at $case_timeout s: $*" >&2; tail -5 "$work/log" >&2; echo "nan nan nan"; return; }
    awk '{print $1, $2, $3 + $4}' "$work/time"
  done | sort -n | awk '{w[NR]=$1; m[NR]=$2; c[NR]=$3} END {i=int((NR+1)/2); print w[i], m[i], c[i]}'
}
verdict() {  # a figure from a failed or cut run (nan, inf) decides nothing
  case "$1" in *nan*|*inf*) echo "not measured (a run failed or was cut)"; return ;; esac
  if awk "BEGIN{exit !($1)}"; then echo "met"; else echo "NOT met"; fi
}
scenario() {  # name platform traffic machines photons frames [extra json]
  cat > "$work/$1.json" <<JSON
{"name": "$1", "platform": "$PWD/platforms/$2", "cycle": {"traffic": "$3", "bounce_limit": ${BOUNCE:-3}, "frames": $6 $8},
 "sweep": {"machines": $4, "photons": $5}, "output": "$work/$1.out" $7}
JSON
  echo "$work/$1.json"
}

# The fan-out skeleton, timed, on the platform.xml, hostfile and smpirun options `gisim platform
# --slaves N` wrote: N PHOTONS LIBRARY [COSTS...] (LIBRARY: an allocator to preload, "" for none;
# COSTS: the modelled compute's, MESSAGE_S ELEMENT_S). Its output stays in $work/log.
skeleton_timed() {
  local n=$1 photons=$2 library=$3
  shift 3
  timed env ${library:+LD_PRELOAD="$library"} smpirun -platform "$work/plat$n/platform.xml" -hostfile "$work/plat$n/hostfile" \
    -np $((n + 1)) -no-privatize --cfg=smpi/simulate-computation:no --cfg=smpi/wtime:0 $(cat "$work/plat$n/smpirun_cfg.txt") \
    --log=root.thres:warning "$skeleton" "$photons" 2 3 36 "$@"
}

# The skeleton again, charging the platform's modelled compute where gisim's worst case does: gisim's
# simulated timeline (its frame times are checked against gisim's frames.jsonl) with none of gisim's
# code, so gisim against it is what gisim's own code costs. Args: slaves photons gisim_wall gisim_cpu
# gisim_maxrss_kB (gisim's run of the same cell, in $work/wc<slaves>.out) [allocator library gisim's
# simulation preloaded, which this skeleton then preloads too].
modelled_skeleton() {
  local n=$1 photons=$2 gw=$3 gc=$4 gm=$5 library=${6:-} costs
  costs=$(python3 - "$PWD/platforms/gigabit_cluster.json" <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))["parameters"]
message = {p[k]["value"] for k in ("master_message_overhead", "slave_message_overhead")}
element = {p[k]["value"] for k in ("master_element_cost", "slave_element_cost")}
print("%r %r" % (message.pop(), element.pop()) if len(message) == 1 and len(element) == 1 else "")
PY
)
  if [ -z "$costs" ]; then
    echo "          skeleton with gisim's modelled compute: not run (the master's and slaves' costs differ)"
    return
  fi
  read -r message_s element_s <<< "$costs"
  read -r mw mm mc < <(skeleton_timed "$n" "$photons" "$library" "$message_s" "$element_s")
  local same
  same=$(python3 - "$work/wc$n.out/frames.jsonl" "$work/log" <<'PY'
import json, re, sys
gisim = [json.loads(line)["frame_s"] for line in open(sys.argv[1]) if line.strip()]
skeleton = [float(m.group(1)) for m in re.finditer(r"fanout_skeleton frame \d+: (\S+) s simulated", open(sys.argv[2]).read())]
equal = len(gisim) == len(skeleton) and all(abs(a - b) <= 1e-9 * abs(a) for a, b in zip(gisim, skeleton))
print("yes" if equal else "NO (gisim %s, skeleton %s)" % (gisim, skeleton))
PY
) || same="not checked (no frames from one of them)"
  printf "          skeleton with gisim's modelled compute (%s s a message, %s s an element, simulated; gisim's frame-start barrier; allocator %s): %.1f s wall, %.1f s CPU, %.3f GB; its simulated frame times equal gisim's (within 1e-9): %s\n" \
    "$message_s" "$element_s" "${library:-glibc}" "$mw" "$mc" "$(awk "BEGIN{print $mm/1e6}")" "$same"
  printf "          gisim/that skeleton (gisim's own code, beyond what SimGrid costs for the same simulated timeline): wall %s, CPU %s, memory %s\n" \
    "$(awk "BEGIN{printf \"%.2f\", $gw / $mw}")" "$(awk "BEGIN{printf \"%.2f\", $gc / $mc}")" "$(awk "BEGIN{printf \"%.2f\", $gm / $mm}")"
}

if [[ " $stages " == *" 1 "* ]]; then
  photons=${WC_PHOTONS:-20000}
  echo "1. worst case x $photons photons x 2 frames, platforms/gigabit_cluster.json (wall s, CPU s, peak GB)"
  for n in ${WC_SLAVES:-1024 4096}; do
    "$gisim" platform platforms/gigabit_cluster.json --slaves "$n" --out "$work/plat$n" > /dev/null
    read -r sw sm sc < <(skeleton_timed "$n" "$photons" "")
    s=$(scenario "wc$n" gigabit_cluster.json worst_case "[$n]" "[$photons]" 2 "" "")
    read -r gw gm gc < <(timed "$gisim" run "$s")
    ratio=$(awk "BEGIN{printf \"%.2f\", $gw / $sw}")
    memory_ratio=$(awk "BEGIN{printf \"%.2f\", $gm / $sm}")
    printf "   %5d slaves: gisim %.1f s wall, %.1f s CPU, %.3f GB; skeleton %.1f s wall, %.1f s CPU, %.3f GB\n" \
      "$n" "$gw" "$gc" "$(awk "BEGIN{print $gm/1e6}")" "$sw" "$sc" "$(awk "BEGIN{print $sm/1e6}")"
    printf "          gisim/skeleton (a plain SMPI program, glibc's allocator): wall %s (goal <= 1.2: %s; <= 2: %s), CPU %s, memory %s (goal <= 1.2: %s)" \
      "$ratio" "$(verdict "$ratio <= 1.2")" "$(verdict "$ratio <= 2")" "$(awk "BEGIN{printf \"%.2f\", $gc / $sc}")" \
      "$memory_ratio" "$(verdict "$memory_ratio <= 1.2")"
    if [ "$n" -ge 16384 ]; then printf "; memory goal <= 1 GB: %s" "$(verdict "$gm <= 1e6")"; fi
    echo
    # wall_clock.json's "smpi_allocator": name, library (preloaded; "" for glibc's) and why.
    read -r allocator library < <(python3 -c 'import json,sys; a=json.load(open(sys.argv[1]))["smpi_allocator"]; print(a["name"], a["library"])' \
      "$work/wc$n.out/wall_clock.json" 2> /dev/null || echo "unknown")
    echo "          gisim's simulation ran with the allocator: $allocator${library:+ ($library)}"
    if [ -n "$library" ]; then
      read -r jw jm jc < <(skeleton_timed "$n" "$photons" "$library")
      jratio=$(awk "BEGIN{printf \"%.2f\", $gw / $jw}")
      jmemory=$(awk "BEGIN{printf \"%.2f\", $gm / $jm}")
      printf "          skeleton with gisim's allocator (LD_PRELOAD=%s): %.1f s wall, %.1f s CPU, %.3f GB; gisim/that skeleton: wall %s (<= 1.2: %s), CPU %s, memory %s (<= 1.2: %s)\n" \
        "$library" "$jw" "$jc" "$(awk "BEGIN{print $jm/1e6}")" "$jratio" "$(verdict "$jratio <= 1.2")" \
        "$(awk "BEGIN{printf \"%.2f\", $gc / $jc}")" "$jmemory" "$(verdict "$jmemory <= 1.2")"
    fi
    modelled_skeleton "$n" "$photons" "$gw" "$gc" "$gm" "$library"
    # The skeleton ran on what `gisim platform` wrote; gisim's summary says which options it ran with.
    gisim_cfg=$(python3 -c 'import json,sys; [print("--cfg=%s:%s" % kv) for kv in json.load(open(sys.argv[1]))["smpirun_cfg"].items()]' \
      "$work/wc$n.out/summary.json" 2> /dev/null || echo "(no summary)")
    if [ "$gisim_cfg" = "$(cat "$work/plat$n/smpirun_cfg.txt")" ]; then
      echo "          skeleton on the platform.xml and hostfile gisim platform --slaves $n wrote (gisim run generates its own by the same code) and the same smpirun options as gisim ran with (its summary.json): yes, $(tr '\n' ' ' < "$work/plat$n/smpirun_cfg.txt")"
    else
      echo "          the same smpirun options as gisim ran with: NO (gisim: $(echo $gisim_cfg); skeleton: $(tr '\n' ' ' < "$work/plat$n/smpirun_cfg.txt"))"
    fi
  done
  echo "   goal size: WC_SLAVES=16384"
fi

if [[ " $stages " == *" 2 "* ]]; then
  n=${PHYS_BIG_SLAVES:-256}
  s=$(scenario big$n gigabit_cluster.json physical "[$n]" "[20000]" 1 \
    ", \"scene\": \"$PWD/scenarios/scenes/big_sphere_room.json\", \"devices\": {\"master\": \"$PWD/platforms/devices/cpu_core.json\", \"slave\": \"$PWD/platforms/devices/h100.json\"}" \
    ", \"variant\": \"async\", \"wire_format\": \"compact\"")
  read -r w m _ < <(BOUNCE=5 timed "$gisim" run "$s")
  printf "2. physical, 1M-triangle scene, %d slaves x 20000 photons x 1 frame: %.1f s wall, %.2f GB peak; completes: %s (goal size PHYS_BIG_SLAVES=4096)\n" \
    "$n" "$w" "$(awk "BEGIN{print $m/1e6}")" "$([ "$w" != nan ] && echo yes || echo NO)"
fi

if [[ " $stages " == *" 3 "* ]]; then
  n=${PHYS_SLAVES:-256}; p=${PHYS_PHOTONS:-200000}
  s=$(scenario cornell$n gigabit_cluster.json physical "[$n]" "[$p]" 1 \
    ", \"scene\": \"$PWD/scenarios/scenes/cornell_box.json\", \"devices\": {\"master\": \"$PWD/platforms/devices/cpu_core.json\", \"slave\": \"$PWD/platforms/devices/gtx680.json\"}" "")
  read -r w m _ < <(BOUNCE=5 timed "$gisim" run "$s")
  printf "3. physical, Cornell box, %d slaves x %d photons x 1 frame: %.1f s wall, %.2f GB peak (goal <= 4 GB at 1024 x 1000000: PHYS_SLAVES=1024 PHYS_PHOTONS=1000000): %s at this size\n" \
    "$n" "$p" "$w" "$(awk "BEGIN{print $m/1e6}")" "$(verdict "$m <= 4e6")"
fi

if [[ " $stages " == *" 4 "* ]]; then
  big=${SWEEP_BIG_PHOTONS:-200000}
  s=$(scenario sweep256 gigabit_cluster.json worst_case "[1, 2, 4, 8, 16, 32, 64, 128, 256]" "[20000, $big]" 1 "" "")
  read -r w m _ < <(timed "$gisim" run "$s")
  read -r launch frames < <(python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); print(j["launch_wall_s"], j["frames_wall_total_s"])' "$work/sweep256.out/wall_clock.json")
  share=$(awk "BEGIN{printf \"%.0f\", 100 * (1 - $frames / $launch)}")
  printf "4. worst-case sweep 1-256 slaves x {20000, %d} photons x 1 frame: %.1f s wall, %.2f GB peak; outside frames %s%% of the launch's %.1f s wall (goal < 50%%: %s; goal size SWEEP_BIG_PHOTONS=1000000)\n" \
    "$big" "$w" "$(awk "BEGIN{print $m/1e6}")" "$share" "$launch" "$(verdict "$share < 50")"
fi
