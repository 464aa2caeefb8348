#!/usr/bin/env python3
"""Predictions checked against real runs (issue 12): for each setting (localhost, and the
emulated testbed of tools/testbed.sh at given rates), calibrate a platform with
`gisim calibrate-network` only, predict the frame time of the worst-case and the physical
(Cornell box) cycle with SMPI on it, run the same scenarios for real with MPICH (>= 3 times), and
write results/fidelity/prediction_vs_real.csv with a plot beside it.

usage: tools/fidelity_check.py [--settings localhost,testbed_1gbit,testbed_100mbit]
                               [--slaves 1] [--photons 1000,5000,10000,20000] [--repeats 3]
                               [--frames 10] [--warmup-frames 4] [--out results/fidelity] [--append] [--reuse]
                               [--network-platform P.json] [--oversubscription O.json]
                               [--testbed-bucket B1,B2,...] [--ucx-protocols eager,default]
--testbed-bucket: the testbed's tbf bucket in bytes, one testbed per value (default: testbed.sh's own,
0.4 ms of the rate). --ucx-protocols: eager (every size eager, UCX_RNDV_THRESH=inf) and/or default
(UCX's own selection: rendezvous above its threshold); each is a setting of its own.
Models: `network` is the ping-pong's platform alone; `network_trains` the same platform with the
trains the calibration measured (its message_trains block: a message behind another on a busy link
is paced by the measured gaps), predicted from the same real runs; both from the ping-pong as
measured (`calibrate-network --token-bucket off`). `network_token_bucket`, where the calibration's
burst probe finds a token-bucket shaper (`--token-bucket auto`, from the same measurement): the link
without its shaper and the bucket pacing it (platform_<setting>_token_bucket.json).
--network-platform: predict from this calibrate-network platform instead of a new ping-pong (the
network of one machine does not change with the rank count; what does is CPU sharing).
--oversubscription: add the oversubscription model fitted by tools/calibrate_oversubscription.py
(every rank on this machine's cores, waits busy-poll); its rows say `model` oversubscription, or
scheduler_ticks for the tick model (calibrate_oversubscription.py --scheduler-tick: measured, no fit).
Real runs hold /work/measure.lock (flock) so that no two measurements overlap.
Testbed settings need root (tools/testbed.sh); the testbed is always torn down.
--warmup-frames: each cell runs this many frames before the --frames it is judged on. A real cell's
first frames are 2-4x its later ones (allocation and first touch of its pages, UCX connections);
the model has no warm-up, so the prediction is of the steady frame, and the warm-up frames are
reported apart (warmup_ms) instead of being left to the median.
Clocks: predicted_ms is simulated milliseconds per frame, measured_ms wall milliseconds per frame
(median over the repeats of each repeat's median frame after the warm-up); spread_ms is max - min
of those repeat medians; warmup_ms the median over the repeats of the median warm-up frame (wall);
load_1min is the mean 1-minute load average (uptime) taken before each real repeat.
"""
import contextlib
import csv
import datetime
import fcntl
import json
import os
import signal
import statistics
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fidelity_summary import summary  # noqa: E402
from gisim_tools import cli, locate  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
GISIM = None  # the gisim every run uses: main() finds it (--gisim, GISIM, ...; tools/gisim_tools/locate.py)
TESTBED = os.path.join(ROOT, "tools", "testbed.sh")
# Prices both roles' compute in the physical cycle unless --device names another model.
DEFAULT_DEVICE = os.path.join(ROOT, "platforms", "devices", "cpu_core.json")
TESTBED_NAME = "fidtb"
# localhost: both ranks on this machine, UCX over TCP on the loopback (its shared-memory transport
# busy-polls and, on this shared 2-core machine, gave 100 ms frames where TCP on lo gave 0.5 ms).
LOCALHOST_ARGS = ["--launcher-arg=-genv", "--launcher-arg=UCX_TLS", "--launcher-arg=tcp,self",
                  "--launcher-arg=-genv", "--launcher-arg=UCX_NET_DEVICES", "--launcher-arg=lo"]
# UCX protocol settings: eager at every size (its TCP rendezvous stalls when a receive is posted
# late; results/fidelity/README.md), or UCX's own selection (rendezvous above its threshold).
EAGER_ARGS = ["--launcher-arg=-genv", "--launcher-arg=UCX_RNDV_THRESH", "--launcher-arg=inf"]
UCX_PROTOCOLS = ("eager", "default")
# A real run that outlives this is taken as hung (UCX's TCP transport can hang in MPI_Finalize,
# openucx/ucx#8738) and is killed and run again, at most RETRIES times.
RUN_TIMEOUT_S = 90
RETRIES = 2
COLUMNS = ["setting", "model", "cycle", "slaves", "photons", "predicted_ms", "measured_ms", "spread_ms", "load_1min",
           "error_pct", "repeats", "measured_utc", "warmup_frames", "warmup_ms", "master_compute_predicted_ms",
           "master_compute_measured_ms", "slave_compute_predicted_ms", "slave_compute_measured_ms", "bucket_bytes",
           "ucx_protocol"]
# Real runs take this lock so that no two engineers' measurements overlap on the shared machine.
MEASURE_LOCK = "/work/measure.lock"


def load_1min():
    with open("/proc/loadavg") as f:
        return float(f.read().split()[0])


HANGS = []
CURRENT = []  # the child process running now, stopped with its group on SIGTERM


def stop_current_and_exit(*_):
    signal.signal(signal.SIGTERM, signal.SIG_IGN)  # once: the teardown in `finally` must not be cut short
    for p in CURRENT:
        try:
            os.killpg(p.pid, signal.SIGTERM)
        except ProcessLookupError:
            pass
    sys.exit(143)


def stop_group(p):
    os.killpg(p.pid, signal.SIGTERM)
    try:
        p.wait(timeout=10)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        p.wait()


def run(cmd, inside_testbed=False, timeout=None, records=None, measured=False):
    """Runs cmd; a run that outlives `timeout` is stopped. If by then the frame-cycle program has
    written every cell's frame records (`records`: the result folder of a gisim run; see
    complete_records), the measurement is kept and the hang noted; otherwise the run is tried again.
    `measured`: a real timing run, which holds MEASURE_LOCK (the wait for it is not timed out)."""
    if inside_testbed:
        cmd = [TESTBED, "run", "--name", TESTBED_NAME, "--"] + cmd
    with measurement_lock(measured):
        run_unlocked(cmd, timeout, records)


@contextlib.contextmanager
def measurement_lock(take):
    """flock(2) on MEASURE_LOCK, the lock `flock /work/measure.lock CMD` takes, held for one real run
    (the wait for it is not part of the run's timeout)."""
    # GISIM_MEASURE_LOCK_HELD=1: a caller holds it for a whole batch (flock /work/measure.lock ...),
    # so that no other measurement slips in between this batch's runs.
    if not take or os.environ.get("GISIM_MEASURE_LOCK_HELD") == "1" or not os.path.isdir(os.path.dirname(MEASURE_LOCK)):
        yield
        return
    with open(MEASURE_LOCK, "a") as f:
        fcntl.flock(f, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


def run_unlocked(cmd, timeout, records):
    for attempt in range(RETRIES + 1):
        print("+", " ".join(cmd), flush=True)
        # Its own process group, so that a hung mpiexec and its proxies can all be stopped.
        p = subprocess.Popen(cmd, start_new_session=True, stdin=subprocess.DEVNULL)
        CURRENT[:] = [p]
        try:
            rc = p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            stop_group(p)
            complete = records is not None and complete_records(records) is not None
            HANGS.append(("records complete, kept: " if complete else "no records, run again: ") + " ".join(cmd))
            print(f"fidelity_check: no end after {timeout} s wall; stopped (attempt {attempt + 1})", flush=True)
            if complete:
                return
            continue
        if rc != 0:
            raise subprocess.CalledProcessError(rc, cmd)
        return
    raise RuntimeError(f"fidelity_check: {RETRIES + 1} attempts hung: {' '.join(cmd)}")


def mpich_args(protocol):
    out = subprocess.run([TESTBED, "mpich-args", "--name", TESTBED_NAME, "--ucx-protocol", protocol], check=True,
                         capture_output=True, text=True)
    return out.stdout.split()


def localhost_args(protocol):
    return LOCALHOST_ARGS + (EAGER_ARGS if protocol == "eager" else [])


def testbed_default_bucket(rate):
    """tools/testbed.sh's own bucket for `rate` (0.4 ms of it, at least 4542 B), for the CSV."""
    number, unit = float(rate[:-4]), rate[-4:]
    per_second = number * {"kbit": 125, "mbit": 125000, "gbit": 125000000}[unit]
    return max(4542, int(per_second) * 4 // 10000)


def without_trains(platform, path):
    """The ping-pong's platform alone: `platform` without its message_trains block (the `network`
    model; `network_trains` keeps it)."""
    with open(platform) as f:
        p = json.load(f)
    p.pop("message_trains", None)
    with open(path, "w") as f:
        json.dump(p, f, indent=1)
    return path


def has_trains(platform):
    with open(platform) as f:
        return "message_trains" in json.load(f)


def token_bucket_platform(pingpong, slaves, out_dir, tag):
    """The platform `calibrate-network --token-bucket auto` fits from the kept `pingpong`, where its
    burst probe finds a shaper (the `network_token_bucket` model); None where it finds none or the
    measurement has no probe."""
    with open(pingpong) as f:
        if "burst_probe" not in json.load(f):
            return None
    platform = os.path.join(out_dir, f"platform_{tag}_token_bucket.json")
    run([GISIM, "calibrate-network", "--from-measurement", pingpong, "--token-bucket", "auto", "--out", platform,
         "--report", os.path.join(out_dir, f"platform_{tag}_token_bucket_fit.md"), "--nodes", str(slaves + 1)])
    with open(platform) as f:
        return platform if "token_bucket" in json.load(f) else None


def worst_case_platform(platform, work):
    """The calibrated platform as the MPICH worst-case program sees it: that program moves its
    buffers as they are, so its per-element work is zero (the measured pack/unpack cost stays for
    the physical cycle, which really packs and unpacks photons)."""
    with open(platform) as f:
        p = json.load(f)
    for name in ("master_element_cost", "slave_element_cost"):
        p["parameters"][name]["value"] = 0.0
        p["parameters"][name]["origin"] = ("zero: the worst-case program packs nothing under MPICH "
                                           "(tools/fidelity_check.py; measured value in " + os.path.basename(platform) + ")")
    path = os.path.join(work, "worst_case_" + os.path.basename(platform))
    with open(path, "w") as f:
        json.dump(p, f, indent=1)
    return path


def scenario(work, tag, cycle, platform, slaves, photons, frames, device=DEFAULT_DEVICE):
    s = {
        "name": f"fidelity_{cycle}",
        "description": "generated by tools/fidelity_check.py",
        "platform": platform,
        "sweep": {"machines": [slaves], "photons": photons},
    }
    if cycle == "worst_case":
        s["cycle"] = {"traffic": "worst_case", "variant": "blocking", "bounce_limit": 3, "frames": frames,
                      "photon_bytes": 36, "hit_bytes": 36}
    else:
        cpu = os.path.abspath(device)
        s["scene"] = os.path.join(ROOT, "scenarios", "scenes", "cornell_box.json")
        s["devices"] = {"master": cpu, "slave": cpu}
        s["cycle"] = {"traffic": "physical", "variant": "blocking", "bounce_limit": 5, "frames": frames,
                      "wire_format": "float", "seed": 1}
    path = os.path.join(work, f"{tag}.json")
    with open(path, "w") as f:
        json.dump(s, f, indent=1)
    return path


def complete_records(result_dir):
    """The frame records of a gisim run whose every cell completed, or None. They are in the result
    folder; or, when the ranks hung in MPI_Finalize after the last cell (the UCX TCP hang, see
    results/fidelity/README.md) and the run was stopped: in its work folder (programs that write the
    records at the end) or in `<out>.partial`, which gisim keeps on SIGTERM, with summary.json saying
    whether every planned cell is there."""
    for path in (os.path.join(result_dir, "frames.jsonl"), result_dir + ".work/frames.jsonl"):
        if os.path.exists(path):
            return path
    summary = os.path.join(result_dir + ".partial", "summary.json")
    if os.path.exists(summary):
        s = json.load(open(summary))
        if s.get("cells_completed") == s.get("cells_planned"):
            return os.path.join(result_dir + ".partial", "frames.jsonl")
    return None


def frame_values(result_dir, *values):
    """For each function in `values`, value(record) of every frame per photon count, {photons:
    {frame: value}}, from one read of the run's complete frame records; a frame whose record lacks
    it (None) is left out."""
    path = complete_records(result_dir)
    if path is None:
        raise FileNotFoundError(f"fidelity_check: {result_dir}: no complete frame records")
    out = [{} for _ in values]
    with open(path) as f:
        for line in f:
            if line.strip():
                r = json.loads(line)
                for frames, value in zip(out, values):
                    v = value(r)
                    if v is not None:
                        frames.setdefault(int(r["photons"]), {})[int(r["frame"])] = v
    return out


def frame_ms(result_dir):
    """Every frame's time, ms, per photon count: {photons: {frame: ms}}."""
    return frame_values(result_dir, lambda r: 1e3 * float(r["frame_s"]))[0]


def master_compute_ms(record):
    """The master's compute in a frame, ms (physical cycle records; None where not recorded)."""
    times = record.get("rank_times")
    return 1e3 * float(times[0]["compute_s"]) if times else None


def slave_compute_ms(record):
    """The busiest slave's compute in a frame, ms (None where not recorded)."""
    times = record.get("rank_times")
    return 1e3 * max(float(t["compute_s"]) for t in times[1:]) if times and len(times) > 1 else None


def median_frame_ms(frames, first=0, last=None):
    """Median frame time per photon count, ms, of frames first..last-1 (all after `first` when last
    is None), from frame_ms's {photons: {frame: ms}} (or a result folder, read with it)."""
    if isinstance(frames, str):
        frames = frame_ms(frames)
    medians = {}
    for p, by_frame in frames.items():
        judged = [ms for k, ms in by_frame.items() if k >= first and (last is None or k < last)]
        if judged:
            medians[p] = statistics.median(judged)
    return medians


def without_scheduler_waits(p):
    """The network of a ping-pong platform without the waits for a core it measured: on a loaded
    machine most sizes' one-way times are scheduler waits (6-10 ms) next to microseconds for others
    (platform_localhost_fit.md). The oversubscription model prices those waits itself, so the
    network keeps the least-delayed segment's latency (the smallest latency factor) and the
    bandwidth of the largest sizes, and drops the size factors."""
    p.pop("message_trains", None)  # a message's wait for a core is the model's, not the link's
    factors = p.pop("message_size_factors", None)
    if factors:
        least = min(f["factor"] for f in factors["latency"])
        lat = p["parameters"]["nic_latency"]
        lat["value"] *= least
        lat["origin"] += (f"; times {least:g}, the least-delayed segment's latency factor: the waits for a core "
                          "are the oversubscription model's (tools/fidelity_check.py)")


def oversubscription_model_name(path):
    """The CSV's `model` of an oversubscription block: `scheduler_ticks` for the tick model,
    `oversubscription` for the poll slice."""
    with open(path) as f:
        o = json.load(f)
    return "scheduler_ticks" if float(o.get("scheduler_tick", {}).get("value", 0)) > 0 else "oversubscription"


def derived_platform(network_platform, slaves, oversubscription, path):
    """The calibrate-network platform sized for `slaves` slaves, with the oversubscription model of
    tools/calibrate_oversubscription.py when given: every rank of the run on this machine's cores."""
    with open(network_platform) as f:
        p = json.load(f)
    p["nodes"]["count"] = max(int(p["nodes"]["count"]), slaves)
    if oversubscription:
        with open(oversubscription) as f:
            o = json.load(f)
        without_scheduler_waits(p)
        p["oversubscription"] = {
            "cores_per_host": o["cores_per_host"],
            "ranks_per_host": {"value": slaves + 1, "unit": "ranks",
                               "origin": "placement: every rank of the run on this machine (tools/fidelity_check.py)"},
            "poll_slice": o["poll_slice"]}
        if "scheduler_tick" in o:  # the tick model (platforms/README.md): measured, not fitted
            p["oversubscription"]["scheduler_tick"] = o["scheduler_tick"]
    with open(path, "w") as f:
        json.dump(p, f, indent=1)
    return path


def predict_ms(platform, cycle, slaves, photons, frames, work, tag, device=DEFAULT_DEVICE, warmup_frames=0):
    """Median simulated frame ms per photon count of `cycle` on `platform` (SMPI), over the frames
    after the warm-up (the scenario runs warmup_frames + frames, as the real runs do)."""
    cycle_platform = worst_case_platform(platform, work) if cycle == "worst_case" else platform
    scen = scenario(work, f"{tag}_{cycle}", cycle, cycle_platform, slaves, photons, warmup_frames + frames, device)
    sim_dir = prediction_dir(work, tag, cycle)
    run([GISIM, "run", scen, "--output", sim_dir])
    return median_frame_ms(sim_dir, first=warmup_frames), scen


def prediction_dir(work, tag, cycle):
    """Where predict_ms keeps the simulated run of `cycle` under `tag`."""
    return os.path.join(work, f"{tag}_{cycle}_predicted")


def compute_medians(result_dirs, first):
    """{photons: (master ms, slave ms)}: per run the median over frames from `first` on, then the
    median over the runs; {} where the records carry no per-rank times (the worst-case cycle)."""
    per_run = [[median_frame_ms(frames, first) for frames in frame_values(d, master_compute_ms, slave_compute_ms)]
               for d in result_dirs]
    photons = set.intersection(*(set(m) & set(s) for m, s in per_run)) if per_run else set()
    return {p: tuple(statistics.median(run[k][p] for run in per_run) for k in (0, 1)) for p in photons}


def repeat_time(real_dir):
    """When a real repeat ran: its load file is written just before it starts (runs kept from
    before load files were written: their frame records' time)."""
    for path in (real_dir + ".load", complete_records(real_dir)):
        if path and os.path.exists(path):
            return os.path.getmtime(path)
    raise FileNotFoundError(f"fidelity_check: {real_dir}: no load file and no frame records")


def setting_tag(name, slaves, bucket, protocol):
    """Files of a setting: its name, then the testbed bucket and the UCX protocol where given or not
    eager, and the slave count where more than one."""
    tag = name + (f"_b{bucket}" if bucket is not None else "") + ("" if protocol == "eager" else f"_{protocol}")
    return tag if slaves == 1 else f"{tag}_{slaves}slaves"


def check_setting(name, args, out_dir, work, bucket=None, protocol="eager"):
    testbed = name.startswith("testbed_")
    extra = mpich_args(protocol) if testbed else localhost_args(protocol)
    tag = setting_tag(name, args.slaves, bucket, protocol)
    bucket_bytes = "" if not testbed else str(bucket if bucket is not None else testbed_default_bucket(name[8:]))
    model = oversubscription_model_name(args.oversubscription) if args.oversubscription else "network"
    bucket_platform = None
    if args.network_platform:
        platform = derived_platform(args.network_platform, args.slaves, args.oversubscription,
                                    os.path.join(work, f"platform_{tag}_{model}.json"))
    else:
        platform = os.path.join(out_dir, f"platform_{tag}.json")
        pingpong = os.path.join(out_dir, f"pingpong_{tag}.json")
        calibrate = [GISIM, "calibrate-network", "--out", platform, "--report",
                     os.path.join(out_dir, f"platform_{tag}_fit.md"), "--nodes", str(args.slaves + 1),
                     "--token-bucket", "off"]
        if args.reuse and os.path.exists(pingpong):
            run(calibrate + ["--from-measurement", pingpong])
        else:
            # The ping-pong and the streams: twice a cell's time.
            run(calibrate + ["--measurement", pingpong] + extra, testbed, 2 * RUN_TIMEOUT_S, measured=True)
        if model == "network":
            bucket_platform = token_bucket_platform(pingpong, args.slaves, out_dir, tag)
    # The models predicted from the same real runs: the ping-pong's platform alone, and with trains.
    models = {model: without_trains(platform, os.path.join(work, f"platform_{tag}_{model}_alone.json"))}
    if model == "network" and has_trains(platform):
        models["network_trains"] = platform
    if bucket_platform:
        models["network_token_bucket"] = bucket_platform
    rows = []
    for cycle in ("worst_case", "physical"):
        predictions = {}
        for m_name, m_platform in models.items():
            predictions[m_name] = predict_ms(m_platform, cycle, args.slaves, args.photons, args.frames, work,
                                             f"{tag}_{m_name}", args.device, args.warmup_frames)
        scen = predictions[model][1]
        measured, warmup, loads = {p: [] for p in args.photons}, {p: [] for p in args.photons}, []
        for k in range(args.repeats):
            real_dir = os.path.join(work, f"{tag}_{cycle}_real{k}")
            if args.reuse and complete_records(real_dir):
                loads.append(args.kept_loads.get((name, cycle, str(args.slaves), bucket_bytes, protocol), float("nan")))
                if os.path.exists(real_dir + ".load"):
                    loads[-1] = float(open(real_dir + ".load").read())
            else:
                with measurement_lock(True):
                    loads.append(load_1min())  # taken inside the lock: the load this run met
                    with open(real_dir + ".load", "w") as f:
                        f.write(f"{loads[-1]}\n")
                    run([GISIM, "run", scen, "--backend", "mpich", "--output", real_dir] + extra, testbed,
                        RUN_TIMEOUT_S, records=real_dir)
            frames = frame_ms(real_dir)
            for p, ms in median_frame_ms(frames, first=args.warmup_frames).items():
                measured[p].append(ms)
            if args.warmup_frames:
                for p, ms in median_frame_ms(frames, last=args.warmup_frames).items():
                    warmup[p].append(ms)
        real_dirs = [os.path.join(work, f"{tag}_{cycle}_real{k}") for k in range(args.repeats)]
        compute_real = compute_medians(real_dirs, args.warmup_frames)
        first = min(repeat_time(d) for d in real_dirs)
        when = datetime.datetime.fromtimestamp(first, datetime.timezone.utc).strftime("%Y-%m-%dT%H:%MZ")
        for m_name, (predicted, _) in predictions.items():
            # Compute alone, predicted and measured: what of the error is the device model's.
            compute_pred = compute_medians([prediction_dir(work, f"{tag}_{m_name}", cycle)], args.warmup_frames)
            for p in args.photons:
                m = statistics.median(measured[p])
                rows.append({"setting": name, "model": m_name, "cycle": cycle, "slaves": args.slaves, "photons": p,
                             "predicted_ms": f"{predicted[p]:.4f}", "measured_ms": f"{m:.4f}",
                             "spread_ms": f"{max(measured[p]) - min(measured[p]):.4f}",
                             "load_1min": f"{statistics.mean(loads):.2f}",
                             "error_pct": f"{100 * (predicted[p] / m - 1):.1f}", "repeats": args.repeats,
                             "measured_utc": when, "warmup_frames": args.warmup_frames,
                             "warmup_ms": f"{statistics.median(warmup[p]):.4f}" if warmup[p] else "",
                             "bucket_bytes": bucket_bytes, "ucx_protocol": protocol})
                for k, who in enumerate(("master", "slave")):
                    rows[-1][f"{who}_compute_predicted_ms"] = f"{compute_pred[p][k]:.4f}" if p in compute_pred else ""
                    rows[-1][f"{who}_compute_measured_ms"] = f"{compute_real[p][k]:.4f}" if p in compute_real else ""
    return rows


def main():
    # A SIGTERM (e.g. from timeout) unwinds like an exception, so the testbed is still torn down.
    signal.signal(signal.SIGTERM, stop_current_and_exit)
    global GISIM
    ap = cli.parser(__doc__)
    ap.add_argument("--gisim", metavar="PATH", help="the gisim binary to run (default: $GISIM, else the source "
                    "tree's build/sim/gisim)")
    ap.add_argument("--settings", default="localhost,testbed_1gbit,testbed_100mbit",
                    help="comma-separated: localhost and testbed_RATE (a tools/testbed.sh rate, e.g. testbed_1gbit)")
    ap.add_argument("--slaves", type=int, default=1, help="slaves of every cell (default 1)")
    ap.add_argument("--photons", default="1000,5000,10000,20000", help="comma-separated photon counts of the cells")
    ap.add_argument("--repeats", type=int, default=3, help="real runs of each cell, at least 3 (default 3)")
    ap.add_argument("--frames", type=int, default=10, help="frames per cell the comparison is made on")
    ap.add_argument("--warmup-frames", type=int, default=4,
                    help="frames per cell run first and reported apart (warmup_ms), not compared")
    ap.add_argument("--out", default=os.path.join(ROOT, "results", "fidelity"),
                    help="folder of prediction_vs_real.csv, its plot and each setting's platform (default results/fidelity)")
    ap.add_argument("--append", action="store_true", help="add rows to an existing CSV (other settings or slaves)")
    ap.add_argument("--network-platform", help="a calibrate-network platform to predict from (no new ping-pong)")
    ap.add_argument("--oversubscription", help="oversubscription model from tools/calibrate_oversubscription.py")
    ap.add_argument("--device", default=DEFAULT_DEVICE,
                    help="device model pricing both roles' compute in the physical cycle (default cpu_core.json; "
                         "results/fidelity/cpu_core_cornell_box.json is calibrated on the cells' scene)")
    ap.add_argument("--testbed-bucket",
                    help="comma-separated tbf buckets of the testbed's links in bytes, a testbed each "
                         "(tools/testbed.sh --bucket; default its own)")
    ap.add_argument("--ucx-protocols", default="eager",
                    help="comma-separated UCX protocol settings: eager (every size, the default) and/or default "
                         "(UCX's own selection: rendezvous above its threshold)")
    ap.add_argument("--reuse", action="store_true",
                    help="refit the kept ping-pongs and reuse the real runs already in results/runs/fidelity (no testbed)")
    args = ap.parse_args()
    try:
        args.photons = [int(p) for p in args.photons.split(",")]
    except ValueError:
        ap.error(f"--photons {args.photons}: expected comma-separated whole numbers")
    if args.repeats < 3:
        ap.error("--repeats must be at least 3 (noise)")
    if args.frames < 1 or args.warmup_frames < 0:
        ap.error("--frames must be >= 1 and --warmup-frames >= 0")
    if not os.path.isfile(args.device):
        cli.fail(f"--device {args.device}: no such file")
    args.buckets = [None]
    if args.testbed_bucket is not None:
        args.buckets = args.testbed_bucket.split(",")
        for b in args.buckets:
            # testbed.sh's own check of each value (a dry run creates nothing), before anything runs.
            dry = subprocess.run([TESTBED, "up", "1", "1gbit", "--bucket", b, "--dry-run"], capture_output=True, text=True)
            if dry.returncode != 0:
                cli.fail(f"--testbed-bucket: {dry.stderr.strip()}")
        args.buckets = [int(b) for b in args.buckets]
    args.protocols = args.ucx_protocols.split(",")
    wrong = [p for p in args.protocols if p not in UCX_PROTOCOLS]
    if wrong or len(set(args.protocols)) != len(args.protocols):
        ap.error(f"--ucx-protocols {args.ucx_protocols}: allowed eager and default, each once")
    unknown = [n for n in args.settings.split(",") if n != "localhost" and not n.startswith("testbed_")]
    if unknown:
        ap.error(f"--settings: unknown setting(s) {', '.join(unknown)} (localhost or testbed_RATE)")
    if args.oversubscription and not args.network_platform:
        ap.error("--oversubscription needs --network-platform (the network the model adds to)")
    GISIM = locate.find_gisim(args.gisim)
    os.makedirs(args.out, exist_ok=True)
    work = os.path.join(ROOT, "results", "runs", "fidelity")
    os.makedirs(work, exist_ok=True)
    csv_path = os.path.join(args.out, "prediction_vs_real.csv")
    # Loads as they were when the reused runs were measured.
    args.kept_loads = {}
    if args.reuse and os.path.exists(csv_path):
        with open(csv_path) as f:
            args.kept_loads = {(r["setting"], r["cycle"], r["slaves"], r.get("bucket_bytes", ""),
                                r.get("ucx_protocol") or "eager"): float(r["load_1min"]) for r in csv.DictReader(f)}
    rows = []
    for name in args.settings.split(","):
        for protocol in args.protocols:
            if name == "localhost":
                rows += check_setting(name, args, args.out, work, protocol=protocol)
                continue
            for bucket in args.buckets:
                if args.reuse:
                    rows += check_setting(name, args, args.out, work, bucket, protocol)
                    continue
                rate = name[len("testbed_"):]
                given = ["--bucket", str(bucket)] if bucket is not None else []
                run([TESTBED, "up", str(args.slaves), rate, "--name", TESTBED_NAME] + given)
                try:
                    rows += check_setting(name, args, args.out, work, bucket, protocol)
                finally:
                    run([TESTBED, "down", "--name", TESTBED_NAME])
    old = []
    if args.append and os.path.exists(csv_path):
        with open(csv_path) as f:
            old = [dict(r, model=r.get("model") or "network", measured_utc=r.get("measured_utc") or "",
                        bucket_bytes=r.get("bucket_bytes", ""), ucx_protocol=r.get("ucx_protocol") or "eager")
                   for r in csv.DictReader(f)]
            same = ("setting", "model", "slaves", "bucket_bytes", "ucx_protocol")
            old = [r for r in old if not any(tuple(str(r[k]) for k in same) == tuple(str(n[k]) for k in same)
                                             for n in rows)]
    with open(csv_path + ".partial", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS, lineterminator="\n")
        w.writeheader()
        w.writerows(old + rows)
    os.replace(csv_path + ".partial", csv_path)
    # Debian's matplotlib (python3-matplotlib) lives with the system interpreter; plot_fidelity.py says
    # what to install where it is missing.
    python = "/usr/bin/python3" if os.path.exists("/usr/bin/python3") else sys.executable
    subprocess.run([python, os.path.join(ROOT, "tools", "plot_fidelity.py"), csv_path], check=True)
    print(f"fidelity_check: {csv_path}")
    print("fidelity_check: this run's cells (tools/fidelity_summary.py gives the same for any rows of the table):")
    for model, cells, median, within, worst in summary([{k: str(v) for k, v in r.items()} for r in rows]):
        print(f"  {model}: {cells} cells, median |error| {median:.1f} %, {within} within 10 %, worst {worst:.1f} %")
    for h in HANGS:
        print(f"fidelity_check: hung in the end: {h}")


if __name__ == "__main__":
    main()
