#!/usr/bin/env python3
"""Regenerates results/designs/designs.csv: every frame-cycle design (cycle.distribution, the paper's
as master_blocking / master_async) on the same scenes, platforms, slave counts and photon counts,
run with `gisim run` (SMPI, simulated clock), one row per cell.

usage: tools/compare_designs.py [--gisim build-nocuda/sim/gisim] [--grid small] [--out results/designs]

Columns: design, scene, platform, slaves, photons (the issue's names; scene and platform by file
stem), sim_ms_per_frame and fps (simulated clock), bytes_per_frame (point-to-point bytes every rank
sent, mean per frame), max_slave_memory_bytes, the mean per-rank breakdown in simulated ms (master,
and mean over slaves: compute, send, receive, idle), rounds, status ("ok", or "refused: ..." when
gisim validate refuses the cell, e.g. image_space under a memory limit smaller than the scene).
The scenarios are generated into a temporary folder this tool creates and removes.
"""
import argparse
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# results name -> cycle keys. "peer_to_peer+gather" is peer_to_peer with cycle.gather_map: the same
# design, its distributed map brought to the master every frame as the other designs do.
DESIGNS = {
    "master_blocking": {"distribution": "master", "variant": "blocking"},
    "master_async": {"distribution": "master", "variant": "async"},
    "peer_to_peer": {"distribution": "peer_to_peer"},
    "peer_to_peer+gather": {"distribution": "peer_to_peer", "gather_map": True},
    "image_space": {"distribution": "image_space"},
}
# (scene, slave device, wire format, memory limit MiB or None, platforms, slaves, photons)
GRIDS = {
    "small": [
        ("cornell_mirror_glass", "gtx680", "float", None, ["vm_alpha_calibrated", "gigabit_beowulf"], [1, 2, 4, 8],
         [1000, 20000]),
        ("big_sphere_room", "h100", "compact", 128, ["gigabit_beowulf"], [8], [20000]),
    ],
}
COLUMNS = ["design", "scene", "platform", "slaves", "photons", "sim_ms_per_frame", "fps", "bytes_per_frame",
           "max_slave_memory_bytes", "master_compute_ms", "master_send_ms", "master_receive_ms", "master_idle_ms",
           "slave_compute_ms", "slave_send_ms", "slave_receive_ms", "slave_idle_ms", "rounds", "status"]


def scenario(name, design, scene, device, wire, limit, platform, slaves, photons, output):
    s = {
        "name": name,
        "platform": os.path.join(ROOT, "platforms", platform + ".json"),
        "scene": os.path.join(ROOT, "scenarios", "scenes", scene + ".json"),
        "devices": {"master": os.path.join(ROOT, "platforms/devices/cpu_core.json"),
                    "slave": os.path.join(ROOT, "platforms/devices", device + ".json")},
        "cycle": dict({"traffic": "physical", "bounce_limit": 5, "frames": 2, "wire_format": wire, "seed": 1},
                      **DESIGNS[design]),
        "sweep": {"machines": slaves, "photons": photons},
        "output": output,
    }
    if limit:
        s["memory_limit_per_rank_MiB"] = limit
    return s


def rows_of(result, design, scene, platform):
    frames = [json.loads(l) for l in open(os.path.join(result, "frames.jsonl"))]
    cells = list(csv.DictReader(open(os.path.join(result, "cells.csv"))))
    phys = {(r["machines"], r["photons"]): r for r in csv.DictReader(open(os.path.join(result, "physical_cells.csv")))}
    out = []
    for c in cells:
        key = (c["machines"], c["photons"])
        p = phys[key]
        mine = [f for f in frames if str(f["machines"]) == c["machines"] and str(f["photons"]) == c["photons"]]
        sent = sum(sum(f["rank_bytes_sent"]) for f in mine) / len(mine)
        ms = lambda k: "%.6g" % (float(p[k]) * 1e3)
        out.append({"design": design, "scene": scene, "platform": platform, "slaves": c["machines"],
                    "photons": c["photons"], "sim_ms_per_frame": c["mean_frame_ms"], "fps": c["fps"],
                    "bytes_per_frame": "%.0f" % sent, "max_slave_memory_bytes": p["max_slave_memory_bytes"],
                    "master_compute_ms": ms("master_compute_s"), "master_send_ms": ms("master_send_s"),
                    "master_receive_ms": ms("master_receive_s"), "master_idle_ms": ms("master_idle_s"),
                    "slave_compute_ms": ms("slave_compute_s"), "slave_send_ms": ms("slave_send_s"),
                    "slave_receive_ms": ms("slave_receive_s"), "slave_idle_ms": ms("slave_idle_s"),
                    "rounds": c["rounds"], "status": "ok"})
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gisim", default=os.path.join(ROOT, "build-nocuda/sim/gisim"))
    ap.add_argument("--grid", default="small", choices=sorted(GRIDS))
    ap.add_argument("--out", default=os.path.join(ROOT, "results/designs"))
    args = ap.parse_args()
    work = tempfile.mkdtemp(prefix="gisim_designs_")
    rows = []
    try:
        for scene, device, wire, limit, platforms, slaves, photons in GRIDS[args.grid]:
            for platform in platforms:
                for design in DESIGNS:
                    name = "designs_%s_%s_%s" % (design.replace("+", "_"), scene, platform)
                    path = os.path.join(work, name + ".json")
                    output = os.path.join(work, name)
                    with open(path, "w") as f:
                        json.dump(scenario(name, design, scene, device, wire, limit, platform, slaves, photons, output), f)
                    check = subprocess.run([args.gisim, "validate", path], capture_output=True, text=True)
                    if check.returncode != 0:
                        reason = (check.stderr or check.stdout).strip().splitlines()[-1]
                        print("refused:", design, scene, platform, "-", reason, file=sys.stderr)
                        for m in slaves:
                            for n in photons:
                                rows.append(dict({k: "" for k in COLUMNS}, design=design, scene=scene, platform=platform,
                                                 slaves=m, photons=n, status="refused: " + reason.replace(path, name + ".json")))
                        continue
                    print("running", design, scene, platform, file=sys.stderr, flush=True)
                    subprocess.run([args.gisim, "run", path], check=True, capture_output=True, text=True)
                    rows.extend(rows_of(output, design, scene, platform))
    finally:
        shutil.rmtree(work)
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "designs.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        w.writerows(rows)
    print("wrote", os.path.join(args.out, "designs.csv"), len(rows), "rows", file=sys.stderr)


if __name__ == "__main__":
    main()
