#!/usr/bin/env bash
# The platforms tools/fidelity_check.py derives for more than one slave are ones gisim accepts:
# the 1-slave ping-pong platform sized for N slaves keeps its measured size factors; with the
# oversubscription model every rank is on this machine's cores and the network keeps only the
# least-delayed latency (the waits for a core are the poll slice's). The physical scenario names the
# device model it is given, and a run's frames split into warm-up and judged frames as --warmup-frames says.
# usage: test_fidelity_platforms.sh GISIM
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
gisim=${1:?usage: test_fidelity_platforms.sh GISIM}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
python3 - "$root" "$dir" <<'PY'
import json, os, sys
root, work = sys.argv[1], sys.argv[2]
sys.path.insert(0, os.path.join(root, "tools"))
import fidelity_check as fc

net = os.path.join(root, "results", "fidelity", "platform_localhost.json")
original = json.load(open(net))
block = os.path.join(work, "oversubscription.json")
json.dump({"cores_per_host": {"value": 2, "unit": "cores", "origin": "test"},
           "poll_slice": {"value": 0.002, "unit": "s", "origin": "test"}}, open(block, "w"))

plain = json.load(open(fc.derived_platform(net, 3, None, os.path.join(work, "plain.json"))))
assert plain["nodes"]["count"] >= 3, plain["nodes"]
assert plain["message_size_factors"] == original["message_size_factors"]
assert "oversubscription" not in plain

path = fc.derived_platform(net, 3, block, os.path.join(work, "shared.json"))
shared = json.load(open(path))
assert "message_size_factors" not in shared, "the scheduler waits the ping-pong measured must go"
assert shared["oversubscription"]["ranks_per_host"]["value"] == 4, shared["oversubscription"]
least = min(f["factor"] for f in original["message_size_factors"]["latency"])
assert abs(shared["parameters"]["nic_latency"]["value"] - original["parameters"]["nic_latency"]["value"] * least) < 1e-18
for name, p in (("plain", os.path.join(work, "plain.json")), ("shared", path)):
    fc.scenario(work, "scenario_" + name, "worst_case", p, 3, [1000], 1)
print("derived platforms as expected")

device = os.path.join(root, "results", "fidelity", "cpu_core_cornell_box.json")
physical = json.load(open(fc.scenario(work, "scenario_physical", "physical", path, 3, [1000], 1, device)))
assert physical["devices"] == {"master": device, "slave": device}, physical["devices"]

run_dir = os.path.join(work, "real_run")
os.makedirs(run_dir)
with open(os.path.join(run_dir, "frames.jsonl"), "w") as f:
    for frame, ms in enumerate([40, 30, 20, 10, 11, 12, 13]):  # four slow warm-up frames, then steady
        f.write(json.dumps({"photons": 1000, "frame": frame, "frame_s": ms / 1e3}) + "\n")
assert fc.median_frame_ms(run_dir) == {1000: 13.0}
assert fc.median_frame_ms(run_dir, first=4) == {1000: 12.0}
assert fc.median_frame_ms(run_dir, last=4) == {1000: 25.0}
print("device model and warm-up split as expected")

# Compute alone, per rank: the master's, and the busiest slave's, medians over the judged frames of
# each run, then over runs; records without per-rank times (the worst-case cycle) give none.
runs = []
for k, scale in enumerate([1.0, 2.0, 3.0]):
    d = os.path.join(work, f"compute_run{k}")
    os.makedirs(d)
    runs.append(d)
    with open(os.path.join(d, "frames.jsonl"), "w") as f:
        for frame in range(6):
            slow = 10.0 if frame < 2 else 1.0  # two warm-up frames
            times = [{"compute_s": scale * slow * 1e-3}, {"compute_s": scale * slow * 2e-3},
                     {"compute_s": scale * slow * 5e-3}]
            f.write(json.dumps({"photons": 5000, "frame": frame, "frame_s": 0.01, "rank_times": times}) + "\n")
got = fc.compute_medians(runs, 2)
assert set(got) == {5000} and abs(got[5000][0] - 2.0) < 1e-9 and abs(got[5000][1] - 10.0) < 1e-9, got
assert fc.compute_medians([run_dir], 4) == {}, "records without rank_times have no compute"
print("compute medians as expected")

# The trains model: `network` is the platform without its message_trains, `network_trains` with;
# the oversubscription model's network has none (a wait for a core is the model's, not the link's).
trains = dict(original, message_trains={"alone": [], "second_gap": [], "later_gap": [], "origin": "test"})
with_trains = os.path.join(work, "with_trains.json")
json.dump(trains, open(with_trains, "w"))
assert fc.has_trains(with_trains) and not fc.has_trains(fc.without_trains(with_trains, os.path.join(work, "alone.json")))
assert "message_trains" not in json.load(open(fc.derived_platform(with_trains, 3, block, os.path.join(work, "o.json"))))
assert fc.testbed_default_bucket("1gbit") == 50000 and fc.testbed_default_bucket("100mbit") == 5000
assert fc.setting_tag("testbed_1gbit", 1, None, "eager") == "testbed_1gbit"
assert fc.setting_tag("testbed_1gbit", 2, 16000, "default") == "testbed_1gbit_b16000_default_2slaves"
print("trains models and setting names as expected")

# The committed table has the columns fidelity_check.py writes, in its order, and every row says its
# testbed bucket (a whole number of bytes; empty off the testbed) and its UCX protocol setting.
import csv
table = os.path.join(root, "results", "fidelity", "prediction_vs_real.csv")
with open(table, newline="") as f:
    assert next(csv.reader(f)) == fc.COLUMNS, "prediction_vs_real.csv's header differs from fidelity_check.COLUMNS"
with open(table, newline="") as f:
    for row in csv.DictReader(f):
        assert row["ucx_protocol"] in fc.UCX_PROTOCOLS, row
        if row["setting"].startswith("testbed_"):
            assert row["bucket_bytes"].isdigit() and int(row["bucket_bytes"]) >= 1600, row
        else:
            assert row["bucket_bytes"] == "", row
print("committed table's columns as expected")
PY
for name in plain shared; do
  "$gisim" validate "$dir/scenario_$name.json" > "$dir/$name.log" 2>&1 || { cat "$dir/$name.log"; exit 1; }
done
echo "gisim validates both"

# Bad arguments are refused before anything runs or is written, naming the option (fidelity_check,
# calibrate_oversubscription, ab_real_runs). The system
# interpreter: Debian's scipy (python3-scipy), which calibrate_oversubscription needs, lives there.
system_python=/usr/bin/python3; [ -x "$system_python" ] || system_python=python3
refused() {  # expected-message command...
  local want=$1; shift
  if out=$("$@" 2>&1); then echo "accepted: $*"; exit 1; fi
  grep -qF -- "$want" <<< "$out" || { echo "$*: expected '$want', got: $out"; exit 1; }
}
refused "--warmup-frames >= 0" "$system_python" "$root/tools/fidelity_check.py" --warmup-frames -1 --out "$dir/never"
refused "--frames must be >= 1" "$system_python" "$root/tools/fidelity_check.py" --frames 0 --out "$dir/never"
refused "--device $dir/missing.json: no such file" "$system_python" "$root/tools/fidelity_check.py" --device "$dir/missing.json" --out "$dir/never"
refused "--testbed-bucket: testbed.sh: error: --bucket must be a whole number of bytes from 1600 to 16777216, got '100'" \
  "$system_python" "$root/tools/fidelity_check.py" --settings testbed_1gbit --testbed-bucket 100 --out "$dir/never"
refused "--warmup-frames >= 0" "$system_python" "$root/tools/calibrate_oversubscription.py" --warmup-frames -1 --out "$dir/never.json"
refused "$dir/missing.json: no such file" "$system_python" "$root/tools/calibrate_oversubscription.py" --device "$dir/missing.json" --out "$dir/never.json"
ab="$system_python $root/tools/ab_real_runs.py --a $gisim --b $gisim"
refused "--repeats 0: allowed 1-50" $ab --repeats 0
refused "--a $dir/missing: not an executable file" "$system_python" "$root/tools/ab_real_runs.py" --a "$dir/missing" --b "$gisim"
refused "'fast': allowed cycles are physical, worst_case" $ab --cycles physical,fast
refused "'0,1000': every value must be at least 1" $ab --photons 0,1000
refused "--device $dir/missing.json: no such file" $ab --device "$dir/missing.json"
[ ! -e "$dir/never" ] && [ ! -e "$dir/never.json" ] || { echo "a refused run wrote its output"; exit 1; }
echo "bad arguments refused"
