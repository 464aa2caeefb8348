#!/usr/bin/env python3
"""Speed against accuracy: runs the shipped analytic scenes over photon counts, slave counts, wire
formats and density rules, and writes results/accuracy/speed_vs_accuracy.csv and its charts.

usage: tools/speed_vs_accuracy.py [--gisim PATH] [--out DIR] [--quick]
                                  [--caustic-only | --models-only | --skip-models]

gisim: --gisim, else $GISIM, else the gisim installed beside this tool, else the source tree's
build/sim/gisim. The scenes: scenarios/ beside the tools (the source tree's, or an install's
share/gisim). Needs matplotlib (Debian: python3-matplotlib; /usr/bin/python3 has it there).

Every sim_ms_per_frame is on the simulated clock (the scenario's platform and devices); wall_s is
the wall-clock time of the run, which depends on this machine and its load. rms_rel_error is the
last frame's photon map against the scene's closed form at the scenario's points, or, on the Cornell
scenes (no closed form), against a reference map of REFERENCE_PHOTONS photons (accuracy.reference
{"photons": N}) at points on the back wall.
Also: the simulator's own trade-off, its wall time against its frame-time prediction error for each
traffic model (the worst case and the sampled model at two fractions, against the physical cycle taken
as the truth), in traffic_models.csv: with the blocking master on the analytic and the Cornell scenes
over MODEL_PHOTONS x MODEL_SLAVES (a smaller grid than the accuracy study's, to keep the regeneration
short), and with every design that runs the sampled model (DESIGNS) on every shipped physical scene
(DESIGN_SCENES) at DESIGN_PHOTONS x DESIGN_SLAVES, the sampled model at fraction 0.1.
"""
import csv
import json
import os
import subprocess
import tempfile
import time

from gisim_tools import cli, locate

cli.require("matplotlib")
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from gisim_tools import plots  # noqa: E402

ROOT = locate.DATA_ROOT  # scenarios/: the source tree's, or an install's share/gisim
SCENES = ["analytic_point_plane", "analytic_area_light", "analytic_sphere_furnace", "analytic_mirror_ceiling",
          "analytic_glass_slab", "analytic_caustic"]
# Scenes without a closed form, measured against a reference map: scenario, points on the back wall.
CORNELL = {"physical_cornell_vm": "cornell_box", "physical_cornell_spheres_vm": "cornell_mirror_glass"}
BACK_WALL = {"corner": [60, 60, 559.2], "edge_u": [430, 0, 0], "edge_v": [0, 430, 0], "count": [6, 6],
             "normal": [0, 0, -1]}
REFERENCE_PHOTONS = 2000000
CORNELL_PHOTONS = [1000, 10000, 100000]  # 20x below the reference map (1e6-photon cells would need a far bigger one)
MODEL_PHOTONS = [10000, 100000, 1000000]
MODEL_SLAVES = [1, 8]
SAMPLE_FRACTIONS = [0.1, 0.01]
# The designs that run the sampled model, as cycle keys, and the shipped physical scenes (one scenario each).
DESIGNS = {"master_blocking": {"distribution": "master", "variant": "blocking"},
           "master_async": {"distribution": "master", "variant": "async"},
           "peer_to_peer": {"distribution": "peer_to_peer"},
           "replicated": {"distribution": "replicated"},
           "image_space": {"distribution": "image_space"}}
DESIGN_SCENES = {"physical_cornell_gigabit": "cornell_box", "physical_cornell_spheres_gigabit": "cornell_mirror_glass",
                 "physical_specular_room_gigabit": "specular_spheres_room",
                 "physical_big_scene_gigabit": "big_sphere_room"}
DESIGN_PHOTONS = [1000000]
DESIGN_SLAVES = [8]
RULES = {"fixed_k(50)": {"rule": "fixed_k", "k": 50},
         "growing_k(20@1000^0.5)": {"rule": "growing_k", "k": 20, "reference_photons": 1000, "exponent": 0.5}}
COLUMNS = ["scene", "photons", "slaves", "wire_format", "density_rule", "sim_ms_per_frame", "rms_rel_error", "bias",
           "mean_knn_radius", "rounds", "wall_s"]


def gisim_output(command):
    """stdout of a gisim command, or the tool ends (exit 1: the run failed) with gisim's last words."""
    done = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if done.returncode != 0:
        said = done.stderr.strip().splitlines()
        cli.fail(f"{' '.join(command)}: exit status {done.returncode}" + (f": {said[-1]}" if said else ""),
                 cli.EXIT_FAILED)
    return done.stdout


def run(gisim, scenario, out):
    t0 = time.time()
    gisim_output([gisim, "run", scenario, "--output", out])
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
    s["cycle"]["frames"] = 1
    s.pop("outputs", None)
    for key, value in changes.items():
        if key == "design":  # its cycle keys in place of the scenario's design; no memory limit (sampled has none)
            for k in ("distribution", "variant"):
                s["cycle"].pop(k, None)
            s["cycle"].update(value)
            s.pop("memory_limit_per_rank_MiB", None)
        if key == "traffic" and value == "worst_case":
            s["cycle"] = {"traffic": value, "bounce_limit": s["cycle"]["bounce_limit"], "frames": 1}
            for k in ("scene", "devices", "accuracy"):
                s.pop(k, None)
        elif key == "traffic":  # physical or sampled, without the accuracy measurement
            s["cycle"]["traffic"] = value
            s.pop("accuracy", None)
        elif key == "sample_fraction":
            s["cycle"]["sample_fraction"] = value
        elif key == "accuracy":
            s["accuracy"] = value
        elif key == "wire_format":
            s["cycle"]["wire_format"] = value
        elif key == "density":
            s["accuracy"]["density"] = value

    s["name"] = "sva"
    path = os.path.join(work, f"{name}_{len(os.listdir(work))}.json")
    with open(path, "w") as f:
        json.dump(s, f)
    return path


def arguments():
    ap = cli.parser(__doc__)
    ap.add_argument("--gisim", metavar="PATH", help="the gisim binary to run (default: $GISIM, else the one "
                    "installed beside this tool, else the source tree's build/sim/gisim)")
    ap.add_argument("--out", default=os.path.join("results", "accuracy"), metavar="DIR",
                    help="folder for the CSVs and charts (default results/accuracy under the current folder)")
    ap.add_argument("--quick", action="store_true",
                    help="photons up to 1e5 only (1e6 points take seconds of wall time each)")
    only = ap.add_mutually_exclusive_group()
    only.add_argument("--caustic-only", action="store_true",
                      help="only the caustic focus study (caustic_focus.csv and .png; about a minute)")
    only.add_argument("--models-only", action="store_true",
                      help="only the traffic-model study (traffic_models.csv and .png)")
    only.add_argument("--skip-models", action="store_true", help="all but the traffic-model study")
    return ap.parse_args()


def main():
    args = arguments()
    gisim = locate.find_gisim(args.gisim)
    dest = args.out
    if os.path.exists(dest) and not os.path.isdir(dest):
        cli.fail(f"--out {dest}: exists and is not a folder")
    os.makedirs(dest, exist_ok=True)
    photons = [1000, 10000, 100000] + ([] if args.quick else [1000000])
    if args.caustic_only:
        caustic_focus(gisim, photons, dest)
        return
    slaves = [1, 4]
    rows = []
    with tempfile.TemporaryDirectory() as work:
        if not args.models_only:
            for scene in SCENES + list(CORNELL):
                # the Cornell scenes' runs share one output folder, so the reference map is traced once
                keep = os.path.join(work, "keep_" + scene)
                for wire in ("float", "compact"):
                    for label, rule in RULES.items():
                        changes = {"wire_format": wire}
                        if scene in CORNELL:
                            changes["accuracy"] = {"reference": {"photons": REFERENCE_PHOTONS}, "points": BACK_WALL}
                        changes["density"] = rule
                        sc = variant(scene, work, CORNELL_PHOTONS if scene in CORNELL else photons, slaves, **changes)
                        out = keep if scene in CORNELL else os.path.join(work, "out_" + os.path.basename(sc))
                        wall = run(gisim, sc, out)
                        for c in read_csv(os.path.join(out, "cells.csv")):
                            rows.append({"scene": scene_name(scene), "photons": c["photons"],
                                         "slaves": c["machines"], "wire_format": wire, "density_rule": label,
                                         "sim_ms_per_frame": c["mean_frame_ms"], "rms_rel_error": c["rms_rel_error"],
                                         "bias": c["bias"], "mean_knn_radius": c["mean_knn_radius"],
                                         "rounds": c["rounds"], "wall_s": f"{wall:.2f}"})
        models = [] if args.skip_models else traffic_models(gisim, work)
    if models:
        with open(os.path.join(dest, "traffic_models.csv"), "w", newline="") as f:
            w = csv.DictWriter(f, list(models[0].keys()))
            w.writeheader()
            w.writerows(models)
        chart_models(models, os.path.join(dest, "traffic_models.png"))
    if not rows:
        print(f"wrote {dest}/traffic_models.csv and its chart")
        return
    with open(os.path.join(dest, "speed_vs_accuracy.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, COLUMNS)
        w.writeheader()
        w.writerows(rows)
    caustic_focus(gisim, photons, dest)
    chart(rows, os.path.join(dest, "speed_vs_accuracy.png"))
    print(f"wrote {dest}/speed_vs_accuracy.csv ({len(rows)} points), traffic_models.csv and their charts")


def platform_of(scenario):
    """The platform file's name (without .json) the shipped scenario runs on."""
    with open(os.path.join(ROOT, "scenarios", scenario + ".json")) as f:
        return os.path.splitext(os.path.basename(json.load(f)["platform"]))[0]


def scene_name(scenario):
    return CORNELL.get(scenario, scenario.replace("analytic_", ""))


def traffic_models(gisim, work):
    """The simulator's own trade-off: each traffic model's frame time against the physical cycle's, with
    the blocking master on the analytic and Cornell scenes, then with every design on the physical scenes."""
    models = []
    kinds = ["physical", "worst_case"] + [f"sampled({f})" for f in SAMPLE_FRACTIONS]
    for scene in SCENES + list(CORNELL):
        models += compare_traffic(gisim, work, scene, scene_name(scene), "master_blocking", kinds, MODEL_PHOTONS,
                                  MODEL_SLAVES)
    for scene, name in DESIGN_SCENES.items():
        for design, keys in DESIGNS.items():
            models += compare_traffic(gisim, work, scene, name, design, ["physical", "sampled(0.1)"], DESIGN_PHOTONS,
                                      DESIGN_SLAVES, design_keys=keys)
    return models


def compare_traffic(gisim, work, scene, name, design, kinds, photons, slaves, design_keys=None):
    """Rows of one scene and design: each of `kinds` against the physical cycle, cell by cell."""
    models = []
    cells = {}
    for kind in kinds:
        if kind.startswith("sampled"):
            changes = {"traffic": "sampled", "sample_fraction": float(kind[len("sampled("):-1])}
        else:
            changes = {"traffic": kind}
        if design_keys:
            changes["design"] = design_keys
        sc = variant(scene, work, photons, slaves, **changes)
        out = os.path.join(work, "out_" + os.path.basename(sc))
        run(gisim, sc, out)
        walls = {(w["machines"], w["photons"]): float(w["wall_total_s"])
                 for w in read_csv(os.path.join(out, "cells_wall.csv"))}
        cells[kind] = {(c["machines"], c["photons"]): (float(c["mean_frame_ms"]), walls[(c["machines"], c["photons"])])
                       for c in read_csv(os.path.join(out, "cells.csv"))}
    for key, (ms, _) in cells["physical"].items():
        for kind in kinds:
            tms, twall = cells[kind][key]
            models.append({"scene": name, "platform": platform_of(scene), "design": design, "slaves": key[0],
                           "photons": key[1], "traffic": kind,
                           "sim_ms_per_frame": tms, "frame_time_rel_error": f"{tms / ms - 1:.4f}",
                           "wall_s": f"{twall:.3f}"})
    return models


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
                q = gisim_output([gisim, "query", m, "--points", points] + opt).splitlines()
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
    titles = {scene: f"{scene} (against a {REFERENCE_PHOTONS:.0e}-photon reference map)" for scene in CORNELL.values()}
    plots.speed_vs_accuracy(rows, path, "Speed against accuracy: photons 1e3-1e6 (Cornell scenes 1e3-1e5), 1 and 4 "
                            "slaves, float and compact wire formats (analytic scenes against their closed forms, "
                            "Cornell scenes against a reference map)", titles)


def chart_models(models, path):
    plots.traffic_models(models, path)


if __name__ == "__main__":
    main()
