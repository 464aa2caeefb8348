#!/usr/bin/python3
"""Fits the oversubscription model's poll slice (platforms/README.md, block `oversubscription`) to
real runs on this machine, never by hand.

usage: tools/calibrate_oversubscription.py [--csv results/fidelity/prediction_vs_real.csv]
           [--network-platform results/fidelity/platform_localhost.json] [--slaves 2,3,4]
           [--fit-cycle worst_case] [--frames 10] [--warmup-frames 4]
           [--out results/fidelity/oversubscription_localhost.json]

Measurements: the rows of --csv with setting localhost, model network and slaves in --slaves, as
tools/fidelity_check.py wrote them (each the median of >= 3 real MPICH runs, with spread and load).
Model: --network-platform (a calibrate-network platform: the network only) plus every rank of a run
on this machine's cores (os.sched_getaffinity), waits busy-polling in slices of `poll_slice`.
Fit: poll_slice only, on the --fit-cycle rows; the other cycle's rows are held out. Objective: the
mean |log(predicted / measured)| (simulated against wall ms per frame); a log-spaced grid from 10 us
to 30 ms, then scipy's bounded Brent search in log10(slice) around the grid's best. Each prediction
is the median of --frames simulated frames after --warmup-frames, as the table's rows are judged
(tools/fidelity_check.py, same defaults).
Writes OUT (cores_per_host and poll_slice, each with value, unit, origin) and OUT's stem + _fit.md
(per row: predicted, measured, error; the fitted and held-out medians).

--scheduler-tick: the tick model instead (platforms/README.md, `scheduler_tick`), which fits
nothing: cores and the kernel's tick are measured on this machine (os.sched_getaffinity, and
time.clock_getres(CLOCK_MONOTONIC_COARSE), which is one jiffy), poll_slice is 0, and every row of
both cycles is held out. Default OUT: results/fidelity/oversubscription_ticks_localhost.json.
"""
import csv
import datetime
import json
import math
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fidelity_check as fc  # noqa: E402
from gisim_tools import cli, locate  # noqa: E402  (the same prediction path as the fidelity table)

CYCLES = ("worst_case", "physical")


def measured_rows(path, slaves):
    with open(path) as f:
        rows = [r for r in csv.DictReader(f) if r["setting"] == "localhost" and (r.get("model") or "network") == "network"
                and int(r["slaves"]) in slaves]
    missing = [n for n in slaves if not any(int(r["slaves"]) == n for r in rows)]
    if missing:
        cli.fail(f"{path}: no localhost rows (model network) for slaves {missing}; "
                 "run tools/fidelity_check.py --settings localhost --slaves N --network-platform ... --append first")
    return rows


class Model:
    """Predictions of the measured rows for a poll slice, one SMPI run per slave count and cycle."""

    def __init__(self, args, rows, cores, work):
        self.args, self.rows, self.cores, self.work = args, rows, cores, work
        self.evaluations = []

    def block(self, poll_slice):
        b = {"cores_per_host": {"value": self.cores, "unit": "cores",
                                "origin": "measured: os.sched_getaffinity of the process that ran the real runs "
                                          "(tools/calibrate_oversubscription.py)"},
             "poll_slice": {"value": poll_slice, "unit": "s", "origin": "candidate of the fit"}}
        if self.args.scheduler_tick:
            b["poll_slice"] = {"value": 0.0, "unit": "s", "origin": "0: the scheduler tick prices the waits"}
            b["scheduler_tick"] = {"value": kernel_tick(), "unit": "s",
                                   "origin": "measured: time.clock_getres(CLOCK_MONOTONIC_COARSE), one jiffy of this "
                                             "machine's kernel (tools/calibrate_oversubscription.py --scheduler-tick)"}
        return b

    def predict(self, poll_slice, cycle):
        block = os.path.join(self.work, "oversubscription_candidate.json")
        with open(block, "w") as f:
            json.dump(self.block(poll_slice), f)
        out = {}
        for n in self.args.slaves:
            tag = f"oversub_fit_{n}slaves"
            platform = fc.derived_platform(self.args.network_platform, n, block, os.path.join(self.work, f"platform_{tag}.json"))
            photons = sorted({int(r["photons"]) for r in self.rows if int(r["slaves"]) == n and r["cycle"] == cycle})
            predicted, _ = fc.predict_ms(platform, cycle, n, photons, self.args.frames, self.work, tag, self.args.device,
                                         self.args.warmup_frames)
            for p in photons:
                out[(n, p)] = predicted[p]
        return out

    def errors(self, poll_slice, cycle):
        predicted = self.predict(poll_slice, cycle)
        return [(r, predicted[(int(r["slaves"]), int(r["photons"]))]) for r in self.rows if r["cycle"] == cycle]

    def objective(self, log10_slice):
        e = self.errors(10 ** log10_slice, self.args.fit_cycle)
        value = statistics.mean(abs(math.log(pred / float(r["measured_ms"]))) for r, pred in e)
        self.evaluations.append((10 ** log10_slice, value))
        print(f"calibrate_oversubscription: poll_slice {10 ** log10_slice:.3e} s: mean |log error| {value:.4f}", flush=True)
        return value


def kernel_tick():
    """One jiffy: CLOCK_MONOTONIC_COARSE advances once per kernel tick (1 / CONFIG_HZ)."""
    # Python 3.11 does not name it; 6 is Linux's id for CLOCK_MONOTONIC_COARSE (<linux/time.h>).
    return time.clock_getres(getattr(time, "CLOCK_MONOTONIC_COARSE", 6))


def median_abs_pct(errors):
    return statistics.median(abs(100 * (pred / float(r["measured_ms"]) - 1)) for r, pred in errors)


def report(path, args, cores, best, evaluations, fitted, held_out, command):
    title = "checked against" if args.scheduler_tick else "fitted to"
    lines = [f"# Oversubscription model {title} real runs on this machine\n",
             f"Command: `{command}` ({datetime.datetime.now(datetime.timezone.utc):%Y-%m-%dT%H:%MZ}).\n",
             f"Network: `{os.path.relpath(args.network_platform, fc.ROOT)}` (calibrate-network ping-pong, unchanged). "
             f"Cores: {cores} (os.sched_getaffinity). Every rank of a run on this machine (`ranks_per_host` = slaves + 1). " +
             (f"Measured rows: `{os.path.relpath(args.csv, fc.ROOT)}` (slaves {','.join(map(str, args.slaves))}); nothing is fitted. "
              if args.scheduler_tick else
              f"Fitted: `poll_slice` only, on the {args.fit_cycle} rows of `{os.path.relpath(args.csv, fc.ROOT)}` "
              f"(slaves {','.join(map(str, args.slaves))}); the other cycle is held out. Objective: mean |log(predicted/measured)|. ") +
             f"Predictions: median of {args.frames} simulated frames after {args.warmup_frames} warm-up frames.\n",
             (f"**Tick model, nothing fitted: scheduler_tick = {kernel_tick() * 1e3:.4g} ms** (measured), poll_slice 0.\n"
              if args.scheduler_tick else f"**poll_slice = {best * 1e3:.4g} ms** after {len(evaluations)} evaluations.\n"),
             "| rows | cycle | cells | median abs error | worst |", "|---|---|---:|---:|---:|"]
    for label, cycle, e in (("fitted", args.fit_cycle, fitted), ("held out", [c for c in CYCLES if c != args.fit_cycle][0], held_out)):
        if args.scheduler_tick:
            label = "not fitted"
        worst = max((100 * (pred / float(r["measured_ms"]) - 1) for r, pred in e), key=abs)
        lines.append(f"| {label} | {cycle} | {len(e)} | {median_abs_pct(e):.1f}% | {worst:+.1f}% |")
    lines += ["", "| cycle | slaves | photons | predicted ms (simulated) | measured ms (wall, median) | spread ms | load (1-min) | error |",
              "|---|---:|---:|---:|---:|---:|---:|---:|"]
    for e in (fitted, held_out):
        for r, pred in e:
            lines.append(f"| {r['cycle']} | {r['slaves']} | {r['photons']} | {pred:.2f} | {float(r['measured_ms']):.2f} | "
                         f"{float(r['spread_ms']):.2f} | {r['load_1min']} | {100 * (pred / float(r['measured_ms']) - 1):+.1f}% |")
    lines += ["", "## Evaluations", "", "| poll_slice (s) | mean abs log error |", "|---:|---:|"]
    lines += [f"| {x:.4e} | {v:.4f} |" for x, v in sorted(evaluations)]
    with open(path + ".partial", "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(path + ".partial", path)


def write_model(args, model, cores, rows, poll_slice):
    """Writes OUT and its report for this poll slice (the fitted one; 0 under the tick model, which
    fits nothing, so both of its cycles' rows are held out)."""
    other = [c for c in CYCLES if c != args.fit_cycle][0]
    fitted, held_out = model.errors(poll_slice, args.fit_cycle), model.errors(poll_slice, other)
    command = "tools/calibrate_oversubscription.py " + " ".join(sys.argv[1:])
    report_path = os.path.splitext(args.out)[0] + "_fit.md"
    report(report_path, args, cores, poll_slice, model.evaluations, fitted, held_out, command)
    block = model.block(poll_slice)
    if not args.scheduler_tick:
        loads = sorted(float(r["load_1min"]) for r in rows if r["cycle"] == args.fit_cycle)
        block["poll_slice"]["origin"] = (
            f"fitted by {command} to {len(fitted)} {args.fit_cycle} cells of real MPICH runs on this machine "
            f"(slaves {','.join(map(str, args.slaves))}, >= 3 repeats each, 1-minute load {loads[0]:.1f}-{loads[-1]:.1f}); "
            f"report {os.path.relpath(report_path, fc.ROOT)}")
    with open(args.out + ".partial", "w") as f:
        json.dump(block, f, indent=2)
        f.write("\n")
    os.replace(args.out + ".partial", args.out)
    what = (f"tick model, scheduler_tick {kernel_tick():.4e} s (measured)" if args.scheduler_tick
            else f"poll_slice {poll_slice:.4e} s")
    print(f"calibrate_oversubscription: {what}; median |error| {median_abs_pct(fitted):.1f}% ({args.fit_cycle}), "
          f"{median_abs_pct(held_out):.1f}% ({other}); {args.out}")


def main():
    cli.require("scipy")
    from scipy.optimize import minimize_scalar

    ap = cli.parser(__doc__)
    ap.add_argument("--gisim", metavar="PATH", help="the gisim binary the predictions run (default: $GISIM, else "
                    "the source tree's build/sim/gisim)")
    ap.add_argument("--csv", default=os.path.join(fc.ROOT, "results", "fidelity", "prediction_vs_real.csv"),
                    help="the real runs, tools/fidelity_check.py's table (default results/fidelity/prediction_vs_real.csv)")
    ap.add_argument("--network-platform", default=os.path.join(fc.ROOT, "results", "fidelity", "platform_localhost.json"),
                    help="the calibrate-network platform the model adds to (default results/fidelity/platform_localhost.json)")
    ap.add_argument("--slaves", default="2,3,4", help="comma-separated slave counts whose rows are fitted (default 2,3,4)")
    ap.add_argument("--fit-cycle", choices=CYCLES, default="worst_case",
                    help="the cycle fitted; the other is held out (default worst_case)")
    ap.add_argument("--frames", type=int, default=10, help="simulated frames each prediction is the median of")
    ap.add_argument("--warmup-frames", type=int, default=4, help="simulated frames run first and not judged")
    ap.add_argument("--out", help="the model JSON (default results/fidelity/oversubscription_localhost.json, "
                    "or oversubscription_ticks_localhost.json with --scheduler-tick)")
    ap.add_argument("--scheduler-tick", action="store_true",
                    help="the tick model: measure the kernel's tick and cores, fit nothing (see above)")
    ap.add_argument("--device", default=fc.DEFAULT_DEVICE, help="device model of the physical rows (as fidelity_check.py)")
    args = ap.parse_args()
    try:
        args.slaves = [int(n) for n in args.slaves.split(",")]
    except ValueError:
        ap.error(f"--slaves {args.slaves}: expected comma-separated whole numbers")
    if args.out is None:
        name = "oversubscription_ticks_localhost.json" if args.scheduler_tick else "oversubscription_localhost.json"
        args.out = os.path.join(fc.ROOT, "results", "fidelity", name)
    if any(n < 1 for n in args.slaves) or args.frames < 1 or args.warmup_frames < 0:
        ap.error("--slaves must be >= 1, --frames >= 1 and --warmup-frames >= 0")
    for option, f in (("--csv", args.csv), ("--network-platform", args.network_platform), ("--device", args.device)):
        cli.existing_file(f, option)
    fc.GISIM = locate.find_gisim(args.gisim)
    rows = measured_rows(args.csv, args.slaves)
    cores = len(os.sched_getaffinity(0))
    work = os.path.join(fc.ROOT, "results", "runs", "oversubscription_fit")
    os.makedirs(work, exist_ok=True)
    model = Model(args, rows, cores, work)
    if args.scheduler_tick:
        write_model(args, model, cores, rows, 0.0)
        return
    grid = [-5 + 0.5 * k for k in range(8)]  # 10 us .. 31.6 ms
    values = [model.objective(x) for x in grid]
    k = min(range(len(grid)), key=lambda i: values[i])
    lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
    result = minimize_scalar(model.objective, bounds=(lo, hi), method="bounded", options={"xatol": 0.02, "maxiter": 12})
    best_log = result.x if result.fun < values[k] else grid[k]
    write_model(args, model, cores, rows, 10 ** best_log)


if __name__ == "__main__":
    main()
