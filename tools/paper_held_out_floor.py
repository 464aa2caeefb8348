#!/usr/bin/env python3
"""How well the paper's held-out rows can be predicted from its fitted rows at all.

usage: tools/paper_held_out_floor.py PAPER_DIR OUT.md [LABEL=RUN_DIR ...]

The calibration goal (issue 12) asks for a held-out median |error| <= 5% and a 90th percentile
<= 20% in Tables 5 and 6, fitting on the even-thousand photon rows and judging on the odd ones.
This report sets gisim's calibrated platforms (each RUN_DIR holds a sweep's table6_ms_error.csv
and table5_fps_error.csv) beside references that know nothing of networks and use far more
freedom, each fitted to each table on its own with the same even rows:

  neighbours  a held-out cell is the mean of the measured cells above and below it (the first
              row, which has one neighbour, is extrapolated from the two even rows after it);
  affine      a + b x photons per machine count: 2 parameters a machine count (16 for the
              paper's 8 columns);
  quadratic   a + b x photons + c x photons^2 per machine count: 3 a machine count (24).

Frame times are compared in ms (Table 5 through 1000 / FPS); errors are those gisim reports:
predicted ms / measured ms - 1 for Table 6, predicted FPS / measured FPS - 1 for Table 5. The
fits minimise the sum of |relative error| of the ms per frame over the fitted rows (a linear
programme, solved exactly by scipy's HiGHS). A last section asks what the data allow at best: the
fewest held-out cells that must lie outside the goal's +-20% for any line per machine count, even
one chosen with the held-out cells themselves.
"""
import itertools
import shlex
import sys

from gisim_tools import cli, tables
from gisim_tools.tables import TableError

cli.require("numpy", "scipy")
import numpy as np  # noqa: E402
from scipy.optimize import linprog  # noqa: E402

GOAL_MEDIAN = 0.05
GOAL_P90 = 0.20


def load_table(path, positive=True):
    """photons (rows), machines (columns) and values (a NumPy array) of a paper-style table CSV."""
    photons, machines, values = tables.load(path, positive)
    return photons, machines, np.array(values)


def load_errors(path, photons, machines):
    p, m, errors = load_table(path, positive=False)
    if (p, m) != (photons, machines):
        raise TableError(f"{path}: rows or columns differ from the paper's tables")
    return errors


def held_out_rows(photons):
    """gisim's split (sim/frontend/analysis/paper_table.cpp row_in_set): odd thousands are held out."""
    return np.array([(p // 1000) % 2 == 1 for p in photons])


def neighbours(x, ms, held):
    """Each held-out cell from its measured neighbours (the fitted rows), column by column."""
    pred = ms.copy()
    fitted = np.flatnonzero(~held)
    for i in np.flatnonzero(held):
        below, above = fitted[fitted < i], fitted[fitted > i]
        if len(below) and len(above):
            pred[i] = (ms[below[-1]] + ms[above[0]]) / 2
        else:  # an edge row: a line through the two nearest fitted rows
            near = above[:2] if len(above) >= 2 else below[-2:]
            slope = (ms[near[1]] - ms[near[0]]) / (x[near[1]] - x[near[0]])
            pred[i] = ms[near[0]] + slope * (x[i] - x[near[0]])
    return pred


def polynomial(degree):
    def fit(x, ms, held):
        """A polynomial in photons per column, least absolute relative deviation on the fitted rows."""
        scale = x / x.max()
        basis = np.vander(scale, degree + 1)
        pred = np.empty_like(ms)
        for col in range(ms.shape[1]):
            y = ms[~held, col]
            a = basis[~held] / y[:, None]  # |a c - 1| is the relative error
            n, k = a.shape
            # variables: c (free), t >= |a c - 1| (one per fitted cell); minimise sum t
            cost = np.r_[np.zeros(k), np.ones(n)]
            a_ub = np.block([[a, -np.eye(n)], [-a, -np.eye(n)]])
            b_ub = np.r_[np.ones(n), -np.ones(n)]
            bounds = [(None, None)] * k + [(0, None)] * n
            res = linprog(cost, A_ub=a_ub, b_ub=b_ub, bounds=bounds, method="highs")
            if res.status != 0:
                raise RuntimeError(f"the degree-{degree} fit of column {col} failed: {res.message}")
            pred[:, col] = basis @ res.x[:k]
        return pred
    return fit


# name, parameters per machine count, fit
REFERENCES = [("neighbours (measured fitted rows)", 0, neighbours),
              ("affine per machine count", 2, polynomial(1)),
              ("quadratic per machine count", 3, polynomial(2))]


def errors_of(pred_ms, table, is_fps):
    return (1000.0 / pred_ms) / table - 1 if is_fps else pred_ms / table - 1


def stats(errors, held, columns):
    e = np.abs(errors[held][:, columns]).ravel()
    return np.median(e), np.percentile(e, 90)


def fewest_outside(x, lo, hi):
    """The cells (indices) whose interval [lo, hi] a line a + b x must miss, as few as possible
    (exact for distinct x).

    The best line can be moved until it touches two interval ends of different cells, so trying
    every line through two such ends finds it."""
    n = len(x)
    if n <= 2:
        return []
    ends = [(x[i], v, i) for i in range(n) for v in (lo[i], hi[i])]
    best = None
    for (x0, y0, i), (x1, y1, j) in itertools.combinations(ends, 2):
        if i == j or x0 == x1:
            continue
        slope = (y1 - y0) / (x1 - x0)
        line = y0 + slope * (x - x0)
        missed = [k for k in range(n) if not (lo[k] * (1 - 1e-12) <= line[k] <= hi[k] * (1 + 1e-12))]
        if best is None or len(missed) < len(best):
            best = missed
    return best


def most_cells_over(n, share=0.9):
    """How many of n values may exceed a bound while their percentile (numpy's linear
    interpolation) stays within it: those above position floor(share x (n - 1))."""
    return n - 1 - int(np.floor(share * (n - 1) + 1e-9))


def pct(v):
    return f"{100 * v:.1f}%"


def run_argument(text):
    """LABEL=RUN_DIR: a run's label in the report and its result folder."""
    label, sep, run_dir = text.partition("=")
    if not sep or not label or not run_dir:
        cli.fail(f"'{text}': expected LABEL=RUN_DIR")
    return label, run_dir


def main(argv):
    ap = cli.parser(__doc__)
    ap.add_argument("paper_dir", metavar="PAPER_DIR", help="the paper's tables (scenarios/paper)")
    ap.add_argument("out", metavar="OUT.md", help="the report to write")
    ap.add_argument("runs", metavar="LABEL=RUN_DIR", nargs="*",
                    help="a calibrated sweep to set beside the references: its label and result folder "
                         "(table6_ms_error.csv, table5_fps_error.csv)")
    args = ap.parse_args(argv)
    paper_dir, out = args.paper_dir, args.out
    runs = [run_argument(a) for a in args.runs]
    cli.output_apart_from_inputs(out, [f"{paper_dir}/table6_ms.csv", f"{paper_dir}/table5_fps.csv"] +
                                 [f"{d}/{t}_error.csv" for _, d in runs for t in ("table6_ms", "table5_fps")], "OUT.md")
    try:
        photons, machines, ms = load_table(f"{paper_dir}/table6_ms.csv")
        photons5, machines5, fps = load_table(f"{paper_dir}/table5_fps.csv")
        if (photons5, machines5) != (photons, machines):
            raise TableError(f"{paper_dir}/table5_fps.csv: rows or columns differ from table6_ms.csv")
        run_errors = []
        for label, run_dir in runs:
            e6 = load_errors(f"{run_dir}/table6_ms_error.csv", photons, machines)
            e5 = load_errors(f"{run_dir}/table5_fps_error.csv", photons, machines)
            run_errors.append((label, e6, e5))
    except TableError as e:
        cli.fail(str(e))
    x = np.array(photons, dtype=float)
    held = held_out_rows(photons)
    tables = [("Table 6 (ms)", ms, ms, False), ("Table 5 (FPS)", fps, 1000.0 / fps, True)]
    every = list(range(len(machines)))
    but_last = every[:-1] or every
    columns_label = f"machines {machines[0]}-{machines[-2]}" if len(machines) > 2 else f"machines {machines[0]}"

    rows = []
    for label, e6, e5 in run_errors:
        rows.append((f"gisim: {label}", "see its report", [e6, e5]))
    for label, params_per_column, fit in REFERENCES:
        per_table = [errors_of(fit(x, as_ms, held), table, is_fps) for _, table, as_ms, is_fps in tables]
        rows.append((label, str(params_per_column * len(machines)) if params_per_column else "none", per_table))

    with open(out, "w") as f:
        f.write("# How well the paper's held-out rows can be predicted from its fitted rows\n\n")
        f.write("Generated by `tools/paper_held_out_floor.py " + shlex.join(argv) + "`. Fitted rows: even thousands "
                "of photons; held out: odd thousands (the split `gisim calibrate` uses). Goal: held-out "
                f"median |error| <= {pct(GOAL_MEDIAN)} and 90th percentile <= {pct(GOAL_P90)}, in both tables.\n\n")
        f.write("The references know nothing of networks and each is fitted to each table on its own, with "
                "more freedom than gisim's one set of parameters for both tables; how they are built is in the "
                "tool's docstring.\n\n")
        for title, columns in (("every machine count", every), (columns_label + " (without the last column)", but_last)):
            f.write(f"Held-out cells, {title}:\n\n")
            f.write("| model | parameters a table | Table 6 median | Table 6 p90 | Table 5 median | Table 5 p90 | "
                    "meets the goal |\n|---|---:|---:|---:|---:|---:|---|\n")
            for label, params, (e6, e5) in rows:
                (m6, p6), (m5, p5) = stats(e6, held, columns), stats(e5, held, columns)
                meets = max(m6, m5) <= GOAL_MEDIAN and max(p6, p5) <= GOAL_P90
                f.write(f"| {label} | {params} | {pct(m6)} | {pct(p6)} | {pct(m5)} | {pct(p5)} | "
                        f"{'yes' if meets else 'no'} |\n")
            f.write("\n")
        f.write("Held-out median |error| per machine count:\n\n")
        f.write("| model | table | " + " | ".join(str(m) for m in machines) + " |\n")
        f.write("|---|---|" + "---:|" * len(machines) + "\n")
        for label, _, per_table in rows:
            for (name, *_), e in zip(tables, per_table):
                cells = [pct(np.median(np.abs(e[held][:, c]))) for c in every]
                f.write(f"| {label} | {name} | " + " | ".join(cells) + " |\n")

        f.write(f"\n## The best any line per machine count could do\n\nA line a + b x photons per machine "
                f"count, chosen with the held-out cells themselves, must still miss the goal's +-{pct(GOAL_P90)} "
                f"band at these held-out cells (fewest possible; exact):\n\n")
        f.write("| table | cells that must lie outside | of | the goal's p90 allows at most |\n|---|---|---:|---:|\n")
        verdicts = []
        for name, table, _, is_fps in tables:
            lo = 1000.0 / ((1 + GOAL_P90) * table) if is_fps else (1 - GOAL_P90) * table
            hi = 1000.0 / ((1 - GOAL_P90) * table) if is_fps else (1 + GOAL_P90) * table
            missed = []
            for c in every:
                which = fewest_outside(x[held], lo[held, c], hi[held, c])
                missed += [f"{machines[c]} x {int(x[held][k])}" for k in which]
            cells = int(held.sum()) * len(machines)
            allowed = most_cells_over(cells)
            f.write(f"| {name} | {len(missed)}: " + (", ".join(missed) if missed else "none") +
                    f" | {cells} | {allowed} |\n")
            verdicts.append((name, len(missed) <= allowed))
        for t, (name, possible) in enumerate(verdicts):
            meeting = [label for label, _, per_table in rows if stats(per_table[t], held, every)[1] <= GOAL_P90]
            found = ("of the models above, fitted on the fitted rows, " + ", ".join(meeting) + " meet it") if meeting \
                else "none of the models above, fitted on the fitted rows, meets it"
            f.write(f"\n{name}: " + (f"the data do not rule the goal's p90 out (lines exist that meet it); {found}."
                                      if possible else
                                      f"no line per machine count meets the goal's p90, whatever it is fitted to; {found}."))
        f.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
