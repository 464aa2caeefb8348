#!/usr/bin/env python3
"""Two gisim builds against each other on the same real runs, interleaved.

usage: ab_real_runs.py --a GISIM_A --b GISIM_B [--repeats N] [--photons LIST] [--cycles LIST]

For a change that may alter real MPICH runs (the launcher, the frame-cycle programs), this runs the
1-slave localhost cells of tools/fidelity_check.py (UCX over TCP on the loopback) with build A, then
build B, then A again ..., so that both see the same drift of this shared machine's speed. Each run
has 4 warm-up frames and 10 judged ones, as in the fidelity check. Prints, per cycle and photon
count, the median over the repeats of each run's median judged frame (ms, wall clock) and the
spread (max - min over the repeats) for A and for B, and the 1-minute load before the first run.
Every run holds /work/measure.lock, as every real measurement here does.
"""
import argparse
import os
import statistics
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fidelity_check as fc  # noqa: E402
from gisim_tools import cli  # noqa: E402

WARMUP_FRAMES = 4
JUDGED_FRAMES = 10


def positive_int_list(text):
    try:
        values = [int(x) for x in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}': expected comma-separated whole numbers")
    if not values or min(values) < 1:
        raise argparse.ArgumentTypeError(f"'{text}': every value must be at least 1")
    return values


def cycle_list(text):
    cycles = text.split(",")
    for c in cycles:
        if c not in ("physical", "worst_case"):
            raise argparse.ArgumentTypeError(f"'{c}': allowed cycles are physical, worst_case")
    return cycles


def main():
    ap = cli.parser(__doc__)
    ap.add_argument("--a", required=True, help="gisim binary A (the baseline)")
    ap.add_argument("--b", required=True, help="gisim binary B (the candidate)")
    ap.add_argument("--repeats", type=int, default=5, help="runs of each build per cycle, 1-50 (default 5)")
    ap.add_argument("--photons", type=positive_int_list, default=[1000, 5000, 10000, 20000],
                    help="comma-separated photon counts (default 1000,5000,10000,20000)")
    ap.add_argument("--cycles", type=cycle_list, default=["physical", "worst_case"],
                    help="comma-separated cycles: physical, worst_case (default both)")
    ap.add_argument("--device", default=os.path.join(fc.ROOT, "results", "fidelity", "cpu_core_cornell_box.json"),
                    help="device model of the physical cycle (default results/fidelity/cpu_core_cornell_box.json)")
    ap.add_argument("--platform", default=os.path.join(fc.ROOT, "results", "fidelity", "platform_localhost.json"),
                    help="the platform of the scenarios (default results/fidelity/platform_localhost.json)")
    args = ap.parse_args()
    if not 1 <= args.repeats <= 50:
        ap.error(f"--repeats {args.repeats}: allowed 1-50")
    for flag, path in (("--a", args.a), ("--b", args.b)):
        if not (os.path.isfile(path) and os.access(path, os.X_OK)):
            cli.fail(f"{flag} {path}: not an executable file")
    for flag, path in (("--device", args.device), ("--platform", args.platform)):
        if not os.path.isfile(path):
            cli.fail(f"{flag} {path}: no such file")

    frames = WARMUP_FRAMES + JUDGED_FRAMES
    load = fc.load_1min()
    medians = {}  # (cycle, build, photons) -> [median judged frame ms per repeat]
    with tempfile.TemporaryDirectory(prefix="ab_real_runs.") as work:
        for cycle in args.cycles:
            scen = fc.scenario(work, cycle, cycle, os.path.abspath(args.platform), 1, args.photons, frames, args.device)
            for rep in range(args.repeats):
                for build, binary in (("A", args.a), ("B", args.b)):
                    out = os.path.join(work, f"{cycle}_{build}_{rep}")
                    fc.run([binary, "run", scen, "--backend", "mpich", "--output", out] + fc.LOCALHOST_ARGS,
                           timeout=fc.RUN_TIMEOUT_S, records=out, measured=True)
                    judged = fc.median_frame_ms(fc.frame_ms(out), WARMUP_FRAMES)
                    for photons, ms in judged.items():
                        medians.setdefault((cycle, build, photons), []).append(ms)

    print(f"\n1-slave localhost cells, {args.repeats} interleaved repeats per build, 1-minute load {load:.2f} "
          f"before the first run; ms per frame, wall clock (median over repeats of each run's median of "
          f"{JUDGED_FRAMES} judged frames; spread = max - min over repeats)")
    print(f"A = {args.a}\nB = {args.b}\n")
    print(f"{'cycle':<11} {'photons':>8} {'A median':>9} {'A spread':>9} {'B median':>9} {'B spread':>9} {'B/A':>6}")
    for cycle in args.cycles:
        for photons in args.photons:
            a, b = medians[(cycle, "A", photons)], medians[(cycle, "B", photons)]
            ma, mb = statistics.median(a), statistics.median(b)
            print(f"{cycle:<11} {photons:>8} {ma:>9.3f} {max(a) - min(a):>9.3f} {mb:>9.3f} {max(b) - min(b):>9.3f} "
                  f"{mb / ma:>6.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
