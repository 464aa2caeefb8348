#!/usr/bin/env python3
"""Predicted (simulated ms per frame) against measured (wall ms per frame, median of repeats,
bars: spread) from results/fidelity/prediction_vs_real.csv; writes the PNG beside it.
usage: tools/plot_fidelity.py CSV"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

path = sys.argv[1]
rows = list(csv.DictReader(open(path)))
fig, ax = plt.subplots(figsize=(11, 6.5))
markers = {"worst_case": "o", "physical": "s"}
tick_markers = {"worst_case": "D", "physical": "^"}  # the tick model's rows, told apart from the poll slice's
def key(r):  # rows written before the oversubscription model have no `model` column
    return r["setting"], r.get("model") or "network", r["cycle"], r["slaves"]


series = sorted({key(r) for r in rows})
# One colour per series (tab20 alone repeats after twenty; there are up to 26 series here).
colours = plt.get_cmap("tab20").colors + plt.get_cmap("tab20b").colors
for i, (setting, model, cycle, slaves) in enumerate(series):
    g = [r for r in rows if key(r) == (setting, model, cycle, slaves)]
    x = [float(r["measured_ms"]) for r in g]
    y = [float(r["predicted_ms"]) for r in g]
    err = [float(r["spread_ms"]) / 2 for r in g]
    ax.errorbar(x, y, xerr=err, fmt=(tick_markers if model == "scheduler_ticks" else markers).get(cycle, "v"), ms=5, capsize=2, mfc="none" if model == "network" and int(slaves) > 1 else None,
                color=colours[i % len(colours)],
                label=f"{setting}, {cycle}, {slaves} slave(s), {model} model")
values = [float(r[k]) for r in rows for k in ("measured_ms", "predicted_ms")]
lo, hi = min(values) / 1.5, max(values) * 1.5
line = [lo, hi]
ax.plot(line, line, "k-", lw=0.8, label="prediction = measurement")
for f, style in ((1.10, ":"), (1.25, "--")):
    ax.plot(line, [v * f for v in line], "k" + style, lw=0.6)
    ax.plot(line, [v / f for v in line], "k" + style, lw=0.6, label=f"±{round(100 * (f - 1))}%")
ax.set_xscale("log")
ax.set_yscale("log")
ax.set_xlim(lo, hi)
ax.set_ylim(lo, hi)
ax.set_xlabel("measured frame time, ms (wall clock, MPICH; bars: spread over repeats)")
ax.set_ylabel("predicted frame time, ms (simulated clock, SMPI)")
ax.set_title("gisim predictions (ping-pong calibration; oversubscription models) vs real runs", fontsize=9)
ax.legend(fontsize=6, loc="center left", bbox_to_anchor=(1.01, 0.5))
fig.tight_layout()
out = os.path.splitext(path)[0] + ".png"
fig.savefig(out, dpi=120)
print(out)
