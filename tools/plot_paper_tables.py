#!/usr/bin/env python3
"""Plots the paper-vs-simulation comparison of one `gisim run` of a Table 5/6 sweep.

usage: tools/plot_paper_tables.py RUN_DIR PAPER_DIR OUT_DIR [TITLE]

RUN_DIR holds gisim's table5_fps.csv, table6_ms.csv and their *_error.csv; PAPER_DIR the paper's
table5_fps.csv and table6_ms.csv. Writes graph1_fps.png (like the paper's Graph 1), graph2_ms.png
(Graph 2) and error_heatmap.png. Every axis names its clock: the paper measured wall time on its
virtual machines; gisim's figures are on the simulated clock. Needs matplotlib (Debian:
python3-matplotlib). A table missing or not of the layout photons,machines_1,... exits 2, naming it.
"""
import os

from gisim_tools import cli
from gisim_tools.tables import read as load

cli.require("matplotlib")
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def line_plot(paper, sim, ylabel, title, out):
    """One panel per machine count, so each paper curve sits beside its own simulated curve."""
    photons, machines, pv = paper
    _, _, sv = sim
    columns = 4
    rows = (len(machines) + columns - 1) // columns
    fig, axes = plt.subplots(rows, columns, figsize=(13, 3.2 * rows + 1), sharex=True, sharey=True,
                             layout="constrained", squeeze=False)
    for j, m in enumerate(machines):
        ax = axes[j // columns][j % columns]
        ax.plot(photons, [r[j] for r in pv], "--", color="tab:grey", marker=".", label="paper (wall clock on VMs)")
        ax.plot(photons, [r[j] for r in sv], "-", color="tab:blue", label="gisim (simulated clock)")
        ax.set_title(f"{m} slave machine{'s' if m > 1 else ''}", fontsize=10)
        ax.grid(alpha=0.3)
    for ax in axes.flat[len(machines):]:
        ax.set_visible(False)
    for ax in axes[-1]:
        ax.set_xlabel("photons emitted per frame")
    for row in axes:
        row[0].set_ylabel(ylabel)
    axes[0][0].legend(fontsize=8)  # the same two styles in every panel
    fig.suptitle(title)
    fig.savefig(out, dpi=110)
    plt.close(fig)


def heat_map(err5, err6, out, title):
    # Constrained layout keeps the second panel's tick labels clear of the first panel and the colour bar.
    fig, axes = plt.subplots(1, 2, figsize=(12, 6.5), sharey=True, layout="constrained")
    for ax, (photons, machines, values), name in zip(axes, (err5, err6), ("Table 5 (FPS)", "Table 6 (ms per frame)")):
        pct = [[100 * v for v in row] for row in values]
        im = ax.imshow(pct, cmap="RdBu_r", vmin=-50, vmax=50, aspect="auto")
        ax.set_xticks(range(len(machines)), [str(m) for m in machines])
        ax.set_yticks(range(len(photons)), [str(p) for p in photons])
        ax.set_xlabel("slave machines")
        ax.set_title(name)
        for i, row in enumerate(pct):
            for j, v in enumerate(row):
                ax.text(j, i, f"{v:+.0f}", ha="center", va="center", fontsize=6,
                        color="white" if abs(v) > 30 else "black")
    axes[0].set_ylabel("photons emitted per frame")
    fig.colorbar(im, ax=axes, label="relative error of gisim vs paper, % (clipped at ±50)")
    fig.suptitle(title + ": (simulated − paper) / paper per cell")
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main():
    ap = cli.parser(__doc__)
    ap.add_argument("run_dir", metavar="RUN_DIR", help="a `gisim run` of a Table 5/6 sweep (its table*.csv)")
    ap.add_argument("paper_dir", metavar="PAPER_DIR", help="the paper's tables (scenarios/paper)")
    ap.add_argument("out_dir", metavar="OUT_DIR", help="where the three PNGs go (made if missing)")
    ap.add_argument("title", metavar="TITLE", nargs="?", default="gisim vs paper",
                    help="the platform's name in the titles (default: gisim vs paper)")
    args = ap.parse_args()
    run_dir, paper_dir, out_dir, title = args.run_dir, args.paper_dir, args.out_dir, args.title
    # Every table read before anything is made, so a refused call writes nothing.
    paper5, sim5 = load(f"{paper_dir}/table5_fps.csv"), load(f"{run_dir}/table5_fps.csv")
    paper6, sim6 = load(f"{paper_dir}/table6_ms.csv"), load(f"{run_dir}/table6_ms.csv")
    err5 = load(f"{run_dir}/table5_fps_error.csv", positive=False)
    err6 = load(f"{run_dir}/table6_ms_error.csv", positive=False)
    os.makedirs(out_dir, exist_ok=True)
    line_plot(paper5, sim5, "frames per second", f"Graph 1: frame rate, bounce depth 3 — {title}", f"{out_dir}/graph1_fps.png")
    line_plot(paper6, sim6, "mean time per frame, ms", f"Graph 2: time per frame, bounce depth 3 — {title}",
              f"{out_dir}/graph2_ms.png")
    heat_map(err5, err6, f"{out_dir}/error_heatmap.png", title)

if __name__ == "__main__":
    main()
