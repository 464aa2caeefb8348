"""The paper's table layout, which gisim's runs write too (table5_fps.csv, table6_ms.csv and their
*_error.csv): a header photons,machines_1,machines_2,... and one row per photon count."""
import csv

from gisim_tools import cli


class TableError(ValueError):
    pass


def load(path, positive=True):
    """(photons, machines, values: one list per row); relative errors (positive=False) may be negative.
    Raises TableError naming the file and what is wrong."""
    try:
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
    except OSError as e:
        raise TableError(f"{path}: cannot read ({e.strerror})")
    if len(rows) < 2 or not rows[0] or rows[0][0] != "photons":
        raise TableError(f"{path}: expected a header 'photons,machines_1,...' and at least one row")
    try:
        machines = [int(h.split("_")[1]) for h in rows[0][1:]]
        photons = [int(r[0]) for r in rows[1:]]
        values = [[float(x) for x in r[1:]] for r in rows[1:]]
    except (IndexError, ValueError) as e:
        raise TableError(f"{path}: not a table of numbers ({e})")
    if not machines or any(len(r) != len(machines) or (positive and min(r) <= 0) for r in values):
        raise TableError(f"{path}: every row needs one {'positive ' if positive else ''}value per machines column")
    return photons, machines, values


def read(path, positive=True):
    """load(), or the tool ends (exit 2) with its message."""
    try:
        return load(path, positive)
    except TableError as e:
        cli.fail(str(e))
