"""report.html of a gisim result folder: one self-contained page (every image inlined as a data URI,
no file or network fetched) with the cells' table, the plots, the renders, the warnings grouped with
their counts, the scenario and the platform. Every figure names its clock and unit."""
import base64
import csv
import glob
import html
import json
import os

PLOT_TITLES = {"scaling.png": "Scaling: speedup and frame time against slaves",
               "breakdown.png": "Where a frame's time goes",
               "accuracy.png": "Speed against accuracy"}


def _rows(path):
    if not os.path.isfile(path):
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _image(path, alt):
    with open(path, "rb") as f:
        data = base64.b64encode(f.read()).decode("ascii")
    return f'<img src="data:image/png;base64,{data}" alt="{html.escape(alt)}">'


def _number(text, fmt):
    try:
        return fmt % float(text)
    except (TypeError, ValueError):
        return html.escape(text or "")


def _file_text(path, limit=20000):
    try:
        with open(path) as f:
            text = f.read(limit + 1)
    except OSError as e:
        return f"({path}: cannot read: {e.strerror})"
    return text if len(text) <= limit else text[:limit] + "\n... (cut at 20,000 characters)"


def cells_table(folder):
    cells = _rows(os.path.join(folder, "cells.csv"))
    wall = {(w["machines"], w["photons"]): w for w in _rows(os.path.join(folder, "cells_wall.csv"))}
    clock = cells[0]["clock"] if cells else "simulated"
    accuracy = any(c.get("rms_rel_error") not in (None, "") for c in cells)
    head = ["slaves", "photons", "frames", f"mean frame time, ms ({clock} clock)",
            f"FPS, frames per {clock} second", "rounds"]
    if accuracy:
        head.append("photon-map RMS relative error")
    if wall:
        head.append("simulating the frames, s (wall clock)")
    out = ['<table id="cells"><thead><tr>' + "".join(f"<th>{html.escape(h)}</th>" for h in head) + "</tr></thead><tbody>"]
    for c in cells:
        cols = [c["machines"], c["photons"], c["frames"], _number(c["mean_frame_ms"], "%.3f"), _number(c["fps"], "%.2f"),
                c.get("rounds", "")]
        if accuracy:
            cols.append(_number(c["rms_rel_error"], "%.4f") if c.get("rms_rel_error") else "not measured")
        if wall:
            w = wall.get((c["machines"], c["photons"]))
            cols.append(_number(w.get("wall_total_s"), "%.3f") if w else "")
        out.append("<tr>" + "".join(f"<td>{v}</td>" for v in cols) + "</tr>")
    out.append("</tbody></table>")
    return "\n".join(out), len(cells)


def warnings_list(summary):
    groups = summary.get("warning_groups")
    if groups is None:  # a summary of an older gisim: every warning, ungrouped
        groups = [{"count": 1, "first": w} for w in summary.get("warnings", [])]
    if not groups:
        return "<p>None.</p>"
    items = []
    for g in groups:
        count = int(g["count"])
        prefix = f"<b>{count} alike</b>, the first: " if count > 1 else ""
        items.append(f"<li>{prefix}{html.escape(g['first'])}</li>")
    return '<ul id="warnings">' + "".join(items) + "</ul>"


def write(folder, plots, out_path):
    """Writes out_path from the folder's CSVs and summary.json, inlining `plots` (PNG paths) and the
    renders under folder/render/."""
    try:
        with open(os.path.join(folder, "summary.json")) as f:
            summary = json.load(f)
    except (OSError, ValueError):
        summary = {}
    name = summary.get("scenario", os.path.basename(os.path.normpath(folder)))
    table, count = cells_table(folder)
    parts = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
             f"<title>gisim run {html.escape(name)}</title>",
             "<style>body{font-family:sans-serif;margin:1.5em;max-width:1500px}"
             "table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:2px 8px;text-align:right}"
             "th{background:#eee}img{max-width:100%;border:1px solid #ddd;margin:4px 0}"
             "pre{background:#f6f6f6;padding:8px;overflow:auto;max-height:30em}"
             ".renders img{image-rendering:pixelated;width:256px;max-width:none}</style>",
             "</head><body>",
             f"<h1>gisim run {html.escape(name)}{' (partial)' if summary.get('partial') else ''}</h1>",
             f"<p>{count} cells x {summary.get('frames_per_cell', '?')} frames, back end "
             f"{html.escape(str(summary.get('backend', '?')))}, every frame time on the "
             f"{html.escape(str(summary.get('clock', 'simulated')))} clock.</p>",
             "<h2>Cells</h2>", table]
    if plots:
        parts.append("<h2>Plots</h2>")
        for p in plots:
            base = os.path.basename(p)
            parts.append(f"<h3>{html.escape(PLOT_TITLES.get(base, base))}</h3>")
            parts.append(_image(p, base))
    renders = sorted(glob.glob(os.path.join(folder, "render", "*.png")))
    if renders:
        parts.append('<h2>Renders</h2><div class="renders">')
        for r in renders:
            parts.append(f"<figure style=\"display:inline-block\">{_image(r, os.path.basename(r))}"
                         f"<figcaption>{html.escape(os.path.basename(r))} (HDR beside it: .pfm)</figcaption></figure>")
        parts.append("</div>")
    parts.append("<h2>Warnings</h2>")
    parts.append(warnings_list(summary))
    parts.append("<h2>Scenario</h2>")
    scenario_file = summary.get("scenario_file", "")
    parts.append(f"<p>{html.escape(scenario_file)}</p><pre>{html.escape(_file_text(scenario_file))}</pre>")
    parts.append("<h2>Platform</h2>")
    platform_file = summary.get("platform_file", "")
    parts.append(f"<p>{html.escape(platform_file)}</p><pre>{html.escape(_file_text(platform_file))}</pre>")
    cfg = summary.get("smpirun_cfg")
    if cfg:
        parts.append("<p>smpirun options: " + html.escape(", ".join(f"{k}:{v}" for k, v in cfg.items())) + "</p>")
    parts.append("</body></html>")
    tmp = out_path + ".partial"
    with open(tmp, "w") as f:
        f.write("\n".join(parts) + "\n")
    os.replace(tmp, out_path)
