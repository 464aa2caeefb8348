#!/usr/bin/env python3
"""Predicted (simulated ms per frame) against measured (wall ms per frame, median of repeats,
bars: spread) from results/fidelity/prediction_vs_real.csv; writes the PNG beside it.

usage: tools/plot_fidelity.py CSV [--out PNG]

CSV is tools/fidelity_check.py's table (setting, cycle, slaves, predicted_ms, measured_ms,
spread_ms; model, bucket_bytes and ucx_protocol optional). One series per setting, testbed bucket,
UCX protocol, model, cycle and slave count; each setting's most complete network model is filled
(network_token_bucket where the calibration found a shaper, else network_trains) and the others
hollow. Needs matplotlib (Debian: python3-matplotlib).
"""
import csv
import os

from gisim_tools import cli

cli.require("matplotlib")
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

NEEDED = ("setting", "cycle", "slaves", "predicted_ms", "measured_ms", "spread_ms")


def key(r):  # rows written before the oversubscription model have no `model` column, nor bucket and protocol
    return (r["setting"], r.get("bucket_bytes") or "", r.get("ucx_protocol") or "eager", r.get("model") or "network",
            r["cycle"], r["slaves"])


def setting_label(setting, bucket, protocol):
    return setting + (f" (bucket {int(bucket):,} B, {protocol})" if bucket else f" ({protocol})")


def read_rows(path):
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        cli.fail(f"{path}: cannot read ({e.strerror})")
    missing = [c for c in NEEDED if not rows or c not in rows[0]]
    if missing:
        cli.fail(f"{path}: no rows, or no column(s) {', '.join(missing)} (the columns of fidelity_check.py's CSV)")
    try:
        for r in rows:
            for c in ("predicted_ms", "measured_ms", "spread_ms"):
                float(r[c])
            int(r["slaves"])
    except (TypeError, ValueError):
        cli.fail(f"{path}: a row whose slaves, predicted_ms, measured_ms or spread_ms is not a number: {r}")
    return rows


def main():
    ap = cli.parser(__doc__)
    ap.add_argument("csv", metavar="CSV", help="prediction_vs_real.csv of tools/fidelity_check.py")
    ap.add_argument("--out", metavar="PNG", help="the plot (default: CSV with .png for .csv)")
    args = ap.parse_args()
    path = args.csv
    out = args.out or os.path.splitext(path)[0] + ".png"
    cli.output_apart_from_inputs(out, [path], "--out")
    rows = read_rows(path)
    fig, ax = plt.subplots(figsize=(15, 7.5))
    markers = {"worst_case": "o", "physical": "s"}
    tick_markers = {"worst_case": "D", "physical": "^"}  # the tick model's rows, told apart from the poll slice's
    series = sorted({key(r) for r in rows})
    # One colour per series (tab20 alone repeats after twenty; there are up to 26 series here).
    colours = plt.get_cmap("tab20").colors + plt.get_cmap("tab20b").colors
    with_trains = {k[:3] for k in series if k[3] == "network_trains"}
    with_bucket = {k[:3] for k in series if k[3] == "network_token_bucket"}
    for i, k in enumerate(series):
        setting, bucket, protocol, model, cycle, slaves = k
        g = [r for r in rows if key(r) == k]
        x = [float(r["measured_ms"]) for r in g]
        y = [float(r["predicted_ms"]) for r in g]
        err = [float(r["spread_ms"]) / 2 for r in g]
        hollow = (model == "network" and (int(slaves) > 1 or k[:3] in with_trains | with_bucket)) or (
            model == "network_trains" and k[:3] in with_bucket)
        ax.errorbar(x, y, xerr=err, fmt=(tick_markers if model == "scheduler_ticks" else markers).get(cycle, "v"), ms=5,
                    capsize=2, mfc="none" if hollow else None, color=colours[i % len(colours)],
                    label=f"{setting_label(setting, bucket, protocol)}, {cycle}, {slaves} slave(s), {model} model")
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
    ax.set_title("gisim predictions vs real runs (ping-pong platform alone, with measured trains, with a "
                 "measured token bucket, oversubscription models)", fontsize=8)
    ax.legend(fontsize=4.5, loc="center left", bbox_to_anchor=(1.01, 0.5), ncol=1 if len(series) <= 40 else 2)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(out)


if __name__ == "__main__":
    main()
