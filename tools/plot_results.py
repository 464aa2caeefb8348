#!/usr/bin/env python3
"""The plots and report.html of a gisim result folder, drawn from the CSVs gisim wrote there.

usage: tools/plot_results.py RESULT_DIR [--out DIR] [--no-report]

`gisim run` and `gisim merge` call this after writing the CSVs (where Python and matplotlib are
present); run it by hand to redraw a folder, e.g. a committed one. Writes, in --out (default
RESULT_DIR), each plot the folder's files allow:
  scaling.png    speedup and mean frame time against slaves, one line per photon count, with the
                 Amdahl and Gustafson serial fractions where the laws apply (scaling.csv, scaling_fits.csv)
  breakdown.png  where the master's and the slaves' frame time goes (physical_cells.csv)
  accuracy.png   frame time against photon-map error, where the run measured it (cells.csv)
  timeline.png   the first traced frame as a per-rank timeline: compute, send, receive, idle and the
                 messages (trace.json, written by gisim run --trace)
and report.html: one self-contained page (images inlined) with the cells' table, the plots, the
renders (render/*.png), the warnings grouped with their counts, the scenario and the platform.
Every figure names its clock (simulated or wall) and unit. Needs matplotlib (Debian: python3-matplotlib).
"""
import json
import os

from gisim_tools import cli

cli.require("matplotlib")
from gisim_tools import plots, report  # noqa: E402


def main():
    ap = cli.parser(__doc__)
    ap.add_argument("result_dir", metavar="RESULT_DIR", help="a folder gisim run or gisim merge wrote")
    ap.add_argument("--out", metavar="DIR", help="where the plots and report.html go (default RESULT_DIR)")
    ap.add_argument("--no-report", action="store_true", help="the plots only, no report.html")
    args = ap.parse_args()
    folder = cli.existing_dir(args.result_dir, "RESULT_DIR")
    cli.existing_file(os.path.join(folder, "cells.csv"), "RESULT_DIR: gisim's cells table")
    out = args.out or folder
    os.makedirs(out, exist_ok=True)
    name = os.path.basename(os.path.normpath(folder))
    try:
        with open(os.path.join(folder, "summary.json")) as f:
            name = json.load(f).get("scenario", name)
    except (OSError, ValueError):
        pass
    drawn = []
    scaling = os.path.join(folder, "scaling.csv")
    if os.path.isfile(scaling):
        rows = plots.read_csv(scaling)
        fits_path = os.path.join(folder, "scaling_fits.csv")
        fits = plots.read_csv(fits_path) if os.path.isfile(fits_path) else []
        if len({r["slaves"] for r in rows}) > 1:
            plots.scaling(rows, fits, os.path.join(out, "scaling.png"), f"{name}: scaling over slaves per photon count")
            drawn.append(os.path.join(out, "scaling.png"))
    physical = os.path.join(folder, "physical_cells.csv")
    if os.path.isfile(physical):
        plots.breakdown(plots.read_csv(physical), os.path.join(out, "breakdown.png"), name)
        drawn.append(os.path.join(out, "breakdown.png"))
    cells = plots.read_csv(os.path.join(folder, "cells.csv"))
    if any(plots.number(c.get("rms_rel_error")) for c in cells):
        plots.cell_accuracy(cells, os.path.join(out, "accuracy.png"), name)
        drawn.append(os.path.join(out, "accuracy.png"))
    trace = os.path.join(folder, "trace.json")
    if os.path.isfile(trace):
        with open(trace) as f:
            plots.timeline(json.load(f), os.path.join(out, "timeline.png"), name)
        drawn.append(os.path.join(out, "timeline.png"))
    if not args.no_report:
        report.write(folder, drawn, os.path.join(out, "report.html"))


if __name__ == "__main__":
    main()
