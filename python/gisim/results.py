"""A results folder gisim wrote (a run, a shard, a merge), read into pandas and NumPy."""
import glob
import io
import json
import os
import re

import pandas as pd

from ._errors import BadInput
from .photon_map import read_photon_map

MARKER = ".gisim-result"  # sim/frontend/input/result_folder.hpp: every folder gisim made carries it


def _read_csv(path):
    try:
        return pd.read_csv(path)
    except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError) as e:
        raise BadInput(f"{path}: not a CSV table gisim wrote ({e})") from e


def read_frames(path):
    """frames.jsonl as a DataFrame: one row per frame record, nested objects flattened with dots
    ("budget.emitted"); per-rank and per-slave lists ("rank_times", "link_bytes") stay lists."""
    rows = []
    try:
        with open(path) as f:
            for number, line in enumerate(f, 1):
                if line.strip():
                    try:
                        rows.append(json.loads(line))
                    except json.JSONDecodeError as e:
                        raise BadInput(f"{path}: line {number}: not a JSON frame record ({e.msg})") from e
    except OSError as e:
        raise BadInput(f"{path}: cannot read the frame records ({e.strerror})") from e
    return pd.json_normalize(rows) if rows else pd.DataFrame()


class Result:
    """One results folder. `cells` is cells.csv (one row per cell of the sweep, in cell order),
    `frames` frames.jsonl, `summary` summary.json; `tables` every CSV in the folder by file name
    without .csv (cells, physical_cells, cells_wall, scaling, ...), read when first asked for;
    `photon_map(cell)` a cell's map when the scenario wrote them (outputs.photon_maps)."""

    def __init__(self, folder, stdout=""):
        self.folder = os.path.abspath(os.fspath(folder))
        self.stdout = stdout  # what gisim printed, for a run
        if not os.path.isdir(self.folder):
            raise BadInput(f"{self.folder}: no such results folder")
        if not os.path.exists(os.path.join(self.folder, MARKER)):
            raise BadInput(f"{self.folder}: not a results folder gisim wrote (no {MARKER})")
        self._tables = {}

    def __repr__(self):
        return f"gisim.Result({self.folder!r})"

    @property
    def name(self):
        return self.summary.get("scenario", os.path.basename(self.folder))

    @property
    def partial(self):
        """True for an interrupted run's <output>.partial (PARTIAL.md says what it holds)."""
        return bool(self.summary.get("partial", False))

    @property
    def summary(self):
        path = os.path.join(self.folder, "summary.json")
        if not os.path.exists(path):
            return {}
        with open(path) as f:
            return json.load(f)

    def table_names(self):
        return sorted(os.path.splitext(os.path.basename(p))[0] for p in glob.glob(os.path.join(self.folder, "*.csv")))

    def table(self, name):
        """The CSV NAME.csv of this folder as a DataFrame (BadInput naming the folder and the tables there)."""
        if name not in self._tables:
            path = os.path.join(self.folder, name + ".csv")
            if not os.path.exists(path):
                raise BadInput(f"{self.folder}: no {name}.csv here; the tables: {', '.join(self.table_names()) or 'none'}")
            self._tables[name] = _read_csv(path)
        return self._tables[name].copy()

    @property
    def tables(self):
        return {name: self.table(name) for name in self.table_names()}

    @property
    def cells(self):
        return self.table("cells")

    @property
    def frames(self):
        if "frames.jsonl" not in self._tables:
            path = os.path.join(self.folder, "frames.jsonl")
            if not os.path.exists(path):
                raise BadInput(f"{self.folder}: no frames.jsonl here (a merged shard run keeps them in its shards)")
            self._tables["frames.jsonl"] = read_frames(path)
        return self._tables["frames.jsonl"].copy()

    def photon_map_cells(self):
        """The cells (indices into `cells`) whose photon map the folder holds."""
        found = (re.fullmatch(r"cell(\d+)\.hits", os.path.basename(p))
                 for p in glob.glob(os.path.join(self.folder, "photon_maps", "cell*.hits")))
        return sorted(int(m.group(1)) for m in found if m)

    def photon_map_path(self, cell):
        path = os.path.join(self.folder, "photon_maps", f"cell{int(cell)}.hits")
        if not os.path.exists(path):
            have = self.photon_map_cells()
            raise BadInput(f"{self.folder}: no photon map for cell {cell}; " +
                           (f"the cells with one: {have}" if have else
                            "this run wrote none (scenario key outputs.photon_maps: true writes them)"))
        return path

    def photon_map(self, cell):
        """Cell `cell`'s photon map (its last frame) as a PhotonMap."""
        return read_photon_map(self.photon_map_path(cell))


class Advice(Result):
    """The folder `gisim advise` wrote. `evaluated` is advise.csv (every configuration the search
    evaluated, the verified ones with their full runs' FPS and error); `answer` its row marked as the
    answer, a dict (None when the target is infeasible); `chosen` chosen.json, the answer as a scenario
    dict `gisim.run` runs as it is (None without an answer); `accuracy` accuracy.json, the `accuracy`
    object every map error was measured with."""

    def _json(self, name):
        path = os.path.join(self.folder, name)
        if not os.path.exists(path):
            return None
        try:
            with open(path) as f:
                return json.load(f)
        except (OSError, json.JSONDecodeError) as e:
            raise BadInput(f"{path}: not the JSON gisim advise wrote ({e})") from e

    @property
    def evaluated(self):
        return self.table("advise")

    @property
    def answer(self):
        rows = self.evaluated
        chosen = rows[rows["answer"] == "yes"]
        return None if chosen.empty else chosen.iloc[0].to_dict()

    @property
    def chosen(self):
        return self._json("chosen.json")

    @property
    def accuracy(self):
        return self._json("accuracy.json")


def load(folder):
    """Any results folder gisim wrote: a run's, a shard's, a merge's or a partial one (an advice
    folder, with advise.csv, as an Advice)."""
    if os.path.exists(os.path.join(os.fspath(folder), "advise.csv")):
        return Advice(folder)
    return Result(folder)


def read_csv_text(text, what):
    """gisim's CSV on stdout as a DataFrame."""
    try:
        return pd.read_csv(io.StringIO(text))
    except (pd.errors.ParserError, pd.errors.EmptyDataError) as e:
        raise BadInput(f"{what}: gisim printed no CSV table ({e})") from e
