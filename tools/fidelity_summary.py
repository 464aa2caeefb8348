#!/usr/bin/env python3
"""The goal figures of tools/fidelity_check.py's table: per model, the cells, their median |error|,
how many are within 10 % and the worst; and `calibrated`, each cell by the model
`gisim calibrate-network` writes by default (its token bucket where the burst probe found a shaper,
else its trains, else the ping-pong's platform alone).

usage: tools/fidelity_summary.py CSV [--settings S1,S2,...] [--slaves N] [--since YYYY-MM-DD]
--settings: only these settings (e.g. testbed_1gbit); --slaves: only cells of that many slaves;
--since: only rows whose measured_utc is that day or later. Prints a Markdown table; writes nothing.
Error is predicted (simulated ms) / measured (wall ms) - 1, the table's error_pct.
"""
import csv
import statistics

from gisim_tools import cli

# The network models in the order calibrate-network's default prefers them.
DEFAULT_PREFERENCE = ("network_token_bucket", "network_trains", "network")


def read_rows(path):
    try:
        with open(path, newline="") as f:
            return list(csv.DictReader(f))
    except OSError as e:
        cli.fail(f"{path}: cannot read ({e.strerror})")


def cell_of(r):
    return (r["setting"], r.get("bucket_bytes") or "", r.get("ucx_protocol") or "eager", r["cycle"], r["slaves"],
            r["photons"])


def summary(rows):
    """[(model, cells, median |error| %, within 10 %, worst |error| %)], the models in the order
    they first appear and `calibrated` last."""
    errors, by_cell = {}, {}
    for r in rows:
        model = r.get("model") or "network"
        e = float(r["error_pct"])
        errors.setdefault(model, []).append(e)
        by_cell.setdefault(cell_of(r), {})[model] = e
    calibrated = [next(models[m] for m in DEFAULT_PREFERENCE if m in models)
                  for models in by_cell.values() if any(m in models for m in DEFAULT_PREFERENCE)]
    if calibrated:
        errors["calibrated"] = calibrated
    return [(m, len(v), statistics.median(abs(x) for x in v), sum(abs(x) <= 10 for x in v), max(abs(x) for x in v))
            for m, v in errors.items()]


def main():
    ap = cli.parser(__doc__)
    ap.add_argument("CSV", help="tools/fidelity_check.py's prediction_vs_real.csv")
    ap.add_argument("--settings", help="comma-separated settings to keep (default: all)")
    ap.add_argument("--slaves", type=int, help="only cells of this many slaves")
    ap.add_argument("--since", help="only rows measured on this day (YYYY-MM-DD) or later")
    args = ap.parse_args()
    rows = read_rows(cli.existing_file(args.CSV, "CSV"))
    for needed in ("setting", "cycle", "slaves", "photons", "error_pct"):
        if rows and needed not in rows[0]:
            cli.fail(f"{args.CSV}: no column {needed} (tools/fidelity_check.py writes it)")
    if args.settings:
        keep = set(args.settings.split(","))
        rows = [r for r in rows if r["setting"] in keep]
    if args.slaves is not None:
        rows = [r for r in rows if int(r["slaves"]) == args.slaves]
    if args.since:
        rows = [r for r in rows if r.get("measured_utc", "")[:10] >= args.since]
    if not rows:
        cli.fail(f"{args.CSV}: no rows left to summarise (--settings, --slaves, --since)")
    print("| model | cells | median abs. error | within 10 % | worst abs. error |")
    print("|---|---:|---:|---:|---:|")
    for model, cells, median, within, worst in summary(rows):
        print(f"| {model} | {cells} | {median:.1f} % | {within} | {worst:.1f} % |")


if __name__ == "__main__":
    main()
