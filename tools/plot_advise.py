#!/usr/bin/env python3
"""The Pareto plot of a gisim advise answer, drawn from its advise.csv.

usage: tools/plot_advise.py ADVISE_CSV [--out PNG]

`gisim advise` calls this after writing advise.csv (where Python and matplotlib are present); run it
by hand to redraw one. Draws frames per second (simulated clock) against the predicted photon-map
RMS error of every configuration the advisor evaluated, one colour and marker per design, the Pareto
front joined, the chosen configuration starred. Needs matplotlib (Debian: python3-matplotlib).
"""
import os

from gisim_tools import cli

cli.require("matplotlib")
from gisim_tools import plots  # noqa: E402


def main():
    ap = cli.parser(__doc__)
    ap.add_argument("csv", metavar="ADVISE_CSV", help="the advise.csv gisim advise wrote")
    ap.add_argument("--out", metavar="PNG", help="the plot's file (default pareto.png beside ADVISE_CSV)")
    args = ap.parse_args()
    path = cli.existing_file(args.csv, "ADVISE_CSV")
    rows = plots.read_csv(path)
    for column in ("design", "slaves", "predicted_fps", "predicted_error", "pareto", "answer"):
        if rows and column not in rows[0]:
            cli.fail(f"ADVISE_CSV {path}: no column {column}; is it gisim advise's table?")
    out = args.out or os.path.join(os.path.dirname(os.path.abspath(path)), "pareto.png")
    plots.advise_pareto(rows, out, "gisim advise: FPS against predicted photon-map error")
    print(out)


if __name__ == "__main__":
    main()
