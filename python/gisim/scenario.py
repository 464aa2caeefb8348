"""Scenarios as Python dicts: read from a file with their paths made absolute, and written to a
file gisim can read (the keys that name files are relative to the scenario file, scenarios/README.md)."""
import copy
import json
import os
import tempfile

from ._errors import BadInput
from ._locate import data_dir

# The keys whose values are paths relative to the scenario file (scenarios/README.md).
PATH_KEYS = (("platform",), ("scene",), ("devices", "master"), ("devices", "slave"), ("compare", "table5_fps"),
             ("compare", "table6_ms"), ("outputs", "irradiance_points"), ("output",))


def _resolve_paths(doc, base, where):
    out = copy.deepcopy(doc)
    for key in PATH_KEYS:
        parent = out
        for k in key[:-1]:
            parent = parent.get(k) if isinstance(parent, dict) else None
        if not isinstance(parent, dict) or key[-1] not in parent:
            continue
        value = parent[key[-1]]
        if not isinstance(value, (str, os.PathLike)):
            raise BadInput(f"{where}: {'.'.join(key)}: expected a path (a string), got {type(value).__name__}")
        parent[key[-1]] = os.path.normpath(os.path.join(base, os.fspath(value)))
    return out


def scenario_path(path, gisim=None):
    """A scenario file as gisim finds it: the path as given where it exists, else (relative) in
    gisim's data folder, so "scenarios/analytic_caustic.json" names the shipped one anywhere."""
    path = os.fspath(path)
    if os.path.isabs(path) or os.path.lexists(path):
        return path
    try:
        shipped = os.path.join(data_dir(gisim), path)
    except BadInput:
        return path
    return shipped if os.path.exists(shipped) else path


def load_scenario(path, gisim=None):
    """The scenario file as a dict whose file paths are absolute, so it can be changed and run from
    anywhere. BadInput naming the file when it is missing or not a JSON object."""
    path = scenario_path(path, gisim)
    try:
        with open(path) as f:
            doc = json.load(f)
    except OSError as e:
        raise BadInput(f"{path}: cannot read the scenario ({e.strerror})") from e
    except json.JSONDecodeError as e:
        raise BadInput(f"{path}: line {e.lineno}: not JSON ({e.msg})") from e
    if not isinstance(doc, dict):
        raise BadInput(f"{path}: a scenario is a JSON object, got {type(doc).__name__}")
    return _resolve_paths(doc, os.path.dirname(os.path.abspath(path)), path)


class ScenarioFile:
    """A context manager giving the path of a scenario gisim can read: a file path as is (looked up
    in the data folder as gisim does), or a dict written to a temporary file, its relative paths
    taken relative to `relative_to` (default: the current folder)."""

    def __init__(self, scenario, relative_to=None, gisim=None):
        self._dir = None
        if isinstance(scenario, dict):
            if not isinstance(scenario.get("name"), str):
                raise BadInput("scenario dict: name: required, a string")
            doc = _resolve_paths(scenario, os.path.abspath(relative_to or os.getcwd()), "scenario dict")
            self._dir = tempfile.TemporaryDirectory(prefix="gisim-scenario-")
            self.path = os.path.join(self._dir.name, f"{doc['name']}.json")
            with open(self.path, "w") as f:
                json.dump(doc, f, indent=1)
        elif isinstance(scenario, (str, os.PathLike)):
            self.path = scenario_path(scenario, gisim)
        else:
            raise BadInput(f"scenario: a dict or a file path, got {type(scenario).__name__}")

    def __enter__(self):
        return self.path

    def __exit__(self, *exc):
        if self._dir:
            self._dir.cleanup()
