#!/usr/bin/env bash
# Benchmark (not a test): gisim advise against an exhaustive full-physical grid over the same bounded
# space, in one run, per scene and platform: the grid is run once per scene and platform and every
# target is judged from it; the advisor is asked once per target. Prints both wall times (the
# advisor's per question) and whether they agree (the same design and slave count, or both
# infeasible), and writes OUT_CSV (default results/advise/benchmark.csv), a row per scene x platform x target.
#   tools/bench_advise.sh [--scenes S1,S2,...] [--platforms P1,P2,...] [--targets F:E,F:E,...]
#                         [--slaves N1,N2,...] [--photons N1,N2,...] [--out OUT_CSV]
#   tools/bench_advise.sh --help   this text
# Defaults: the four shipped physical scenes (scenarios/physical_{cornell,cornell_spheres,specular_room,
# big_scene}_gigabit.json) x platforms gigabit_cluster, ten_gbe_cluster x targets 60:0.15,30:0.12,10:0.1
# x slaves 1,2,4,8,16 x photons 2000,5000,10000,20000,50000. gisim: $GISIM, else the source tree's
# build/sim/gisim.
# The space, both sides: designs master_blocking, master_async, peer_to_peer, replicated,
# image_space, hierarchical x the slave counts (replicated, 2 replicas a leaf: the even ones) x the
# photon counts (the advisor gets the same list, --photons N1,N2,...) x wire formats float, compact x
# density rules fixed_k(50), growing_k(20@1000^0.5). Every frame time of the grid is the physical
# cycle's, on the scenario's frames. The grid's map errors, at the points and against the reference
# map the advisor's accuracy.json names: the float map once per scene, photon count and rule on the
# 1-slave blocking master (it is the same for every design and slave count; that measurement's wall
# time is counted in the grid of each of the scene's platforms); the compact map of every
# configuration itself, in its platform's grid (it differs between designs and slave counts;
# gathered at the master, in runs of their own, for the designs that keep it on their slaves). The
# grid's best is the fewest slaves, then the highest FPS, among configurations whose FPS and
# measured map error meet the target. The goal (issue 22): the same answer in >= 90 % of the cases,
# none that misses its targets once checked, and a question at most a tenth of the grid's wall time.
# Exit status: 0 done, 64 a bad argument, 2 no gisim or a bad scene; else the failing step's.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
. "$here/lib/cli.sh"
. "$here/lib/locate_gisim.sh"
root=$(dirname "$here")
scenes=""
for s in cornell cornell_spheres specular_room big_scene; do scenes+="${scenes:+,}$root/scenarios/physical_${s}_gigabit.json"; done
platforms="gigabit_cluster,ten_gbe_cluster" targets="60:0.15,30:0.12,10:0.1"
slaves="1,2,4,8,16" photons="2000,5000,10000,20000,50000"
out=results/advise/benchmark.csv
while [ $# -gt 0 ]; do
  case "$1" in
    -h|--help) tool_help "$0"; exit 0 ;;
    --scenes) [ $# -ge 2 ] || usage_error "--scenes needs scenario files"; scenes=$2; shift 2 ;;
    --platforms) [ $# -ge 2 ] || usage_error "--platforms needs names"; platforms=$2; shift 2 ;;
    --targets) [ $# -ge 2 ] || usage_error "--targets needs F:E,..."; targets=$2; shift 2 ;;
    --slaves) [ $# -ge 2 ] || usage_error "--slaves needs N1,N2,..."; slaves=$2; shift 2 ;;
    --photons) [ $# -ge 2 ] || usage_error "--photons needs N1,N2,..."; photons=$2; shift 2 ;;
    --out) [ $# -ge 2 ] || usage_error "--out needs a file"; out=$2; shift 2 ;;
    *) usage_error "unknown argument '$1'" ;;
  esac
done
[[ $targets =~ ^[0-9.]+:[0-9.]+(,[0-9.]+:[0-9.]+)*$ ]] || usage_error "--targets must be F:E,F:E,..., got '$targets'"
[[ $slaves =~ ^[0-9]+(,[0-9]+)*$ ]] || usage_error "--slaves must be N1,N2,..., got '$slaves'"
[[ $photons =~ ^[0-9]+(,[0-9]+)+$ ]] || usage_error "--photons must be at least two counts N1,N2,..., got '$photons'"
[[ $platforms =~ ^[A-Za-z0-9_]+(,[A-Za-z0-9_]+)*$ ]] || usage_error "--platforms must be shipped names P1,P2,..., got '$platforms'"
IFS=, read -ra scene_list <<< "$scenes"
for i in "${!scene_list[@]}"; do scene_list[$i]=$(realpath -m "${scene_list[$i]}"); done
IFS=, read -ra platform_list <<< "$platforms"
IFS=, read -ra target_list <<< "$targets"
for s in "${scene_list[@]}"; do [ -f "$s" ] || bad_input "--scenes $s: no such file"; done
for p in "${platform_list[@]}"; do [ -f "$root/platforms/$p.json" ] || bad_input "--platforms $p: no platforms/$p.json"; done
out=$(realpath -m "$out")
for input in "${scene_list[@]}" "${platform_list[@]/#/$root/platforms/}"; do
  input=$(realpath -m "${input%.json}.json")
  [ "$out" != "$input" ] && [ "$out.partial" != "$input" ] || bad_input "--out $out would write over the input $input"
done
gisim=$(locate_gisim bench_advise.sh) || exit $EXIT_BAD_INPUT
designs=master_blocking,master_async,peer_to_peer,replicated,image_space,hierarchical
max_slaves=${slaves##*,}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
now() { date +%s.%N; }
since() { echo "$(now) - $1" | bc; }
echo "load before: $(uptime)"
echo "space: $designs x slaves $slaves x photons $photons x float, compact x fixed_k(50), growing_k(20@1000^0.5)"

# Writes the grid's scenarios for one scene: KIND=speed (on PLATFORM, one per design and wire format,
# every slave and photon count its cells; the compact ones once per rule with the map measured, in
# runs apart from the frame times for the designs that keep the map on their slaves) or KIND=error
# (the float map: one per rule, 1 slave).
grid_scenarios() {  # KIND SCENE PLATFORM FOLDER ACCURACY_JSON
  /usr/bin/python3 - "$@" "$designs" "$slaves" "$photons" <<'PY'
import json, os, sys
kind, scene, platform, folder, accuracy_file = sys.argv[1:6]
designs, slaves, photons = sys.argv[-3].split(","), [int(n) for n in sys.argv[-2].split(",")], [int(n) for n in sys.argv[-1].split(",")]
s = json.load(open(scene))
here = os.path.dirname(scene)
absolute = lambda p: os.path.normpath(os.path.join(here, p))
s["scene"] = absolute(s["scene"])
s["devices"] = {role: absolute(path) for role, path in s["devices"].items()}
s["platform"] = absolute(os.path.join("..", "platforms", platform + ".json"))
s.pop("accuracy", None)
keys = {"master_blocking": {"distribution": "master", "variant": "blocking"},
        "master_async": {"distribution": "master", "variant": "async"},
        "peer_to_peer": {"distribution": "peer_to_peer"}, "replicated": {"distribution": "replicated"},
        "image_space": {"distribution": "image_space"}, "hierarchical": {"distribution": "hierarchical"}}
rules = {"fixed_k(50)": {"rule": "fixed_k", "k": 50},
         "growing_k(20@1000^0.5)": {"rule": "growing_k", "k": 20, "reference_photons": 1000, "exponent": 0.5}}
def variant(design, wire):
    v = json.loads(json.dumps(s))
    v["cycle"] = {k: x for k, x in v["cycle"].items() if k not in ("variant", "distribution")}
    v["cycle"].update(keys[design]); v["cycle"]["wire_format"] = wire
    return v
accuracy = json.load(open(accuracy_file))
# Every run measuring a map writes into one folder per scene: the reference map is traced once there
# and its estimates read back by the next run (cells.csv is copied out after each run).
maps_output = os.path.join(os.path.dirname(os.path.dirname(folder)), "maps_output")
keeps_map = {"peer_to_peer", "replicated"}  # the designs whose map stays on the slaves (cycle.gather_map)
jobs = []
def job(v, name, output):
    json.dump(v, open(f"{folder}/{name}.json", "w"), indent=1)
    jobs.append(f"{folder}/{name}.json {output}")
if kind == "speed":
    for d in designs:
        # replicated keeps 2 replicas of each leaf: it runs on slave counts they divide
        sweep = {"machines": [n for n in slaves if d != "replicated" or n % 2 == 0], "photons": photons}
        for wire in ("float", "compact"):
            if wire == "float" or d in keeps_map:
                v = variant(d, wire)
                v["name"], v["sweep"] = f"grid_{d}_{wire}", sweep
                job(v, f"speed_{d}_{wire}", f"{folder}/out_speed_{d}_{wire}")
        for label, rule in rules.items():
            v = variant(d, "compact")
            v["name"], v["sweep"] = f"grid_{d}_compact", sweep
            v["accuracy"] = dict(accuracy, density=rule)
            if d in keeps_map:
                v["cycle"]["gather_map"] = True
            name = f"map_{d}_compact_{rule['rule']}"
            job(v, name, maps_output)
else:
    for label, rule in rules.items():
        v = variant("master_blocking", "float")
        v["name"] = "grid_error"
        v["sweep"] = {"machines": [1], "photons": photons}
        v["accuracy"] = dict(accuracy, density=rule)
        job(v, f"error_{rule['rule']}_float", maps_output)
open(f"{folder}/jobs_{kind}", "w").write("\n".join(jobs) + "\n")
PY
}

run_jobs() {  # JOBS_FILE
  while read -r file output; do
    "$gisim" run "$file" --output "$output" > /dev/null 2> "$tmp/run.log" || { cat "$tmp/run.log" >&2; exit 1; }
    cp "$output/cells.csv" "${file%.json}_cells.csv"
  done < "$1"
}

echo "scene,platform,target,advisor_exit,advisor_wall_s,folder" > "$tmp/questions.csv"
echo "scene,platform,folder,error_wall_s,speed_wall_s" > "$tmp/grids.csv"
for scene in "${scene_list[@]}"; do
  name=$(basename "$scene" .json)
  error_folder="" error_wall=0 accuracy_json=""
  for platform in "${platform_list[@]}"; do
    folder="$tmp/$name/$platform"
    mkdir -p "$folder"
    for pair in "${target_list[@]}"; do
      fps=${pair%%:*} error=${pair##*:}
      start=$(now)
      set +e
      "$gisim" advise "$scene" --fps "$fps" --max-error "$error" --designs "$designs" --max-slaves "$max_slaves" \
        --photons "$photons" --platforms "$platform" --output "$folder/advise_$pair" > "$folder/advise_$pair.txt" 2>&1
      status=$?
      set -e
      wall=$(since "$start")
      echo "$scene,$platform,$pair,$status,$wall,$folder/advise_$pair" >> "$tmp/questions.csv"
      printf '%s on %s: advise --fps %s --max-error %s: exit %s, %.1f s wall\n' "$name" "$platform" "$fps" "$error" "$status" "$wall"
      [ -f "$folder/advise_$pair/accuracy.json" ] && accuracy_json="$folder/advise_$pair/accuracy.json"
    done
    [ -n "${accuracy_json:-}" ] || bad_input "$scene: the advisor wrote no accuracy.json to measure the grid's maps alike"
    if [ -z "$error_folder" ]; then
      error_folder="$tmp/$name/errors"
      mkdir -p "$error_folder"
      start=$(now)
      grid_scenarios error "$scene" "$platform" "$error_folder" "$accuracy_json"
      run_jobs "$error_folder/jobs_error"
      error_wall=$(since "$start")
      printf '%s: the grid'"'"'s map errors: %.1f s wall\n' "$name" "$error_wall"
    fi
    start=$(now)
    grid_scenarios speed "$scene" "$platform" "$folder" "$accuracy_json"
    run_jobs "$folder/jobs_speed"
    speed_wall=$(since "$start")
    printf '%s on %s: the grid'"'"'s frame times: %.1f s wall\n' "$name" "$platform" "$speed_wall"
    echo "$scene,$platform,$folder,$error_wall,$speed_wall" >> "$tmp/grids.csv"
  done
done
echo "load after: $(uptime)"

/usr/bin/python3 - "$tmp" "$out" <<'PY'
import csv, glob, os, sys
tmp, out = sys.argv[1], sys.argv[2]
grids = {(r["scene"], r["platform"]): r for r in csv.DictReader(open(f"{tmp}/grids.csv"))}
def float_errors_of(scene):
    errors = {}  # (photons, rule) -> error
    for f in glob.glob(f"{tmp}/{os.path.basename(scene)[:-5]}/errors/error_*_float_cells.csv"):
        for r in csv.DictReader(open(f)):
            errors[(int(r["photons"]), r["density_rule"])] = float(r["rms_rel_error"])
    return errors
def configurations_of(folder, float_errors):
    """(design, slaves, photons, wire, rule, fps, error) of every configuration of the platform's grid."""
    fps, compact_errors = {}, {}
    for f in glob.glob(f"{folder}/speed_*_cells.csv"):
        design, wire = os.path.basename(f)[len("speed_"):-len("_cells.csv")].rsplit("_", 1)
        for r in csv.DictReader(open(f)):
            fps[(design, int(r["machines"]), int(r["photons"]), wire)] = 1000.0 / float(r["mean_frame_ms"])
    for f in glob.glob(f"{folder}/map_*_compact_*_cells.csv"):
        design = os.path.basename(f)[len("map_"):].split("_compact_")[0]
        for r in csv.DictReader(open(f)):
            key = (design, int(r["machines"]), int(r["photons"]))
            compact_errors[key + (r["density_rule"],)] = float(r["rms_rel_error"])
            # a design that measured its map at the master ran its frame time in this very run
            fps.setdefault(key + ("compact",), 1000.0 / float(r["mean_frame_ms"]))
    out = []
    for (design, slaves, photons, wire), f in fps.items():
        if wire == "float":
            out += [(design, slaves, photons, wire, rule, f, e) for (p, rule), e in float_errors.items() if p == photons]
        else:
            out += [(design, slaves, photons, wire, rule, f, e) for (d, s, p, rule), e in compact_errors.items()
                    if (d, s, p) == (design, slaves, photons)]
    return out
columns = ["scene", "platform", "target_fps", "max_error", "design", "slaves", "photons", "wire_format", "density_rule",
           "predicted_fps", "predicted_error", "verified_fps", "verified_error", "exhaustive_design",
           "exhaustive_slaves", "exhaustive_photons", "exhaustive_fps", "exhaustive_error", "agree", "verified_meets",
           "advisor_exit", "advisor_wall_s", "exhaustive_wall_s", "exhaustive_error_wall_s", "exhaustive_speed_wall_s"]
rows = []
for q in csv.DictReader(open(f"{tmp}/questions.csv")):
    grid = grids[(q["scene"], q["platform"])]
    configurations = configurations_of(grid["folder"], float_errors_of(q["scene"]))
    fps, err = map(float, q["target"].split(":"))
    feasible = [(slaves, -f, design, photons, wire, rule, e) for (design, slaves, photons, wire, rule, f, e)
                in configurations if f >= fps and e <= err]
    best = min(feasible) if feasible else None
    chosen = {}
    path = f"{q['folder']}/advise.csv"
    if os.path.exists(path):
        chosen = next((r for r in csv.DictReader(open(path)) if r["answer"] == "yes"), {})
    status = q["advisor_exit"]
    error_wall, speed_wall = float(grid["error_wall_s"]), float(grid["speed_wall_s"])
    row = {"scene": os.path.basename(q["scene"]), "platform": q["platform"], "target_fps": fps, "max_error": err,
           # exit 1: the search found configurations but every one checked by a full run missed
           "design": chosen.get("design", "infeasible" if status == "0" else "none"), "slaves": chosen.get("slaves", ""),
           "photons": chosen.get("photons", ""), "wire_format": chosen.get("wire_format", ""),
           "density_rule": chosen.get("density_rule", ""), "predicted_fps": chosen.get("predicted_fps", ""),
           "predicted_error": chosen.get("predicted_error", ""), "verified_fps": chosen.get("verified_fps", ""),
           "verified_error": chosen.get("verified_error", ""),
           "exhaustive_design": best[2] if best else "infeasible", "exhaustive_slaves": best[0] if best else "",
           "exhaustive_photons": best[3] if best else "", "exhaustive_fps": -best[1] if best else "",
           "exhaustive_error": best[6] if best else "", "advisor_exit": status,
           "advisor_wall_s": round(float(q["advisor_wall_s"]), 1), "exhaustive_wall_s": round(error_wall + speed_wall, 1),
           "exhaustive_error_wall_s": round(error_wall, 1), "exhaustive_speed_wall_s": round(speed_wall, 1)}
    same = (row["design"], str(row["slaves"])) == (row["exhaustive_design"], str(row["exhaustive_slaves"]))
    # "none" (every checked configuration missed) gives no answer, as the grid's "infeasible" does
    row["agree"] = "yes" if same or (row["design"] == "none" and not best) else "no"
    if row["verified_fps"] != "":
        row["verified_meets"] = "yes" if float(row["verified_fps"]) >= fps and float(row["verified_error"]) <= err else "no"
    else:
        row["verified_meets"] = ""
    rows.append(row)
os.makedirs(os.path.dirname(out), exist_ok=True)
with open(out + ".partial", "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=columns, lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
os.replace(out + ".partial", out)
shown = lambda x, f: f % float(x) if x != "" else "-"
for r in rows:
    print(f"{r['scene']} on {r['platform']}, {r['target_fps']:g} FPS at {r['max_error']:g}: advisor {r['design']} x "
          f"{r['slaves'] or '-'} ({r['photons'] or '-'} photons, {r['wire_format'] or '-'}, {r['density_rule'] or '-'}; "
          f"verified {shown(r['verified_fps'], '%.1f')} FPS on the simulated clock, error "
          f"{shown(r['verified_error'], '%.4f')}; exit {r['advisor_exit']}), grid {r['exhaustive_design']} x "
          f"{r['exhaustive_slaves'] or '-'} ({r['exhaustive_photons'] or '-'} photons): agree {r['agree']}; wall "
          f"{r['advisor_wall_s']} s (advisor) vs {r['exhaustive_wall_s']} s (grid)")
n = len(rows)
agree = sum(r["agree"] == "yes" for r in rows)
missed = sum(r["verified_meets"] == "no" for r in rows)
tenth = sum(r["advisor_wall_s"] * 10 <= r["exhaustive_wall_s"] for r in rows)
ratios = sorted(r["advisor_wall_s"] / r["exhaustive_wall_s"] for r in rows if r["exhaustive_wall_s"] > 0)
median = ratios[len(ratios) // 2] if len(ratios) % 2 else sum(ratios[len(ratios) // 2 - 1:len(ratios) // 2 + 1]) / 2
print(f"agreement: {agree} of {n} ({100 * agree / n:.0f} %; goal >= 90 %)")
print(f"answers that missed their targets once checked: {missed} (goal 0)")
print(f"a question within a tenth of its grid's wall time: {tenth} of {n} (goal: all); median advisor/grid wall "
      f"{median:.3f} (wall clock)")
print(f"wrote {out}")
PY
