#!/usr/bin/env python3
"""Speed against accuracy: runs the shipped analytic scenes over photon counts, slave counts, wire
formats and density rules, and writes results/accuracy/speed_vs_accuracy.csv and its charts.

usage: /usr/bin/python3 tools/speed_vs_accuracy.py [GISIM] [--quick]
  GISIM    the gisim binary (default build-nocuda/sim/gisim, else build/sim/gisim)
  --quick  photons up to 1e5 only (1e6 points take seconds of wall time each)
  --caustic-only  only the caustic focus study (caustic_focus.csv and .png)

Every sim_ms_per_frame is on the simulated clock (the scenario's platform and devices); wall_s is
the wall-clock time of the run, which depends on this machine and its load. rms_rel_error is the
last frame's photon map against the scene's closed form at the scenario's points.
Also: the simulator's own trade-off, its wall time against its frame-time prediction error for each
traffic model (worst case against the physical cycle, taken as the truth), in traffic_models.csv.
"""
import csv
import json
import os
import subprocess
import sys
import tempfile
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = os.path.normpath(os.path.join(os.path.dirname(__file__), ".."))
SCENES = ["analytic_point_plane", "analytic_area_light", "analytic_sphere_furnace", "analytic_mirror_ceiling",
          "analytic_glass_slab", "analytic_caustic"]
RULES = {"fixed_k(50)": {"rule": "fixed_k", "k": 50},
         "growing_k(20@1000^0.5)": {"rule": "growing_k", "k": 20, "reference_photons": 1000, "exponent": 0.5}}
COLUMNS = ["scene", "photons", "slaves", "wire_format", "density_rule", "sim_ms_per_frame", "rms_rel_error", "bias",
           "mean_knn_radius", "rounds", "wall_s"]


def run(gisim, scenario, out):
    t0 = time.time()
    subprocess.run([gisim, "run", scenario, "--output", out], check=True, stdout=subprocess.DEVNULL)
    return time.time() - t0


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def variant(name, work, photons, slaves, **changes):
    with open(os.path.join(ROOT, "scenarios", name + ".json")) as f:
        s = json.load(f)
    base = os.path.join(ROOT, "scenarios")
    s["platform"] = os.path.join(base, s["platform"])
    s["scene"] = os.path.join(base, s["scene"])
    s["devices"] = {k: os.path.join(base, v) for k, v in s["devices"].items()}
    s["sweep"] = {"machines": slaves, "photons": photons}
    s.pop("outputs", None)
    for key, value in changes.items():
        if key == "traffic":
            s["cycle"] = {"traffic": value, "bounce_limit": s["cycle"]["bounce_limit"], "frames": 1}
            for k in ("scene", "devices", "accuracy"):
                s.pop(k)
        elif key == "wire_format":
            s["cycle"]["wire_format"] = value
        elif key == "density":
            s["accuracy"]["density"] = value
    s["name"] = "sva"
    path = os.path.join(work, f"{name}_{len(os.listdir(work))}.json")
    with open(path, "w") as f:
        json.dump(s, f)
    return path


def pareto(points):
    """Indices of the points no other point beats on both time and error."""
    best, front = float("inf"), []
    for i in sorted(range(len(points)), key=lambda i: (points[i][0], points[i][1])):
        if points[i][1] < best:
            best = points[i][1]
            front.append(i)
    return front


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    quick = "--quick" in sys.argv
    gisim = args[0] if args else next(p for p in (os.path.join(ROOT, "build-nocuda/sim/gisim"),
                                                   os.path.join(ROOT, "build/sim/gisim")) if os.path.exists(p))
    dest = os.path.join(ROOT, "results", "accuracy")
    os.makedirs(dest, exist_ok=True)
    photons = [1000, 10000, 100000] + ([] if quick else [1000000])
    if "--caustic-only" in sys.argv:  # the focus study alone (a minute)
        caustic_focus(gisim, photons, dest)
        return
    slaves = [1, 4]
    rows, models = [], []
    with tempfile.TemporaryDirectory() as work:
        for scene in SCENES:
            for wire in ("float", "compact"):
                for label, rule in RULES.items():
                    sc = variant(scene, work, photons, slaves, wire_format=wire, density=rule)
                    out = os.path.join(work, "out_" + os.path.basename(sc))
                    wall = run(gisim, sc, out)
                    for c in read_csv(os.path.join(out, "cells.csv")):
                        rows.append({"scene": scene.replace("analytic_", ""), "photons": c["photons"],
                                     "slaves": c["machines"], "wire_format": wire, "density_rule": label,
                                     "sim_ms_per_frame": c["mean_frame_ms"], "rms_rel_error": c["rms_rel_error"],
                                     "bias": c["bias"], "mean_knn_radius": c["mean_knn_radius"],
                                     "rounds": c["rounds"], "wall_s": f"{wall:.2f}"})
            # the simulator's own trade-off: the worst-case traffic model against the physical cycle
            cells = {}
            for traffic in ("physical", "worst_case"):
                sc = variant(scene, work, photons, slaves, **({"traffic": "worst_case"} if traffic == "worst_case" else {}))
                out = os.path.join(work, "out_" + os.path.basename(sc))
                run(gisim, sc, out)
                walls = {(w["machines"], w["photons"]): w["wall_total_s"] for w in read_csv(os.path.join(out, "cells_wall.csv"))}
                cells[traffic] = {(c["machines"], c["photons"]): (float(c["mean_frame_ms"]), float(walls[(c["machines"], c["photons"])]))
                                  for c in read_csv(os.path.join(out, "cells.csv"))}
            for key, (ms, wall) in cells["physical"].items():
                for traffic in ("physical", "worst_case"):
                    tms, twall = cells[traffic][key]
                    models.append({"scene": scene.replace("analytic_", ""), "slaves": key[0], "photons": key[1],
                                   "traffic": traffic, "sim_ms_per_frame": tms,
                                   "frame_time_rel_error": f"{tms / ms - 1:.4f}", "wall_s": f"{twall:.3f}"})
    with open(os.path.join(dest, "speed_vs_accuracy.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, COLUMNS)
        w.writeheader()
        w.writerows(rows)
    with open(os.path.join(dest, "traffic_models.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, list(models[0].keys()))
        w.writeheader()
        w.writerows(models)
    caustic_focus(gisim, photons, dest)
    chart(rows, os.path.join(dest, "speed_vs_accuracy.png"))
    chart_models(models, os.path.join(dest, "traffic_models.png"))
    print(f"wrote {dest}/speed_vs_accuracy.csv ({len(rows)} points), traffic_models.csv and their charts")


def caustic_focus(gisim, photons, dest):
    """The caustic's focus has no closed form: the estimate there under each rule, against N."""
    with tempfile.TemporaryDirectory() as work:
        sc = variant("analytic_caustic", work, photons, [1])
        with open(sc) as f:
            s = json.load(f)
        s["outputs"] = {"photon_maps": True}
        with open(sc, "w") as f:
            json.dump(s, f)
        out = os.path.join(work, "out")
        run(gisim, sc, out)
        points = os.path.join(work, "focus.csv")
        with open(points, "w") as f:
            f.write("x,y,z,nx,ny,nz\n0,0,0,0,1,0\n")
        rows = []
        for i, n in enumerate(photons):
            m = os.path.join(out, "photon_maps", f"cell{i}.hits")
            for label, opt in (("fixed_k(50)", ["--k", "50"]),
                               ("growing_k(20@1000^0.5)", ["--k", str(max(3, round(20 * (n / 1000) ** 0.5)))]),
                               ("fixed_radius(0.01)", ["--radius", "0.01"]),
                               ("shrinking_radius(0.02@1000^0.667)",
                                ["--radius", f"{0.02 * (n / 1000) ** (-(1 - 2 / 3) / 2):.6g}"])):
                q = subprocess.run([gisim, "query", m, "--points", points] + opt, check=True, capture_output=True,
                                   text=True).stdout.splitlines()
                e = dict(zip(q[0].split(","), q[1].split(",")))
                rows.append({"photons": n, "density_rule": label, "irradiance_at_focus_W_m2": e["irradiance_r"],
                             "radius_m": e["radius"], "found": e["found"]})
    with open(os.path.join(dest, "caustic_focus.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    fig, ax = plt.subplots(figsize=(7, 5))
    for label in {r["density_rule"] for r in rows}:
        pts = [r for r in rows if r["density_rule"] == label]
        ax.plot([r["photons"] for r in pts], [float(r["irradiance_at_focus_W_m2"]) for r in pts], "o-", label=label)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("photons per frame")
    ax.set_ylabel("irradiance estimate at the focus, W/m^2")
    ax.set_title("Caustic focus (glass ball, spot light): no closed form")
    ax.legend()
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(dest, "caustic_focus.png"), dpi=110)


def chart(rows, path):
    scenes = sorted({r["scene"] for r in rows if r["rms_rel_error"] not in ("", "0")})
    fig, axes = plt.subplots(2, 3, figsize=(15, 9))
    markers = {"float": "o", "compact": "s"}
    colours = {label: c for label, c in zip(RULES, ("tab:blue", "tab:orange"))}
    for ax, scene in zip(axes.flat, scenes):
        pts = [r for r in rows if r["scene"] == scene]
        xy = [(float(r["sim_ms_per_frame"]), float(r["rms_rel_error"])) for r in pts]
        for r, (x, y) in zip(pts, xy):
            ax.scatter(x, y, marker=markers[r["wire_format"]], color=colours[r["density_rule"]],
                       s=12 + 10 * int(r["slaves"]), alpha=0.7)
        front = sorted((xy[i] for i in pareto(xy)))
        ax.plot([p[0] for p in front], [p[1] for p in front], "k--", lw=1, label="Pareto front")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(scene)
        ax.set_xlabel("frame time, ms (simulated clock)")
        ax.set_ylabel("photon-map RMS relative error")
        ax.grid(True, which="both", alpha=0.3)
    for ax in list(axes.flat)[len(scenes):]:
        ax.axis("off")
    handles = [plt.Line2D([], [], marker=m, ls="", color="grey", label=w) for w, m in markers.items()]
    handles += [plt.Line2D([], [], marker="o", ls="", color=c, label=l) for l, c in colours.items()]
    handles += [plt.Line2D([], [], ls="--", color="k", label="Pareto front"),
                plt.Line2D([], [], marker="o", ls="", color="grey", markersize=9, label="larger: 4 slaves")]
    fig.legend(handles=handles, loc="lower right")
    fig.suptitle("Speed against accuracy: photons 1e3-1e6, 1 and 4 slaves, float and compact wire formats")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def chart_models(models, path):
    fig, ax = plt.subplots(figsize=(7, 5))
    for traffic, colour in (("physical", "tab:green"), ("worst_case", "tab:red")):
        pts = [m for m in models if m["traffic"] == traffic]
        ax.scatter([float(m["wall_s"]) for m in pts], [abs(float(m["frame_time_rel_error"])) + 1e-4 for m in pts],
                   color=colour, label=traffic, alpha=0.7)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("simulator wall time per cell, s (wall clock)")
    ax.set_ylabel("|frame-time error| against the physical cycle (+1e-4)")
    ax.set_title("The simulator's trade-off: traffic model cost against its frame-time error")
    ax.legend()
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    main()
