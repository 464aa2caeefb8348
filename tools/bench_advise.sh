#!/usr/bin/env bash
# Benchmark (not a test): gisim advise against an exhaustive full-physical grid over the same bounded
# space, in one run, on one scene and platform: the grid is run once and every target judged from it;
# the advisor is asked once per target. Prints both wall times (the advisor's per question) and
# whether they agree (the same design and slave count), and writes OUT_CSV (default
# results/advise/benchmark.csv), one row per target.
#   tools/bench_advise.sh [--scene SCENARIO] [--platform NAME] [--targets F:E,F:E,...] [--out OUT_CSV]
#   tools/bench_advise.sh --help   this text
# Defaults: scenarios/physical_cornell_gigabit.json, its own platform (gigabit_beowulf), targets
# 30:0.2,60:0.25,200:0.1. gisim: $GISIM, else the source tree's build/sim/gisim.
# The space, both sides: designs master_blocking, master_async, peer_to_peer, replicated,
# image_space, hierarchical x slaves 1, 2, 4 (replicated, 2 replicas a leaf: 2, 4) x photons 1,000 to 8,000 (the grid: 1,000, 2,000, 3,000,
# 5,000, 8,000; the advisor: any count at two significant digits) x wire formats float, compact x
# density rules fixed_k(50), growing_k(20@1000^0.5). The grid's map error is measured once per
# photon count, wire format and rule on the 1-slave blocking master (the float map is the same for
# every design and slave count); every frame time is the physical cycle's. The goal (issue 22):
# the same answer in >= 90 % of the cases, none that misses its targets once checked, and a
# question at most a tenth of the grid's wall time.
# Exit status: 0 done, 64 a bad argument, 2 no gisim or a bad scene; else the failing step's.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
. "$here/lib/cli.sh"
. "$here/lib/locate_gisim.sh"
scene=scenarios/physical_cornell_gigabit.json platform="" targets="30:0.2,60:0.25,200:0.1"
out=results/advise/benchmark.csv
while [ $# -gt 0 ]; do
  case "$1" in
    -h|--help) tool_help "$0"; exit 0 ;;
    --scene) [ $# -ge 2 ] || usage_error "--scene needs a scenario"; scene=$2; shift 2 ;;
    --platform) [ $# -ge 2 ] || usage_error "--platform needs a name"; platform=$2; shift 2 ;;
    --targets) [ $# -ge 2 ] || usage_error "--targets needs F:E,..."; targets=$2; shift 2 ;;
    --out) [ $# -ge 2 ] || usage_error "--out needs a file"; out=$2; shift 2 ;;
    *) usage_error "unknown argument '$1'" ;;
  esac
done
[[ $targets =~ ^[0-9.]+:[0-9.]+(,[0-9.]+:[0-9.]+)*$ ]] || usage_error "--targets must be F:E,F:E,..., got '$targets'"
[ -f "$scene" ] || bad_input "--scene $scene: no such file"
gisim=$(locate_gisim bench_advise.sh) || exit $EXIT_BAD_INPUT
out=$(realpath -m "$out")
scene=$(realpath "$scene")
designs=master_blocking,master_async,peer_to_peer,replicated,image_space,hierarchical
photons="1000 2000 3000 5000 8000"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "load before: $(uptime)"

# The exhaustive grid: one physical run per design and wire format (every slave count and photon
# count as its cells), and the map errors from the 1-slave blocking master.
grid_start=$(date +%s.%N)
/usr/bin/python3 - "$scene" "$tmp" "$designs" "$photons" "$platform" <<'PY'
import json, os, sys
scene, tmp, designs, photons, platform = sys.argv[1], sys.argv[2], sys.argv[3].split(","), sys.argv[4].split(), sys.argv[5]
s = json.load(open(scene))
here = os.path.dirname(scene)
absolute = lambda p: os.path.normpath(os.path.join(here, p))
s["scene"] = absolute(s["scene"])
s["devices"] = {role: absolute(path) for role, path in s["devices"].items()}
s["platform"] = absolute(os.path.join("..", "platforms", platform + ".json")) if platform else absolute(s["platform"])
keys = {"master_blocking": {"distribution": "master", "variant": "blocking"},
        "master_async": {"distribution": "master", "variant": "async"},
        "peer_to_peer": {"distribution": "peer_to_peer"}, "replicated": {"distribution": "replicated"},
        "image_space": {"distribution": "image_space"}, "hierarchical": {"distribution": "hierarchical"}}
rules = {"fixed_k(50)": {"rule": "fixed_k", "k": 50},
         "growing_k(20@1000^0.5)": {"rule": "growing_k", "k": 20, "reference_photons": 1000, "exponent": 0.5}}
counts = [int(p) for p in photons]
back = {"reference": {"photons": 20 * max(counts)},
        "points": {"corner": [60, 60, 559.2], "edge_u": [430, 0, 0], "edge_v": [0, 430, 0], "count": [6, 6],
                   "normal": [0, 0, -1]}}
jobs = []
for d in designs:
    for wire in ("float", "compact"):
        v = json.loads(json.dumps(s))
        v["name"] = f"grid_{d}_{wire}"
        v["cycle"] = {k: x for k, x in v["cycle"].items() if k not in ("variant", "distribution")}
        v["cycle"].update(keys[d]); v["cycle"]["wire_format"] = wire
        # replicated keeps 2 replicas of each leaf: it runs on slave counts they divide
        v["sweep"] = {"machines": [2, 4] if d == "replicated" else [1, 2, 4], "photons": counts}
        v.pop("accuracy", None)
        json.dump(v, open(f"{tmp}/grid_{d}_{wire}.json", "w"), indent=1)
        jobs.append(f"speed {d} {wire} {tmp}/grid_{d}_{wire}.json")
for label, rule in rules.items():
    for wire in ("float", "compact"):
        v = json.loads(json.dumps(s))
        v["name"] = "grid_error"
        v["cycle"].update(keys["master_blocking"]); v["cycle"]["wire_format"] = wire
        v["sweep"] = {"machines": [1], "photons": counts}
        v["accuracy"] = dict(back, density=rule)
        v["output"] = f"{tmp}/errors"  # one folder: the reference map is traced once
        name = f"error_{rule['rule']}_{wire}"
        json.dump(v, open(f"{tmp}/{name}.json", "w"), indent=1)
        jobs.append(f"error {label} {wire} {tmp}/{name}.json")
open(f"{tmp}/jobs", "w").write("\n".join(jobs) + "\n")
PY
while read -r kind what wire file; do
  if [ "$kind" = speed ]; then
    "$gisim" run "$file" --output "$tmp/out_${what}_${wire}" > /dev/null 2> "$tmp/run.log" || { cat "$tmp/run.log" >&2; exit 1; }
  else
    "$gisim" run "$file" --output "$tmp/errors" > /dev/null 2> "$tmp/run.log" || { cat "$tmp/run.log" >&2; exit 1; }
    cp "$tmp/errors/cells.csv" "$tmp/errors_$(basename "$file" .json).csv"
  fi
done < "$tmp/jobs"
grid_wall=$(echo "$(date +%s.%N) - $grid_start" | bc)
echo "exhaustive grid: $(echo "$grid_wall" | xargs printf '%.1f') s wall"

# The advisor, once per target, over the same space.
IFS=, read -ra pairs <<< "$targets"
platform_option=()
[ -n "$platform" ] && platform_option=(--platforms "$platform")
for pair in "${pairs[@]}"; do
  fps=${pair%%:*} error=${pair##*:}
  start=$(date +%s.%N)
  set +e
  "$gisim" advise "$scene" --fps "$fps" --max-error "$error" --designs "$designs" --max-slaves 4 \
    --photons 1000:8000 "${platform_option[@]}" --output "$tmp/advise_$pair" > "$tmp/advise_$pair.txt" 2>&1
  status=$?
  set -e
  echo "$(echo "$(date +%s.%N) - $start" | bc) $status" > "$tmp/advise_$pair.wall"
  echo "advise --fps $fps --max-error $error: exit $status, $(cut -d' ' -f1 "$tmp/advise_$pair.wall" | xargs printf '%.1f') s wall"
done
echo "load after: $(uptime)"

/usr/bin/python3 - "$tmp" "$targets" "$grid_wall" "$out" "$scene" "$platform" <<'PY'
import csv, glob, os, sys
tmp, targets, grid_wall, out, scene, platform = sys.argv[1], sys.argv[2], float(sys.argv[3]), sys.argv[4], sys.argv[5], sys.argv[6]
errors = {}
for f in glob.glob(f"{tmp}/errors_error_*.csv"):
    wire = "compact" if f.endswith("_compact.csv") else "float"
    for r in csv.DictReader(open(f)):
        errors[(int(r["photons"]), wire, r["density_rule"])] = float(r["rms_rel_error"])
cells = []
for d in glob.glob(f"{tmp}/out_*"):
    design, wire = os.path.basename(d)[4:].rsplit("_", 1)
    for r in csv.DictReader(open(f"{d}/cells.csv")):
        cells.append((design, int(r["machines"]), int(r["photons"]), wire, 1000.0 / float(r["mean_frame_ms"])))
columns = ["scene", "platform", "target_fps", "max_error", "design", "slaves", "photons", "wire_format", "density_rule",
           "predicted_fps", "predicted_error", "verified_fps", "verified_error", "exhaustive_design",
           "exhaustive_slaves", "exhaustive_photons", "exhaustive_fps", "exhaustive_error", "agree", "advisor_exit",
           "advisor_wall_s", "exhaustive_wall_s"]
rows = []
for pair in targets.split(","):
    fps, err = map(float, pair.split(":"))
    feasible = [(slaves, -f, design, photons, wire, rule, e) for (design, slaves, photons, wire, f) in cells
                for (p, w, rule), e in errors.items() if p == photons and w == wire and f >= fps and e <= err]
    best = min(feasible) if feasible else None
    wall, status = open(f"{tmp}/advise_{pair}.wall").read().split()
    chosen = {}
    path = f"{tmp}/advise_{pair}/advise.csv"
    if os.path.exists(path):
        chosen = next((r for r in csv.DictReader(open(path)) if r["answer"] == "yes"), {})
    row = {"scene": os.path.basename(scene), "platform": platform or "scenario's", "target_fps": fps, "max_error": err,
           # exit 1: the search found configurations but every one checked by a full run missed
           "design": chosen.get("design", "infeasible" if status == "0" else "none"), "slaves": chosen.get("slaves", ""),
           "photons": chosen.get("photons", ""), "wire_format": chosen.get("wire_format", ""),
           "density_rule": chosen.get("density_rule", ""), "predicted_fps": chosen.get("predicted_fps", ""),
           "predicted_error": chosen.get("predicted_error", ""), "verified_fps": chosen.get("verified_fps", ""),
           "verified_error": chosen.get("verified_error", ""),
           "exhaustive_design": best[2] if best else "infeasible", "exhaustive_slaves": best[0] if best else "",
           "exhaustive_photons": best[3] if best else "", "exhaustive_fps": -best[1] if best else "",
           "exhaustive_error": best[6] if best else "", "advisor_exit": status,
           "advisor_wall_s": round(float(wall), 1), "exhaustive_wall_s": round(grid_wall, 1)}
    same = (row["design"], str(row["slaves"])) == (row["exhaustive_design"], str(row["exhaustive_slaves"]))
    # "none" (every checked configuration missed) gives no answer, as the grid's "infeasible" does
    row["agree"] = "yes" if same or (row["design"] == "none" and not best) else "no"
    rows.append(row)
os.makedirs(os.path.dirname(out), exist_ok=True)
with open(out + ".partial", "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=columns)
    w.writeheader()
    w.writerows(rows)
os.replace(out + ".partial", out)
for r in rows:
    shown = lambda x, f: f % float(x) if x != "" else "-"
    print(f"{r['target_fps']:g} FPS at {r['max_error']:g}: advisor {r['design']} x {r['slaves'] or '-'} "
          f"({r['photons'] or '-'} photons, {r['wire_format'] or '-'}, {r['density_rule'] or '-'}; verified "
          f"{shown(r['verified_fps'], '%.1f')} FPS on the simulated clock, error {shown(r['verified_error'], '%.4f')}; "
          f"exit {r['advisor_exit']}), grid {r['exhaustive_design']} x {r['exhaustive_slaves'] or '-'}: agree {r['agree']}; "
          f"wall {r['advisor_wall_s']} s (advisor) vs {r['exhaustive_wall_s']} s (grid)")
agree = sum(r["agree"] == "yes" for r in rows)
print(f"agreement: {agree} of {len(rows)}; goal >= 90 %; a question within a tenth of the grid's wall: "
      f"{sum(r['advisor_wall_s'] * 10 <= r['exhaustive_wall_s'] for r in rows)} of {len(rows)}")
print(f"wrote {out}")
PY
