#!/usr/bin/env python3
"""Regenerates results/designs/designs.csv: every frame-cycle design (cycle.distribution, the paper's
as master_blocking / master_async) on the same scenes, platforms, slave counts and photon counts,
run with `gisim run` (SMPI, simulated clock), one row per cell.

usage: tools/compare_designs.py [--gisim PATH] [--grid tiny|small|full|clusters64|clusters_large|motion] [--designs LIST] [--out DIR]

gisim: --gisim, else $GISIM, else the gisim installed beside this tool, else the source tree's
build/sim/gisim (tools/gisim_tools/locate.py). --out: results/designs under the current folder
unless given (from the source tree's top folder, the committed results).
--grid tiny: one cell per design (Cornell box with spheres, VM platform, 2 slaves, 1,000 photons),
a check that every design runs, in seconds.

--grid clusters64: the full grid's cells at 64 slaves on the Gigabit and 10 GbE clusters.
--grid clusters_large: the partitioned designs at 1,024 and 4,096 slaves on those clusters, 100,000
photons, under the sampled traffic model (the traffic column says so; every other grid is physical).

--grid motion --out results/designs/moving_objects: the Cornell box with spheres static and with its
glass sphere moving (scenes/cornell_moving_sphere.json), Gigabit, 2 and 8 slaves, 20,000 photons.

Beside the CSV it writes fps_<scene>.png (frames per simulated second per design and cell, refused and
not-run cells marked and named; needs matplotlib, Debian: python3-matplotlib).

Columns: design, scene, platform, slaves, photons (the issue's names; scene and platform by file
stem), sim_ms_per_frame and fps (simulated clock), bytes_per_frame (point-to-point bytes every rank
sent, mean per frame), max_slave_memory_bytes, the mean per-rank breakdown in simulated ms (master,
and mean over slaves: compute, send, receive, idle), rounds, reallocation_bytes_per_frame (moving spheres sent between slaves, mean per frame), status ("ok", or "refused: ..." when
gisim validate or the run refuses the cell, e.g. image_space under a memory limit smaller than the scene;
"not run: ..." for replicated at a slave count its replicas do not divide), traffic (the cycle.traffic
the cell ran: physical, or sampled at fraction 0.1).
The scenarios are generated into a temporary folder this tool creates and removes.
"""
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

from gisim_tools import cli, locate

cli.require("matplotlib")
from gisim_tools import plots  # noqa: E402

ROOT = locate.DATA_ROOT  # platforms/ and scenarios/: the source tree's, or an install's share/gisim
# results name -> cycle keys. "peer_to_peer+gather" is peer_to_peer with cycle.gather_map: the same
# design, its distributed map brought to the master every frame as the other designs do.
DESIGNS = {
    "master_blocking": {"distribution": "master", "variant": "blocking"},
    "master_async": {"distribution": "master", "variant": "async"},
    "peer_to_peer": {"distribution": "peer_to_peer"},
    "peer_to_peer+gather": {"distribution": "peer_to_peer", "gather_map": True},
    "replicated": {"distribution": "replicated",
                   "replication": {"replicas": 2, "leaves_per_partition": 4, "rebalance_every": 1}},
    "replicated+gather": {"distribution": "replicated", "gather_map": True,
                          "replication": {"replicas": 2, "leaves_per_partition": 4, "rebalance_every": 1}},
    "image_space": {"distribution": "image_space"},
    "hierarchical": {"distribution": "hierarchical"},
}
REPLICAS = 2  # the replicated rows' cycle.replication.replicas: slave counts it does not divide are not run
# (scene, slave device, wire format, memory limit MiB or None, platforms, slaves, photons)
GRIDS = {
    "tiny": [
        ("cornell_mirror_glass", "gtx680", "float", None, ["vm_alpha_calibrated"], [2], [1000]),
    ],
    "small": [
        ("cornell_mirror_glass", "gtx680", "float", None, ["vm_alpha_calibrated", "gigabit_beowulf"], [1, 2, 4, 8],
         [1000, 20000]),
        ("big_sphere_room", "h100", "compact", 128, ["gigabit_beowulf"], [8], [20000]),
    ],
    # Sparse but covering: every design on the three shipped scenes and the 1M-triangle scene, on the
    # VM host, Gigabit (the 8-slave Beowulf; the switched Gigabit cluster beyond 8) and 10 GbE, 1-64
    # slaves, 1,000-100,000 photons; the goal cells (Gigabit, 20,000 photons) all there.
    "full": [
        ("cornell_mirror_glass", "gtx680", "float", None, ["vm_alpha_calibrated"], [1, 2, 8], [1000, 20000]),
        ("cornell_mirror_glass", "gtx680", "float", None, ["gigabit_beowulf"], [1, 2, 4, 8], [1000, 20000, 100000]),
        ("cornell_mirror_glass", "gtx680", "float", None, ["gigabit_cluster", "ten_gbe_cluster"], [8, 64],
         [20000, 100000]),
        ("cornell_box", "gtx680", "float", None, ["gigabit_beowulf"], [8], [20000]),
        ("cornell_box", "gtx680", "float", None, ["ten_gbe_cluster"], [64], [20000]),
        ("specular_spheres_room", "gtx680", "float", None, ["gigabit_beowulf"], [8], [20000]),
        ("specular_spheres_room", "gtx680", "float", None, ["ten_gbe_cluster"], [64], [20000]),
        ("big_sphere_room", "h100", "compact", 128, ["gigabit_beowulf"], [8], [20000]),
        ("big_sphere_room", "h100", "compact", 128, ["gigabit_cluster", "ten_gbe_cluster"], [64], [20000, 100000]),
    ],
    # Moving objects: the same scene static and with the glass sphere rising 80 mm per frame.
    "motion": [
        ("cornell_mirror_glass", "gtx680", "float", None, ["gigabit_beowulf"], [2, 8], [20000]),
        ("cornell_moving_sphere", "gtx680", "float", None, ["gigabit_beowulf"], [2, 8], [20000]),
    ],
}
# The full grid's cells at 64 slaves on the two switched clusters: where one master's link bounds the
# master designs and a tree of sub-masters is meant to help.
GRIDS["clusters64"] = [(scene, device, wire, limit, [p for p in platforms if p in ("gigabit_cluster", "ten_gbe_cluster")],
                        [64], photons)
                       for scene, device, wire, limit, platforms, slaves, photons in GRIDS["full"]
                       if 64 in slaves and any(p in ("gigabit_cluster", "ten_gbe_cluster") for p in platforms)]
# Thousands of slaves on the two switched clusters, under the sampled traffic model (fraction 0.1):
# the physical cycle of 1,024 ranks takes too long to simulate here. The partitioned designs only
# (image_space holds the whole scene on every slave); at 4,096 slaves the designs whose per-round
# all-to-all makes a cell take tens of minutes of wall clock are not run (GRID_SKIP).
GRIDS["clusters_large"] = [("cornell_mirror_glass", "gtx680", "float", None, ["gigabit_cluster", "ten_gbe_cluster"],
                            [1024, 4096], [100000])]
GRID_TRAFFIC = {"clusters_large": "sampled"}
GRID_SKIP = {"clusters_large": {("peer_to_peer", 4096): "its per-round all-to-all over 4,096 ranks takes longer to "
                                                        "simulate than this grid allows (see results/designs/README.md)",
                                ("replicated", 4096): "its per-round all-to-all over 4,096 ranks takes longer to "
                                                      "simulate than this grid allows (see results/designs/README.md)"}}
# Grids that run only some designs (the others run every design).
GRID_DESIGNS = {"motion": ["master_blocking", "master_async", "peer_to_peer", "replicated", "image_space"],
                "clusters_large": ["master_blocking", "master_async", "peer_to_peer", "replicated", "hierarchical"]}
COLUMNS = ["design", "scene", "platform", "slaves", "photons", "sim_ms_per_frame", "fps", "bytes_per_frame",
           "max_slave_memory_bytes", "master_compute_ms", "master_send_ms", "master_receive_ms", "master_idle_ms",
           "slave_compute_ms", "slave_send_ms", "slave_receive_ms", "slave_idle_ms", "rounds",
           "reallocation_bytes_per_frame", "status", "traffic"]


def scenario(name, design, scene, device, wire, limit, platform, slaves, photons, output, traffic="physical"):
    s = {
        "name": name,
        "platform": os.path.join(ROOT, "platforms", platform + ".json"),
        "scene": os.path.join(ROOT, "scenarios", "scenes", scene + ".json"),
        "devices": {"master": os.path.join(ROOT, "platforms/devices/cpu_core.json"),
                    "slave": os.path.join(ROOT, "platforms/devices", device + ".json")},
        "cycle": dict({"traffic": traffic, "bounce_limit": 5, "frames": 2, "wire_format": wire, "seed": 1},
                      **DESIGNS[design], **({"sample_fraction": 0.1} if traffic == "sampled" else {})),
        "sweep": {"machines": slaves, "photons": photons},
        "output": output,
    }
    if limit:
        s["memory_limit_per_rank_MiB"] = limit
    return s


def status_rows(design, scene, platform, slaves, photons, status, traffic):
    """Rows for cells that did not run, with why."""
    return [dict({k: "" for k in COLUMNS}, design=design, scene=scene, platform=platform, slaves=m, photons=n,
                 status=status, traffic=traffic) for m in slaves for n in photons]


def rows_of(result, design, scene, platform, traffic):
    frames = [json.loads(l) for l in open(os.path.join(result, "frames.jsonl"))]
    cells = list(csv.DictReader(open(os.path.join(result, "cells.csv"))))
    phys = {(r["machines"], r["photons"]): r for r in csv.DictReader(open(os.path.join(result, "physical_cells.csv")))}
    out = []
    for c in cells:
        key = (c["machines"], c["photons"])
        p = phys[key]
        mine = [f for f in frames if str(f["machines"]) == c["machines"] and str(f["photons"]) == c["photons"]]
        sent = sum(sum(f["rank_bytes_sent"]) for f in mine) / len(mine)
        ms = lambda k: repr(float(p[k]) * 1e3)  # round-trip precision, as gisim writes its CSVs
        out.append({"design": design, "scene": scene, "platform": platform, "slaves": c["machines"],
                    "photons": c["photons"], "sim_ms_per_frame": c["mean_frame_ms"], "fps": c["fps"],
                    "bytes_per_frame": "%.0f" % sent, "max_slave_memory_bytes": p["max_slave_memory_bytes"],
                    "master_compute_ms": ms("master_compute_s"), "master_send_ms": ms("master_send_s"),
                    "master_receive_ms": ms("master_receive_s"), "master_idle_ms": ms("master_idle_s"),
                    "slave_compute_ms": ms("slave_compute_s"), "slave_send_ms": ms("slave_send_s"),
                    "slave_receive_ms": ms("slave_receive_s"), "slave_idle_ms": ms("slave_idle_s"),
                    "rounds": c["rounds"],
                    "reallocation_bytes_per_frame": "%.0f" % (sum(f.get("reallocation_bytes", 0) for f in mine) / len(mine)),
                    "status": "ok", "traffic": traffic})
    return out


def write_plots(rows, designs, out):
    """fps_<scene>.png: frames per simulated second per design, one group per (platform, slaves, photons)
    cell; refused and not-run cells are marked and named (gisim_tools/plots.py)."""
    for scene in sorted({r["scene"] for r in rows}):
        mine = [r for r in rows if r["scene"] == scene and r["design"] in designs]
        plots.design_bars(mine, os.path.join(out, "fps_%s.png" % scene), scene)


def arguments():
    ap = cli.parser(__doc__)
    ap.add_argument("--gisim", metavar="PATH", help="the gisim binary to run (default: $GISIM, else the one "
                    "installed beside this tool, else the source tree's build/sim/gisim)")
    ap.add_argument("--grid", default="small", choices=sorted(GRIDS),
                    help="which cells to run (default small; tiny is one cell per design, for a quick check)")
    ap.add_argument("--designs", type=cli.name_list(list(DESIGNS), "designs"), metavar="LIST",
                    help="only these designs, comma-separated (default: every design the grid runs): " + ", ".join(DESIGNS))
    ap.add_argument("--out", default=os.path.join("results", "designs"), metavar="DIR",
                    help="folder for designs.csv and fps_<scene>.png (default results/designs under the current folder)")
    return ap.parse_args()


def main():
    args = arguments()
    gisim = locate.find_gisim(args.gisim)
    if os.path.exists(args.out) and not os.path.isdir(args.out):
        cli.fail(f"--out {args.out}: exists and is not a folder")
    designs = [d for d in GRID_DESIGNS.get(args.grid, DESIGNS) if not args.designs or d in args.designs]
    if not designs:
        cli.fail(f"--designs {','.join(args.designs)}: none of them is in grid {args.grid} "
                 f"({', '.join(GRID_DESIGNS.get(args.grid, DESIGNS))})")
    work = tempfile.mkdtemp(prefix="gisim_designs_")
    rows = []
    try:
        traffic = GRID_TRAFFIC.get(args.grid, "physical")
        skip = GRID_SKIP.get(args.grid, {})
        for scene, device, wire, limit, platforms, all_slaves, photons in GRIDS[args.grid]:
            for platform in platforms:
                for design in designs:
                    slaves = [m for m in all_slaves if (design, m) not in skip]
                    for m in all_slaves:
                        if (design, m) in skip:
                            rows.extend(status_rows(design, scene, platform, [m], photons, "not run: " + skip[(design, m)],
                                                    traffic))
                    if DESIGNS[design]["distribution"] == "replicated":
                        held = [m for m in slaves if m % REPLICAS == 0]
                        for m in sorted(set(slaves) - set(held)):
                            rows.extend(status_rows(design, scene, platform, [m], photons,
                                                    "not run: %d slave(s) cannot hold %d replicas" % (m, REPLICAS),
                                                    traffic))
                        slaves = held
                    if not slaves:
                        continue
                    name = ("d_%s_%s_%s" % (design.replace("+", "_"), scene, platform))[:64]  # scenario names: at most 64
                    path = os.path.join(work, name + ".json")
                    output = os.path.join(work, name)
                    with open(path, "w") as f:
                        json.dump(scenario(name, design, scene, device, wire, limit, platform, slaves, photons, output,
                                           traffic), f)
                    check = subprocess.run([gisim, "validate", path], capture_output=True, text=True)
                    if check.returncode != 0:
                        said = (check.stderr or check.stdout).strip().splitlines()
                        reason = said[-1] if said else "exit status %d" % check.returncode
                        print("refused:", design, scene, platform, "-", reason, file=sys.stderr)
                        rows.extend(status_rows(design, scene, platform, slaves, photons,
                                                "refused: " + reason.replace(path, name + ".json").replace(ROOT + "/", ""),
                                                traffic))
                        continue
                    print("running", design, scene, platform, file=sys.stderr, flush=True)
                    started = time.monotonic()
                    ran = subprocess.run([gisim, "run", path], capture_output=True, text=True)
                    print("  %.1f s of wall clock" % (time.monotonic() - started), file=sys.stderr, flush=True)
                    if ran.returncode != 0:  # refused by the run itself (e.g. a partition over the memory limit)
                        lines = [l for l in (ran.stderr + ran.stdout).splitlines() if "gisim_cycle (rank" in l]
                        reason = (lines[0].split("): ", 1)[-1] if lines else "exit status %d" % ran.returncode)
                        print("refused by run:", design, scene, platform, "-", reason, file=sys.stderr)
                        rows.extend(status_rows(design, scene, platform, slaves, photons,
                                                "refused: " + reason.replace(path, name + ".json"), traffic))
                        continue
                    rows.extend(rows_of(output, design, scene, platform, traffic))
    finally:
        shutil.rmtree(work)
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "designs.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        w.writerows(rows)
    print("wrote", os.path.join(args.out, "designs.csv"), len(rows), "rows", file=sys.stderr)
    write_plots(rows, designs, args.out)


if __name__ == "__main__":
    main()
