#!/usr/bin/env python3
"""How far each design scales: every design's scaling analysis over slave counts, per scene, platform
and photon count, under the sampled traffic model (cycle.traffic "sampled", fraction 0.1), into
results/scaling/designs/.

usage: tools/scale_designs.py [--gisim PATH] [--scenes LIST] [--platforms LIST] [--designs LIST]
                              [--slaves LIST] [--photons LIST] [--most-slaves DESIGN=N,...] [--jobs N]
                              [--out DIR]

gisim: --gisim, else $GISIM, else the gisim installed beside this tool, else the source tree's
build/sim/gisim (tools/gisim_tools/locate.py).

One sweep per (scene, platform, design), every slave count of --slaves (at most the design's
--most-slaves) x every photon count of --photons, 2 frames a cell, each cell run as a shard of it
(`gisim run --shard I/N`) and the shards then joined (`gisim merge`) into one run; the scenario is
compare_designs.py's for that design and scene (slave device, wire format; replicated with 2
replicas, so it runs only where 2 divides the slaves), with peer_to_peer's byte counts routed
(cycle.peer_counts "routed": the alltoall's N+1 counts on every rank do not fit at 16,384 slaves).
--jobs runs that many cells at once, the biggest first (each is one simulation process on one core).

Writes into --out (default results/scaling/designs under the current folder):
  SCENE/PLATFORM/DESIGN/   scenario.json, run/ (the merged results: scaling.csv, scaling_fits.csv,
                           cells.csv, physical_cells.csv, frames.jsonl, report.html, ...), the
                           shard folders, each shard's log (gisim_run_shard_I.log, written as the
                           cell runs: its progress lines) and scaling.png
  designs_scaling.csv      a row per cell: compare_designs.py's columns (the simulated frame and
                           where the master's and the slaves' time went) with speedup and efficiency
                           against the design's own fewest slaves, the wall seconds the cell's
                           frames took to simulate and the simulation's peak resident memory in GiB
                           (from gisim's progress lines, every 5 s); cells not run say why in `status`
  optima.csv               a row per (scene, platform, design, photons): the optimum slave count of
                           that run's scaling_fits.csv, its frame and speedup, the most slaves run, and
                           the wall seconds its cells' frames took to simulate, summed
  scaling_SCENE.png        frame time (simulated ms, log) against slaves, a panel per platform and
                           photon count, a line per design
A run that fails leaves its folder and the reason in `status`; the tool then exits 1. A folder that
already holds its run's finished results (the same scenario.json, and summary.json, which gisim writes
last) is kept and not run again, and so is each shard it had published (gisim publishes a shard's
folder whole): run the tool again after an interruption, or with more designs.
"""
import argparse
import csv
import json
import os
import re
import subprocess
import sys
import threading
from concurrent.futures import ThreadPoolExecutor

from gisim_tools import cli, locate

cli.require("matplotlib")
import compare_designs  # noqa: E402
from gisim_tools import plots  # noqa: E402

SCENES = {  # scene -> (slave device, wire format), as compare_designs.py's grids run them
    "cornell_mirror_glass": ("gtx680", "float"),
    "big_sphere_room": ("h100", "compact"),
}
PLATFORMS = ["gigabit_cluster", "ten_gbe_cluster", "infiniband_fat_tree"]
DESIGNS = ["master_blocking", "master_async", "peer_to_peer", "replicated", "hierarchical", "image_space"]
COLUMNS = compare_designs.COLUMNS + ["speedup", "efficiency", "baseline_slaves", "wall_s_per_cell",
                                     "peak_resident_gib"]
RESIDENT = re.compile(r"([0-9.]+) GiB resident")
OPTIMA = ["scene", "platform", "design", "photons", "baseline_slaves", "optimum_slaves", "optimum_sim_ms_per_frame",
          "optimum_speedup", "most_slaves_run", "sim_ms_per_frame_at_most_slaves", "wall_s"]


def int_list(text):
    try:
        values = [int(v) for v in text.split(",") if v]
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}': comma-separated whole numbers")
    if not values or min(values) < 1 or len(set(values)) != len(values):
        raise argparse.ArgumentTypeError(f"'{text}': comma-separated whole numbers >= 1, none twice")
    return sorted(values)


def most_slaves(text):
    """--most-slaves design=N,...: a cap per design."""
    caps = {}
    for part in (p for p in text.split(",") if p):
        design, _, n = part.partition("=")
        if design not in DESIGNS or not n.isdigit() or int(n) < 1:
            raise argparse.ArgumentTypeError(f"'{part}': DESIGN=N with DESIGN one of {', '.join(DESIGNS)}, N >= 1")
        caps[design] = int(n)
    return caps


def arguments():
    ap = cli.parser(__doc__)
    ap.add_argument("--gisim", metavar="PATH", help="the gisim binary to run (default: $GISIM, else the one "
                    "installed beside this tool, else the source tree's build/sim/gisim)")
    ap.add_argument("--scenes", type=cli.name_list(list(SCENES), "scenes"), default=list(SCENES), metavar="LIST",
                    help="scenes (scenarios/scenes/NAME.json), comma-separated (default: " + ",".join(SCENES) + ")")
    ap.add_argument("--platforms", type=cli.name_list(PLATFORMS, "platforms"), default=PLATFORMS, metavar="LIST",
                    help="platforms (platforms/NAME.json), comma-separated (default: " + ",".join(PLATFORMS) + ")")
    ap.add_argument("--designs", type=cli.name_list(DESIGNS, "designs"), default=DESIGNS, metavar="LIST",
                    help="designs, comma-separated (default: all six)")
    ap.add_argument("--slaves", type=int_list, default=[1, 4, 16, 64, 256, 1024], metavar="LIST",
                    help="slave counts, comma-separated (default 1,4,16,64,256,1024)")
    ap.add_argument("--photons", type=int_list, default=[100000, 1000000], metavar="LIST",
                    help="photons per frame, comma-separated (default 100000,1000000)")
    ap.add_argument("--most-slaves", type=most_slaves, default={}, metavar="DESIGN=N,...",
                    help="run DESIGN at no more than N slaves (the counts above it are rows that say so)")
    ap.add_argument("--jobs", type=int, default=1, metavar="N", help="runs at once (default 1)")
    ap.add_argument("--out", default=os.path.join("results", "scaling", "designs"), metavar="DIR",
                    help="results folder (default results/scaling/designs under the current folder)")
    args = ap.parse_args()
    if args.jobs < 1:
        cli.fail(f"--jobs {args.jobs}: at least 1")
    return args


def scenario_for(design, scene, platform, slaves, photons, output):
    device, wire = SCENES[scene]
    name = ("scale_%s_%s_%s" % (design, scene, platform))[:64]
    s = compare_designs.scenario(name, design, scene, device, wire, None, platform, slaves, photons, output, "sampled")
    if design == "peer_to_peer":
        s["cycle"]["peer_counts"] = "routed"
    return s


def planned_slaves(design, slaves, caps):
    """The slave counts this design runs, and the rows of those it does not."""
    run, skipped = [], []
    for m in slaves:
        if m > caps.get(design, m):
            skipped.append((m, "not run: above --most-slaves %s=%d" % (design, caps[design])))
        elif design == "replicated" and m % compare_designs.REPLICAS:
            skipped.append((m, "not run: %d slave(s) cannot hold %d replicas" % (m, compare_designs.REPLICAS)))
        else:
            run.append(m)
    return run, skipped


def scaled_rows(rows, scaling_csv):
    """Adds speedup, efficiency and baseline_slaves from the run's own scaling.csv."""
    scaling = {(r["slaves"], r["photons"]): r for r in plots.read_csv(scaling_csv)}
    for row in rows:
        s = scaling[(row["slaves"], row["photons"])]
        row.update(speedup=s["speedup"], efficiency=s["efficiency"], baseline_slaves=s["baseline_slaves"])
    return rows


class Run:
    """One design's sweep on one scene and platform: a scenario whose cells run as shards, one cell
    each (`gisim run --shard I/N`), then merged into one run folder (`gisim merge`)."""

    def __init__(self, design, scene, platform, slaves, photons, folder):
        self.design, self.scene, self.platform, self.slaves, self.photons = design, scene, platform, slaves, photons
        self.folder = folder
        self.scenario = os.path.join(folder, "scenario.json")
        self.results = os.path.join(folder, "run")
        self.cells = [(m, n) for m in slaves for n in photons]  # gisim's cell order: slaves, then photons
        self.lock = threading.Lock()  # shards of one run may finish at once
        self.failure = None  # (status text, exit status) of the first shard that did not finish
        self.reused = False  # the folder held this run already
        self.done = set()  # shards published by an earlier call of the tool for the same scenario

    def write_scenario(self):
        """Writes scenario.json; returns whether this folder already holds its finished run (the same
        scenario, and the results gisim writes last), which is then kept instead of run again. With
        the same scenario but no finished run, the shards already published are kept (`done`)."""
        text = json.dumps(scenario_for(self.design, self.scene, self.platform, self.slaves, self.photons,
                                       self.results), indent=1)
        same = False
        if os.path.isfile(self.scenario):
            with open(self.scenario) as f:
                same = f.read() == text
        if same and os.path.isfile(os.path.join(self.results, "summary.json")):
            self.reused = True
            return True
        self.done = {i for i in range(1, len(self.cells) + 1)
                     if same and os.path.isfile(os.path.join(self.shard_folder(i), "shard.json"))}
        os.makedirs(self.folder, exist_ok=True)
        with open(self.scenario, "w") as f:
            f.write(text)
        return False

    def shard_folder(self, index):
        return "%s.shard-%d-of-%d" % (self.results, index, len(self.cells))

    def shard_log(self, index):
        return os.path.join(self.folder, "gisim_run_shard_%d.log" % index)

    def run_shard(self, gisim, index):
        # Written as the shard runs (gisim's progress lines every 5 s of wall), so that a cell of
        # tens of minutes can be followed with `tail -f`.
        with open(self.shard_log(index), "w") as log:
            status = subprocess.run([gisim, "run", self.scenario, "--shard", "%d/%d" % (index, len(self.cells))],
                                    stdout=log, stderr=subprocess.STDOUT).returncode
        with open(self.shard_log(index)) as log:
            said = [l for l in log.read().splitlines() if "error" in l or "gisim_cycle (rank" in l]
        with self.lock:
            if status != 0 and self.failure is None:
                self.failure = (said[0] if said else "exit status %d" % status, status)

    def peak_resident(self, cell):
        """The largest resident memory of the simulation a cell's progress lines reported (one every 5 s
        of wall: a floor under the true peak; empty for a cell too short to report, or a kept run
        whose cells were not run as shards)."""
        log = self.shard_log(self.cells.index(cell) + 1)
        if not os.path.isfile(log):
            return ""
        with open(log) as f:
            seen = [float(v) for v in RESIDENT.findall(f.read())]
        return "%.2f" % max(seen) if seen else ""

    def merge(self, gisim):
        if self.failure:
            return
        shards = [self.shard_folder(i) for i in range(1, len(self.cells) + 1)]
        ran = subprocess.run([gisim, "merge", self.scenario, *shards, "--output", self.results],
                             capture_output=True, text=True)
        if ran.returncode != 0:
            self.failure = ("gisim merge: " + (ran.stderr + ran.stdout).strip().splitlines()[-1], ran.returncode)

    def rows_and_optima(self):
        """(rows, optima rows, failure text or None); a refused run is rows that say so, not a failure."""
        if self.failure:
            text, status = self.failure
            status_text = ("refused: " if status == 2 else "failed: ") + text
            rows = compare_designs.status_rows(self.design, self.scene, self.platform, self.slaves, self.photons,
                                               status_text, "sampled")
            return rows, [], None if status == 2 else status_text
        rows = scaled_rows(compare_designs.rows_of(self.results, self.design, self.scene, self.platform, "sampled"),
                           os.path.join(self.results, "scaling.csv"))
        walls = {(r["machines"], r["photons"]): r for r in plots.read_csv(os.path.join(self.results, "cells_wall.csv"))}
        for row in rows:
            row["wall_s_per_cell"] = walls[(row["slaves"], row["photons"])]["wall_total_s"]
            row["peak_resident_gib"] = self.peak_resident((int(row["slaves"]), int(row["photons"])))
        scaling = plots.read_csv(os.path.join(self.results, "scaling.csv"))
        fits = plots.read_csv(os.path.join(self.results, "scaling_fits.csv"))
        plots.scaling(scaling, fits, os.path.join(self.folder, "scaling.png"),
                      f"{self.design}: {self.scene} on {self.platform} (sampled)")
        optima = []
        for fit in fits:
            mine = [r for r in rows if r["photons"] == fit["photons"]]
            most = max(mine, key=lambda r: int(r["slaves"]))
            optima.append({"scene": self.scene, "platform": self.platform, "design": self.design,
                           "photons": fit["photons"], "baseline_slaves": fit["baseline_slaves"],
                           "optimum_slaves": fit["optimum_slaves"],
                           "optimum_sim_ms_per_frame": fit["optimum_mean_frame_ms"],
                           "optimum_speedup": fit["optimum_speedup"], "most_slaves_run": most["slaves"],
                           "sim_ms_per_frame_at_most_slaves": most["sim_ms_per_frame"],
                           "wall_s": "%.1f" % sum(float(r["wall_s_per_cell"]) for r in mine)})
        return rows, optima, None


def write_csv(path, columns, rows):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)


def main():
    args = arguments()
    gisim = locate.find_gisim(args.gisim)
    if os.path.exists(args.out) and not os.path.isdir(args.out):
        cli.fail(f"--out {args.out}: exists and is not a folder")
    runs, rows, optima, failures = [], [], [], []
    for scene in args.scenes:
        for platform in args.platforms:
            for design in args.designs:
                slaves, skipped = planned_slaves(design, args.slaves, args.most_slaves)
                for m, why in skipped:
                    rows += compare_designs.status_rows(design, scene, platform, [m], args.photons, why, "sampled")
                if slaves:
                    folder = os.path.abspath(os.path.join(args.out, scene, platform, design))
                    runs.append(Run(design, scene, platform, slaves, args.photons, folder))
    to_run = [run for run in runs if not run.write_scenario()]
    for run in runs:
        if run.reused:
            print("kept", run.design, run.scene, run.platform, "(its finished run is there)", file=sys.stderr)
    # The biggest cells first, so that the last to finish are short ones.
    shards = sorted(((run, i + 1) for run in to_run for i in range(len(run.cells)) if i + 1 not in run.done),
                    key=lambda job: (-job[0].cells[job[1] - 1][0], -job[0].cells[job[1] - 1][1]))

    print_lock = threading.Lock()  # one whole line at a time from the --jobs threads

    def one(job):
        run, index = job
        m, n = run.cells[index - 1]
        with print_lock:
            print("running %s %s %s %d slaves x %d photons (progress: %s)" %
                  (run.design, run.scene, run.platform, m, n, run.shard_log(index)), file=sys.stderr, flush=True)
        run.run_shard(gisim, index)

    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        list(pool.map(one, shards))
    for run in to_run:
        run.merge(gisim)
    for run in runs:
        got, best, failure = run.rows_and_optima()
        rows += got
        optima += best
        if failure:
            failures.append("%s %s %s: %s" % (run.design, run.scene, run.platform, failure))
    order = {d: i for i, d in enumerate(DESIGNS)}
    rows.sort(key=lambda r: (r["scene"], PLATFORMS.index(r["platform"]), order[r["design"]], int(r["photons"]),
                             int(r["slaves"])))
    write_csv(os.path.join(args.out, "designs_scaling.csv"), COLUMNS, rows)
    write_csv(os.path.join(args.out, "optima.csv"), OPTIMA, optima)
    for scene in args.scenes:
        plots.design_scaling([r for r in rows if r["scene"] == scene], os.path.join(args.out, f"scaling_{scene}.png"),
                             f"{scene}: every design's frame time against slaves (sampled traffic, fraction 0.1)")
    print("wrote", os.path.join(args.out, "designs_scaling.csv"), len(rows), "rows", file=sys.stderr)
    for f in failures:
        print("failed:", f, file=sys.stderr)
    sys.exit(cli.EXIT_FAILED if failures else cli.EXIT_DONE)


if __name__ == "__main__":
    main()
