#!/usr/bin/env python3
"""Plots of the physical frame cycle next to the paper's worst-case assumption.

usage: tools/plot_physical.py RESULTS_DIR [--worst-case CSV] [--out DIR]
RESULTS_DIR holds the copied runs (results/physical/<run>/{table5_fps.csv,physical_cells.csv});
--worst-case the worst case's table5_fps.csv (default: RESULTS_DIR/../paper_reproduction/
paper_vm_sweep/table5_fps.csv, where the source tree keeps it). Writes, in --out (default RESULTS_DIR):
  fps_physical_vs_worst_case.png  FPS against photons, each scene and device, beside the worst case
  time_breakdown.png              where the master's and the slaves' frame time goes (20,000 photons)
Every figure is on the simulated clock. Needs matplotlib (Debian: python3-matplotlib).
"""
import os

from gisim_tools import cli

cli.require("matplotlib")
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from gisim_tools import plots  # noqa: E402
from gisim_tools.tables import read as load  # noqa: E402

SCENES = [("physical_cornell_vm", "Cornell box"), ("physical_cornell_spheres_vm", "Cornell box, mirror + glass spheres"),
          ("physical_specular_room_vm", "room of mirror and glass spheres")]
DEVICES = [("", "GTX 680"), ("_h100", "H100 (estimated)")]


def slaves(m):
    return f"{m} slave" if m == 1 else f"{m} slaves"


def fps_plot(root, worst_case, out):
    worst = load(worst_case)
    fig, axes = plt.subplots(1, len(SCENES), figsize=(16, 5), sharey=True)
    for ax, (run, title) in zip(axes, SCENES):
        for column, style in ((0, "o"), (3, "s"), (7, "^")):
            m = worst[1][column]
            ax.plot(worst[0], [r[column] for r in worst[2]], ":", color="grey", marker=style, markersize=3,
                    label=f"worst case (paper's assumption), {slaves(m)}")
            for suffix, device in DEVICES:
                path = f"{root}/{run}{suffix}/table5_fps.csv"
                if not os.path.exists(path):
                    continue
                photons, machines, fps = load(path)
                ax.plot(photons, [r[column] for r in fps], "-" if suffix == "" else "--", marker=style, markersize=3,
                        label=f"physical, {device} slaves, {slaves(m)}")
        ax.set_yscale("log")
        ax.set_title(title + " (VM platform)")
        ax.set_xlabel("photons emitted per frame")
        ax.grid(alpha=0.3, which="both")
    axes[0].set_ylabel("frames per second (simulated clock)")
    # One legend for all panels, below them, at a readable size.
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=9)
    fig.suptitle("Physical traffic from real scenes against the paper's worst-case traffic")
    fig.tight_layout(rect=(0, 0.14, 1, 1))
    fig.savefig(f"{out}/fps_physical_vs_worst_case.png", dpi=110)
    plt.close(fig)


def breakdown_plot(root, out, run="physical_cornell_spheres_vm", photons=20000):
    path = f"{root}/{run}/physical_cells.csv"
    try:
        rows = plots.read_csv(path)
        rows = [r for r in rows if int(r["photons"]) == photons]
    except OSError as e:
        cli.fail(f"{path}: cannot read ({e.strerror})")
    except (KeyError, ValueError, TypeError):
        cli.fail(f"{path}: not a physical_cells.csv of gisim (no whole-number photons column)")
    if not rows:
        cli.fail(f"{path}: no cell of {photons} photons")
    plots.breakdown(rows, f"{out}/time_breakdown.png", run, photons)


def main():
    ap = cli.parser(__doc__)
    ap.add_argument("results_dir", metavar="RESULTS_DIR", help="the copied physical runs (results/physical)")
    ap.add_argument("--worst-case", metavar="CSV", help="the worst case's table5_fps.csv "
                    "(default RESULTS_DIR/../paper_reproduction/paper_vm_sweep/table5_fps.csv)")
    ap.add_argument("--out", metavar="DIR", help="where the two PNGs go (default RESULTS_DIR; made if missing)")
    args = ap.parse_args()
    root = cli.existing_dir(args.results_dir, "RESULTS_DIR")
    worst_case = args.worst_case or f"{root}/../paper_reproduction/paper_vm_sweep/table5_fps.csv"
    out = args.out or root
    load(worst_case)  # read before anything is made, so a refused call writes nothing
    os.makedirs(out, exist_ok=True)
    fps_plot(root, worst_case, out)
    breakdown_plot(root, out)


if __name__ == "__main__":
    main()
