"""gisim's plots, drawn from the CSVs gisim and its tools write, in one style: axis ticks on both
axes, a marker on every point, no two series alike (each has its own colour, line style and
marker), the legend outside the axes, and every cell that was refused or not run drawn as a marked
gap and named. Every axis says its clock (simulated or wall) and unit.

  scaling(rows, fits, png, title)     speedup and frame time against slaves, one line per photon count
  design_bars(rows, png, scene)       frames per simulated second per design and cell (designs.csv)
  breakdown(rows, png, title)         where the master's and the slaves' frame time goes (physical_cells.csv)
  speed_vs_accuracy(rows, png, ...)   frame time against photon-map error (speed_vs_accuracy.csv)
  traffic_models(rows, png)           traffic models' cost against their frame-time error (traffic_models.csv)
  cell_accuracy(rows, png)            a run's own cells: frame time against photon-map error (cells.csv)
  timeline(trace, png, title)         one traced frame, a lane per rank: compute, send, receive, idle and
                                      the messages between them (trace.json, gisim run --trace)
  advise_pareto(rows, png, title)     gisim advise's configurations: FPS against predicted error (advise.csv)

Callers import matplotlib through cli.require first; this module sets the Agg back end."""
import csv
import math
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.patches  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

LINE_STYLES = ["-", "--", "-.", ":"]
MARKERS = ["o", "s", "^", "D", "v", "P", "X", "<", ">", "*", "h"]
# Categorical colours (designs, traffic models): tab10 first, then tab20's lighter halves.
CATEGORICAL = list(plt.get_cmap("tab10").colors) + list(plt.get_cmap("tab20").colors[1::2])
DPI = 110
MIN_FIT_POINTS = 3  # as sim/frontend/analysis/scaling_analysis.hpp: kMinFitPoints


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def series_styles(n, ordered=True):
    """n styles, no two alike: an ordered quantity (photon counts) gets colours along viridis
    (distinct for any n), categories get tab10/tab20; line style and marker cycle with coprime periods
    (4 and 11), so colour, line style and marker together never repeat within 44 series."""
    if ordered:
        cmap = plt.get_cmap("viridis")
        colours = [cmap(0.92 * i / max(1, n - 1)) for i in range(n)]
    else:
        colours = [CATEGORICAL[i % len(CATEGORICAL)] for i in range(n)]
    return [{"color": colours[i], "linestyle": LINE_STYLES[i % len(LINE_STYLES)], "marker": MARKERS[i % len(MARKERS)]}
            for i in range(n)]


def legend_outside(fig, ax, handles=None, labels=None, title=None):
    """The legend to the right of the axes, never over the data; long legends in two columns."""
    if handles is None:
        handles, labels = ax.get_legend_handles_labels()
    ncol = 2 if len(handles) > 14 else 1
    return ax.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0, fontsize=8,
                     ncol=ncol, title=title, title_fontsize=8, frameon=False)


def log_ticks(ax, axis="both"):
    """Labelled ticks at 1, 2, 5 x 10^n on log axes (matplotlib alone may label only one decade)."""
    from matplotlib.ticker import FuncFormatter, LogLocator
    for which in ("x", "y"):
        if axis not in ("both", which):
            continue
        a = ax.xaxis if which == "x" else ax.yaxis
        a.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
        a.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        a.set_minor_formatter(plt.NullFormatter())


def number(text):
    try:
        v = float(text)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def fit_text(row, law):
    """A law's serial fraction as shown: the figure where the law applies (at least three points and a
    fraction in [0, 1]), else why not. Reads the `<law>_fit` column gisim writes; on a CSV of an older
    gisim without it, applies the same rule to the fitted figure."""
    verdict = row.get(f"{law}_fit")
    s = number(row.get(f"{law}_serial_fraction"))
    if verdict is None:
        points = int(row.get("points") or 0)
        if points < MIN_FIT_POINTS:
            verdict = f"too few points ({points} slave counts beyond the baseline; a fit needs {MIN_FIT_POINTS})"
        elif s is None or not 0.0 <= s <= 1.0:
            verdict = "the law does not apply (no serial fraction from 0 to 1 fits these speedups)"
        else:
            verdict = "fitted"
    if verdict == "fitted" and s is not None:
        return f"s = {s:.3g}"
    return verdict.split(" (")[0]


def scaling(scaling_rows, fit_rows, png, title):
    """Left: speedup against slaves (log-log) per photon count, with the ideal; right: mean frame time.
    Each photon count's legend entry carries its Amdahl and Gustafson serial fractions, or why none."""
    counts = sorted({int(r["photons"]) for r in scaling_rows})
    clock = scaling_rows[0]["clock"] if scaling_rows else "simulated"
    fits = {int(r["photons"]): r for r in fit_rows}
    styles = series_styles(len(counts))
    ncol = 2 if len(counts) > 6 else 1
    legend_rows = math.ceil((len(counts) + 1) / ncol)
    legend_in = 0.4 + 0.16 * legend_rows  # inches the legend below the axes takes
    fig, (sp, ft) = plt.subplots(1, 2, figsize=(15, 5.2 + legend_in))
    slaves_all = sorted({int(r["slaves"]) for r in scaling_rows})
    for n, style in zip(counts, styles):
        mine = sorted((r for r in scaling_rows if int(r["photons"]) == n), key=lambda r: int(r["slaves"]))
        x = [int(r["slaves"]) for r in mine]
        fit = fits.get(n)
        label = f"{n:,} photons"
        if fit:
            label += f" (Amdahl: {fit_text(fit, 'amdahl')}; Gustafson: {fit_text(fit, 'gustafson')})"
        sp.plot(x, [number(r["speedup"]) for r in mine], markersize=4, lw=1.2, label=label, **style)
        ft.plot(x, [number(r["mean_frame_ms"]) for r in mine], markersize=4, lw=1.2, label=label, **style)
    if slaves_all:
        base = int(scaling_rows[0]["baseline_slaves"])
        sp.plot(slaves_all, [s / base for s in slaves_all], color="black", lw=1, linestyle=(0, (1, 3)), marker="",
                label="ideal (linear) speedup")
    for ax in (sp, ft):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("slaves")
        ax.grid(True, which="both", alpha=0.3)
        log_ticks(ax)
        if slaves_all:
            ax.set_xticks(slaves_all if len(slaves_all) <= 14 else slaves_all[::2])
    base_note = f"against {scaling_rows[0]['baseline_slaves']} slave(s)" if scaling_rows else ""
    sp.set_ylabel(f"speedup {base_note} (mean frame times, {clock} clock)")
    ft.set_ylabel(f"mean time per frame, ms ({clock} clock)")
    sp.set_title("speedup", fontsize=10)
    ft.set_title("frame time", fontsize=10)
    handles, labels = sp.get_legend_handles_labels()
    fig.suptitle(title)
    fig.legend(handles, labels, loc="lower center", bbox_to_anchor=(0.5, 0.0), ncol=ncol, fontsize=7, frameon=False)
    fig.tight_layout(rect=(0, legend_in / (5.2 + legend_in), 1, 0.96))
    fig.savefig(png, dpi=DPI)
    plt.close(fig)


def design_scaling(rows, png, title):
    """Mean frame time (simulated ms, log) against slaves (log), a panel per (platform, photons) in the
    rows' order of platforms, a line per design; `rows` as tools/scale_designs.py writes them (cells
    not run carry no frame)."""
    ran = [r for r in rows if number(r.get("sim_ms_per_frame")) is not None]
    platforms = list(dict.fromkeys(r["platform"] for r in rows))  # in the rows' order
    panels = sorted({(r["platform"], int(r["photons"])) for r in rows}, key=lambda p: (platforms.index(p[0]), p[1]))
    designs = list(dict.fromkeys(r["design"] for r in rows))
    if not panels:
        return
    cols = len(platforms)
    nrows = math.ceil(len(panels) / cols)
    fig, axes = plt.subplots(nrows, cols, figsize=(max(9.0, 5.2 * cols), 3.8 * nrows + 0.8), squeeze=False)
    styles = dict(zip(designs, series_styles(len(designs), ordered=False)))
    for ax, (platform, photons) in zip(axes.flat, panels):
        for design in designs:
            mine = sorted((r for r in ran if r["design"] == design and r["platform"] == platform
                           and int(r["photons"]) == photons), key=lambda r: int(r["slaves"]))
            if mine:
                ax.plot([int(r["slaves"]) for r in mine], [number(r["sim_ms_per_frame"]) for r in mine], markersize=4,
                        lw=1.2, label=design, **styles[design])
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.grid(True, which="both", alpha=0.3)
        log_ticks(ax)
        ax.set_title(f"{platform}, {photons:,} photons", fontsize=9)
        slaves = sorted({int(r["slaves"]) for r in rows if r["platform"] == platform})
        ax.set_xticks(slaves)
        ax.set_xlabel("slaves")
        ax.set_ylabel("mean frame, ms (simulated clock)")
    for ax in list(axes.flat)[len(panels):]:
        ax.axis("off")
    handles, labels = [], []
    for ax in axes.flat:
        for h, l in zip(*ax.get_legend_handles_labels()):
            if l not in labels:
                handles.append(h)
                labels.append(l)
    fig.suptitle(title, fontsize=10)
    fig.legend(handles, labels, loc="lower center", ncol=min(len(labels), 6) or 1, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.08, 1, 0.94))
    fig.savefig(png, dpi=DPI)
    plt.close(fig)


def design_bars(rows, png, scene, cells_per_panel=8):
    """Frames per simulated second (log scale) per design, grouped by (platform, slaves, photons) cell,
    at most `cells_per_panel` cells to a panel (panels stacked). A refused or not-run cell is a hatched
    grey stub at the floor labelled "refused" / "not run", and every such cell is named with its reason
    under the chart. Returns those cells as (design, cell, status)."""
    mine = [r for r in rows if r["scene"] == scene]
    designs = list(dict.fromkeys(r["design"] for r in mine))
    cells = sorted({(r["platform"], int(r["slaves"]), int(r["photons"])) for r in mine})
    value = {(r["design"], (r["platform"], int(r["slaves"]), int(r["photons"]))): r for r in mine}
    fps = [float(r["fps"]) for r in mine if r["status"] == "ok" and number(r["fps"])]
    floor = 10 ** math.floor(math.log10(min(fps))) if fps else 1.0
    styles = series_styles(len(designs), ordered=False)
    hatches = ["", "//", "..", "xx", "\\\\", "++", "oo", "--"]
    width = 0.8 / max(1, len(designs))
    chunks = [cells[k:k + cells_per_panel] for k in range(0, len(cells), cells_per_panel)] or [[]]
    fig, axes = plt.subplots(len(chunks), 1, figsize=(max(9.0, 1.6 * min(len(cells), cells_per_panel) + 4), 4.6 * len(chunks)),
                             squeeze=False)
    gaps = []
    for ax, chunk in zip(axes[:, 0], chunks):
        for d, (design, style) in enumerate(zip(designs, styles)):
            for c, cell in enumerate(chunk):
                x = c + (d - (len(designs) - 1) / 2) * width
                r = value.get((design, cell))
                if r is not None and r["status"] == "ok":
                    ax.bar(x, float(r["fps"]) - floor, width, bottom=floor, color=style["color"],
                           hatch=hatches[d % len(hatches)], edgecolor="black", linewidth=0.4)
                    continue
                status = r["status"] if r is not None else "not run: no row in designs.csv"
                kind = "refused" if status.startswith("refused") else "not run"
                ax.bar(x, floor * 0.6, width, bottom=floor, color="white", hatch="xxx", edgecolor="grey", linewidth=0.6)
                ax.text(x, floor * 1.7, kind, rotation=90, ha="center", va="bottom", fontsize=6, color="dimgrey")
                gaps.append((design, cell, status))
        ax.set_yscale("log")
        ax.set_ylim(bottom=floor)
        log_ticks(ax, "y")
        ax.set_xlim(-0.5, min(len(cells), cells_per_panel) - 0.5)
        ax.set_xticks(range(len(chunk)))
        ax.set_xticklabels([f"{p.replace('_calibrated', '')}\n{m} slaves, {n:,} photons" for p, m, n in chunk],
                           fontsize=7)
        ax.set_ylabel("frames per second\n(simulated clock; log scale)")
        ax.grid(True, axis="y", which="both", alpha=0.3)
    handles = [plt.Rectangle((0, 0), 1, 1, facecolor=s["color"], hatch=hatches[i % len(hatches)], edgecolor="black",
                             linewidth=0.4) for i, s in enumerate(styles)]
    handles.append(plt.Rectangle((0, 0), 1, 1, facecolor="white", hatch="xxx", edgecolor="grey"))
    legend_outside(fig, axes[0, 0], handles, designs + ["refused or not run (named below)"], title="design")
    axes[0, 0].set_title(f"{scene}: frames per simulated second per design and cell")
    notes = []
    for design, (p, m, n), status in gaps:
        short = re.sub(r"gisim: error: \S+\.json: ", "", status)  # the generated scenario's name says nothing
        short = short if len(short) < 170 else short[:167] + "..."
        notes.append(f"{design}, {p} {m} slaves {n:,} photons: {short}")
    height = fig.get_size_inches()[1]
    notes_in = 0.15 + 0.13 * len(notes)
    if notes:
        fig.set_size_inches(fig.get_size_inches()[0], height + notes_in)
        fig.text(0.01, 0.01, "\n".join(notes), fontsize=6, va="bottom", ha="left")
    fig.tight_layout(rect=(0, notes_in / (height + notes_in) if notes else 0, 1, 1))
    fig.savefig(png, dpi=DPI)
    plt.close(fig)
    return gaps


BREAKDOWN_PARTS = ("compute", "send", "receive", "idle")


def breakdown(rows, png, title, photons=None):
    """Stacked bars of the master's and the mean slave's frame time (compute, send, receive, idle) per
    slave count, at `photons` (default: the largest photon count in the rows)."""
    if photons is None:
        photons = max(int(r["photons"]) for r in rows)
    mine = sorted((r for r in rows if int(r["photons"]) == photons), key=lambda r: int(r["machines"]))
    clock = mine[0].get("clock", "simulated") if mine else "simulated"
    machines = [int(r["machines"]) for r in mine]
    styles = series_styles(len(BREAKDOWN_PARTS), ordered=False)
    hatches = ["", "//", "..", "xx"]
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.8), sharey=True)
    for ax, who in zip(axes, ("master", "slave")):
        bottom = [0.0] * len(mine)
        for part, style, hatch in zip(BREAKDOWN_PARTS, styles, hatches):
            vals = [1e3 * float(r[f"{who}_{part}_s"]) for r in mine]
            ax.bar(machines, vals, bottom=bottom, color=style["color"], hatch=hatch, edgecolor="black", linewidth=0.4,
                   label=part)
            bottom = [b + v for b, v in zip(bottom, vals)]
        ax.set_title("master" if who == "master" else "mean slave", fontsize=10)
        ax.set_xlabel("slaves")
        ax.set_xticks(machines)
        ax.grid(alpha=0.3, axis="y")
    axes[0].set_ylabel(f"ms per frame ({clock} clock)")
    legend_outside(fig, axes[1])
    fig.suptitle(f"Where a frame's time goes: {title}, {photons:,} photons")
    fig.tight_layout()
    fig.savefig(png, dpi=DPI)
    plt.close(fig)


def pareto(points):
    """Indices of the points no other point beats on both time and error."""
    best, front = float("inf"), []
    for i in sorted(range(len(points)), key=lambda i: (points[i][0], points[i][1])):
        if points[i][1] < best:
            best = points[i][1]
            front.append(i)
    return front


def speed_vs_accuracy(rows, png, title, scene_titles=None):
    """One panel per scene: frame time (simulated ms) against photon-map RMS relative error, marker by
    wire format, colour by density rule, size by slaves, with the Pareto front."""
    scene_titles = scene_titles or {}
    scenes = sorted({r["scene"] for r in rows if number(r["rms_rel_error"])})
    cols = min(4, max(1, len(scenes)))
    grid_rows = max(1, math.ceil(len(scenes) / cols))
    fig, axes = plt.subplots(grid_rows, cols, figsize=(4.8 * cols + 2.5, 4.3 * grid_rows), squeeze=False)
    formats = sorted({r["wire_format"] for r in rows})
    rules = sorted({r["density_rule"] for r in rows})
    fmt_marker = {w: MARKERS[i % len(MARKERS)] for i, w in enumerate(formats)}
    rule_colour = {d: s["color"] for d, s in zip(rules, series_styles(len(rules), ordered=False))}
    slaves = sorted({int(r["slaves"]) for r in rows})
    for ax, scene in zip(axes.flat, scenes):
        pts = [r for r in rows if r["scene"] == scene and number(r["rms_rel_error"])]
        xy = [(float(r["sim_ms_per_frame"]), float(r["rms_rel_error"])) for r in pts]
        for r, (x, y) in zip(pts, xy):
            ax.scatter(x, y, marker=fmt_marker[r["wire_format"]], color=rule_colour[r["density_rule"]],
                       s=14 + 10 * slaves.index(int(r["slaves"])), alpha=0.75, edgecolors="black", linewidths=0.3)
        front = sorted(xy[i] for i in pareto(xy))
        ax.plot([p[0] for p in front], [p[1] for p in front], color="black", linestyle="--", lw=1, marker="")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(scene_titles.get(scene, scene), fontsize=9)
        ax.set_xlabel("frame time, ms (simulated clock)")
        ax.set_ylabel("photon-map RMS relative error")
        ax.grid(True, which="both", alpha=0.3)
    for ax in list(axes.flat)[len(scenes):]:
        ax.axis("off")
    handles = [Line2D([], [], marker=m, ls="", color="grey", label=f"wire format {w}") for w, m in fmt_marker.items()]
    handles += [Line2D([], [], marker="o", ls="", color=c, label=f"density rule {d}") for d, c in rule_colour.items()]
    handles += [Line2D([], [], ls="--", color="black", label="Pareto front")]
    handles += [Line2D([], [], marker="o", ls="", color="grey", markersize=3 + 1.5 * i, label=f"{m} slave(s)")
                for i, m in enumerate(slaves)]
    fig.legend(handles=handles, loc="center right", fontsize=8, frameon=False)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout(rect=(0, 0, 1 - 2.3 / fig.get_size_inches()[0], 0.95))
    fig.savefig(png, dpi=DPI)
    plt.close(fig)


def traffic_models(models, png):
    """Left: wall time against |frame-time error| per cell; right: the worst error of each model against
    the photon count (over scenes and slave counts)."""
    fig, (ax, worst) = plt.subplots(1, 2, figsize=(15, 5))
    kinds = sorted({m["traffic"] for m in models}, key=lambda k: (k != "physical", k != "worst_case", k))
    styles = dict(zip(kinds, series_styles(len(kinds), ordered=False)))
    for kind in kinds:
        pts = [m for m in models if m["traffic"] == kind]
        s = styles[kind]
        ax.scatter([float(m["wall_s"]) for m in pts], [abs(float(m["frame_time_rel_error"])) + 1e-4 for m in pts],
                   color=s["color"], marker=s["marker"], label=kind, alpha=0.75)
        by_n = {}
        for m in pts:
            by_n[int(m["photons"])] = max(by_n.get(int(m["photons"]), 0), abs(float(m["frame_time_rel_error"])))
        ns = sorted(by_n)
        worst.plot(ns, [by_n[n] + 1e-4 for n in ns], label=kind, **s)
    for a in (ax, worst):
        a.set_xscale("log")
        a.set_yscale("log")
        a.grid(True, which="both", alpha=0.3)
    legend_outside(fig, worst, title="traffic model")
    ax.set_xlabel("simulator wall time per cell, s (wall clock, frames only)")
    ax.set_ylabel("|frame-time error| against the physical cycle (+1e-4)")
    ax.set_title("Traffic model cost against its frame-time error, per cell", fontsize=10)
    worst.set_xlabel("photons per frame")
    worst.set_ylabel("largest |frame-time error| (simulated clock, +1e-4)")
    worst.set_title("Worst frame-time error per photon count", fontsize=10)
    fig.tight_layout()
    fig.savefig(png, dpi=DPI)
    plt.close(fig)


def cell_accuracy(cells, png, title):
    """A run's own cells where the map's error was measured: frame time against RMS relative error,
    one series per slave count, points along the photon counts."""
    measured = [c for c in cells if number(c.get("rms_rel_error"))]
    clock = measured[0]["clock"] if measured else "simulated"
    slaves = sorted({int(c["machines"]) for c in measured})
    fig, ax = plt.subplots(figsize=(9, 5))
    for m, style in zip(slaves, series_styles(len(slaves), ordered=False)):
        mine = sorted((c for c in measured if int(c["machines"]) == m), key=lambda c: int(c["photons"]))
        ax.plot([float(c["mean_frame_ms"]) for c in mine], [float(c["rms_rel_error"]) for c in mine], label=f"{m} slave(s)",
                markersize=5, **style)
        for c in mine:
            ax.annotate(f"{int(c['photons']):,}", (float(c["mean_frame_ms"]), float(c["rms_rel_error"])), fontsize=6,
                        textcoords="offset points", xytext=(3, 3))
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.grid(True, which="both", alpha=0.3)
    ax.set_xlabel(f"mean time per frame, ms ({clock} clock)")
    ax.set_ylabel("photon-map RMS relative error (last frame's map)")
    ax.set_title(f"{title}: speed against accuracy (points labelled with photons per frame)", fontsize=10)
    legend_outside(fig, ax, title="slaves")
    fig.tight_layout()
    fig.savefig(png, dpi=DPI)
    plt.close(fig)


def timeline(trace, png, title, frame=None):
    """One frame of a trace.json (a parsed Chrome trace-event object) as a per-rank timeline: a lane per
    rank with its compute, send, receive and idle spans (the breakdown's colours and hatches), an arrow
    per message from its send to its receive, and the rounds marked along the master's lane. `frame`:
    the first traced frame by default. Returns the frame drawn."""
    events = trace["traceEvents"]
    other = trace.get("otherData", {})
    clock = other.get("clock", "simulated")
    spans = [e for e in events if e.get("ph") == "X"]
    if frame is None:
        frame = min(e["args"]["frame"] for e in spans)
    spans = [e for e in spans if e["args"]["frame"] == frame]
    if not spans:
        raise ValueError(f"the trace holds no spans of frame {frame}")
    origin = min(e["ts"] for e in spans)
    ms = lambda ts: (ts - origin) / 1e3  # noqa: E731  trace timestamps are microseconds
    end = max(ms(e["ts"] + e["dur"]) for e in spans)
    pids = sorted({e["pid"] for e in spans})
    names = {e["pid"]: e["args"]["name"] for e in events if e.get("ph") == "M" and e.get("name") == "process_name"}
    lane = {pid: i for i, pid in enumerate(reversed(pids))}  # the master on top
    styles = series_styles(len(BREAKDOWN_PARTS), ordered=False)
    hatches = ["", "//", "..", "xx"]
    fig, ax = plt.subplots(figsize=(12, 0.55 * len(pids) + 2.2))
    for part, style, hatch in zip(BREAKDOWN_PARTS, styles, hatches):
        for pid in pids:
            bars = [(ms(e["ts"]), e["dur"] / 1e3) for e in spans if e["pid"] == pid and e["name"] == part]
            if bars:
                ax.broken_barh(bars, (lane[pid] - 0.35, 0.7), facecolors=style["color"], hatch=hatch,
                               edgecolor="black", linewidth=0.3)
    flows = {}
    for e in events:
        if e.get("ph") in ("s", "f"):
            flows.setdefault(e["id"], {})[e["ph"]] = e
    shown = 0
    for ends in flows.values():
        if set(ends) != {"s", "f"}:
            continue
        s0, f0 = ends["s"], ends["f"]
        if not (0 <= ms(s0["ts"]) <= end and 0 <= ms(f0["ts"]) <= end) or s0["pid"] not in lane or f0["pid"] not in lane:
            continue
        ax.annotate("", xy=(ms(f0["ts"]), lane[f0["pid"]]), xytext=(ms(s0["ts"]), lane[s0["pid"]]),
                    arrowprops={"arrowstyle": "-|>", "color": "0.1", "lw": 0.7, "alpha": 0.8, "mutation_scale": 7})
        shown += 1
    master = [e for e in spans if e["pid"] == pids[0]]
    rounds = sorted({e["args"].get("round", 0) for e in master})
    for r in rounds:
        if r <= 0:
            continue
        start = min(ms(e["ts"]) for e in master if e["args"].get("round", 0) == r)
        ax.axvline(start, color="0.5", linestyle=":", linewidth=0.8)
        ax.text(start, len(pids) - 0.45, f"round {r}", fontsize=7, color="0.3", va="bottom")
    ax.set_yticks([lane[p] for p in pids])
    ax.set_yticklabels([names.get(p, f"pid {p}") for p in pids], fontsize=8)
    ax.set_ylim(-0.6, len(pids) - 0.1)
    ax.set_xlim(0, end * 1.01)
    ax.set_xlabel(f"ms since the frame began ({clock} clock)")
    ax.grid(alpha=0.3, axis="x")
    handles = [matplotlib.patches.Patch(facecolor=st["color"], hatch=h, edgecolor="black", linewidth=0.3, label=part)
               for part, st, h in zip(BREAKDOWN_PARTS, styles, hatches)]
    handles.append(Line2D([0], [0], color="0.25", lw=0.8, marker=">", markersize=4, label=f"message ({shown})"))
    legend_outside(fig, ax, handles, [h.get_label() for h in handles])
    cell = other.get("cell", "?")
    photons = other.get("photons")
    what = f"cell {cell}" + (f", {other.get('machines')} slaves, {photons:,} photons" if photons else "")
    ax.set_title(f"{title}: frame {frame} of {what}, per rank", fontsize=10)
    fig.tight_layout()
    fig.savefig(png, dpi=DPI)
    plt.close(fig)
    return frame


def advise_pareto(rows, png, title):
    """gisim advise's evaluated configurations: frames per simulated second against predicted photon-map
    error, one colour and marker per design, marker size growing with the slave count; the Pareto front
    (advise.csv's pareto column) outlined and joined, the answer (its answer column) starred, the
    refused ones named below the axes."""
    ran = [r for r in rows if number(r.get("predicted_fps"))]
    refused = [r for r in rows if not number(r.get("predicted_fps"))]
    designs = sorted({r["design"] for r in ran})
    styles = series_styles(max(1, len(designs)), ordered=False)
    fig, ax = plt.subplots(figsize=(9, 5.2))
    for design, style in zip(designs, styles):
        mine = [r for r in ran if r["design"] == design]
        ax.scatter([float(r["predicted_error"]) for r in mine], [float(r["predicted_fps"]) for r in mine],
                   s=[18 + 10 * math.log2(max(1, int(r["slaves"]))) ** 1.5 for r in mine], color=style["color"],
                   marker=style["marker"], label=design, alpha=0.8, edgecolors="black", linewidths=0.4)
    front = sorted((r for r in ran if r.get("pareto") == "yes"), key=lambda r: float(r["predicted_error"]))
    if front:
        ax.plot([float(r["predicted_error"]) for r in front], [float(r["predicted_fps"]) for r in front], "k--",
                linewidth=0.8, marker="o", markerfacecolor="none", markersize=11, label="Pareto front")
        for r in front:
            ax.annotate(f"{r['slaves']}", (float(r["predicted_error"]), float(r["predicted_fps"])),
                        textcoords="offset points", xytext=(6, 4), fontsize=7)
    chosen = [r for r in ran if r.get("answer") == "yes"]
    for r in chosen:
        ax.scatter([float(r["predicted_error"])], [float(r["predicted_fps"])], marker="*", s=260, color="gold",
                   edgecolors="black", zorder=5, label="chosen")
    ax.set_xlabel("predicted photon-map RMS relative error")
    ax.set_ylabel("frames per second (simulated clock)")
    ax.set_yscale("log")
    log_ticks(ax, "y")
    ax.grid(alpha=0.3)
    if refused:
        names = sorted({f"{r['design']} x {r['slaves']}" for r in refused})
        shown = ", ".join(names[:8]) + (f" and {len(names) - 8} more" if len(names) > 8 else "")
        fig.text(0.01, 0.01, f"refused (not drawn): {shown}", fontsize=7)
    ax.set_title(title + " (numbers: slaves on the front)", fontsize=10)
    legend_outside(fig, ax)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    fig.savefig(png, dpi=DPI)
    plt.close(fig)
