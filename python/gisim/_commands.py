"""The gisim commands the package drives: run, validate (and where a run writes), advise, query, --version."""
import os
import subprocess
import tempfile

import numpy as np
import pandas as pd

from ._errors import BadInput, error_for
from ._locate import find_gisim
from .photon_map import PhotonMap
from .results import Advice, Result, read_csv_text
from .scenario import ScenarioFile


def _gisim(args, gisim=None, cwd=None, echo=False):
    """Runs gisim ARGS; returns its stdout, or raises the exception for its exit status."""
    command = [find_gisim(gisim)] + [os.fspath(a) for a in args]
    done = subprocess.run(command, cwd=cwd, stdout=subprocess.PIPE,
                          stderr=None if echo else subprocess.PIPE, text=True)
    if done.returncode != 0:
        raise error_for(done.returncode, command, done.stderr or "")
    return done.stdout


def _run_options(output=None, shard=None, backend=None, smpi_cfg=()):
    args = []
    if output is not None:
        args += ["--output", os.path.abspath(os.fspath(output))]
    if shard is not None:
        args += ["--shard", shard if isinstance(shard, str) else f"{shard[0]}/{shard[1]}"]
    if backend is not None:
        args += ["--backend", backend]
    for cfg in smpi_cfg:
        args += ["--smpi-cfg", cfg]
    return args


def version(gisim=None):
    """`gisim --version` as a dict: {"gisim": "0.1", "commit": ..., "build type": ..., "SimGrid": ...}."""
    lines = _gisim(["--version"], gisim).splitlines()
    out = {"gisim": lines[0].split()[-1]} if lines else {}
    for line in lines[1:]:
        key, _, value = line.partition(":")
        out[key.strip()] = value.strip()
    return out


def validate(scenario, output=None, shard=None, backend=None, smpi_cfg=(), relative_to=None, gisim=None):
    """Checks a scenario (a dict or a file) as `gisim run` would, running nothing; returns what
    gisim printed. BadInput (file, key path and allowed range named) when it is not valid."""
    with ScenarioFile(scenario, relative_to, gisim) as path:
        return _gisim(["validate", path] + _run_options(None, shard, backend, smpi_cfg), gisim)


def output_folder(scenario, output=None, shard=None, relative_to=None, gisim=None):
    """The folder `run` would write for these arguments (`gisim validate --print-output`): the
    absolute path, honouring `output`, `shard` and the scenario's "output" key."""
    with ScenarioFile(scenario, relative_to, gisim) as path:
        return _gisim(["validate", path, "--print-output"] + _run_options(output, shard), gisim).strip()


def run(scenario, output=None, shard=None, backend=None, smpi_cfg=(), relative_to=None, progress=False, gisim=None):
    """Runs a scenario (a dict, or a file path: one not found is looked up in gisim's data folder)
    with `gisim run` and returns its Result (cells, frames, photon maps). Results go where gisim
    puts them: `output`, else the scenario's "output", else results/runs/NAME under the current
    folder. A dict's relative paths are relative to `relative_to` (default: the current folder).
    `shard`: "I/N" or (I, N), one shard's cells into its shard folder. `progress`: show gisim's
    progress lines (stderr) instead of keeping them for an error. Raises BadInput (exit 2),
    UsageError (64) or RunFailed (1, or a signal) with what gisim said."""
    with ScenarioFile(scenario, relative_to, gisim) as path:
        options = _run_options(output, shard, backend, smpi_cfg)
        folder = _gisim(["validate", path, "--print-output"] + options, gisim).strip()
        stdout = _gisim(["run", path] + options, gisim, echo=progress)
    return Result(folder, stdout)


def advise(scenario, fps, max_error, output, photons=None, designs=None, platforms=None, max_slaves=None,
           memory_limit=None, minimize=None, wall_budget=None, verify=None, reference_photons=None, relative_to=None,
           gisim=None):
    """Asks `gisim advise` which design, slaves, photons, wire format and density rule meet `fps` frames
    per second (simulated clock) at a photon-map RMS error of at most `max_error` on this scenario;
    returns the Advice folder it wrote to `output`. `photons`: "MIN:MAX" or a list of counts; `designs`,
    `platforms`: lists of names; the rest as the command's options (gisim advise --help). Raises
    BadInput (exit 2), UsageError (64) or RunFailed (1: every checked configuration missed)."""
    args = ["--fps", repr(float(fps)), "--max-error", repr(float(max_error)),
            "--output", os.path.abspath(os.fspath(output))]
    if photons is not None:
        args += ["--photons", photons if isinstance(photons, str) else ",".join(str(int(n)) for n in photons)]
    for option, names in (("--designs", designs), ("--platforms", platforms)):
        if names is not None:
            args += [option, ",".join(names)]
    for option, value in (("--max-slaves", max_slaves), ("--memory-limit", memory_limit), ("--minimize", minimize),
                          ("--wall-budget", wall_budget), ("--verify", verify),
                          ("--reference-photons", reference_photons)):
        if value is not None:
            args += [option, str(value)]
    with ScenarioFile(scenario, relative_to, gisim) as path:
        stdout = _gisim(["advise", path] + args, gisim)
    advice = Advice(args[args.index("--output") + 1])
    advice.stdout = stdout
    return advice


def _points_table(points):
    """points as the CSV gisim query reads (x,y,z,nx,ny,nz): an (N, 6) array, a DataFrame with those
    columns, or ((N, 3) positions, (N, 3) or (3,) normals)."""
    if isinstance(points, pd.DataFrame):
        missing = [c for c in ("x", "y", "z", "nx", "ny", "nz") if c not in points.columns]
        if missing:
            raise BadInput(f"points: the DataFrame lacks the columns {missing} (x,y,z,nx,ny,nz)")
        table = points[["x", "y", "z", "nx", "ny", "nz"]].to_numpy(dtype=np.float64)
    elif isinstance(points, tuple) and len(points) == 2:
        position = np.asarray(points[0], dtype=np.float64).reshape(-1, 3)
        normal = np.broadcast_to(np.asarray(points[1], dtype=np.float64), position.shape)
        table = np.hstack([position, normal])
    else:
        table = np.asarray(points, dtype=np.float64)
    if table.ndim != 2 or table.shape[1] != 6 or len(table) == 0:
        raise BadInput(f"points: expected N >= 1 rows of x,y,z,nx,ny,nz, got an array of shape {table.shape}")
    return table


def query(photon_map, points, k=None, radius=None, scene=None, photons=None, gisim=None):
    """The irradiance a photon map estimates at points (`gisim query`), as a DataFrame with the
    columns x,y,z,nx,ny,nz,irradiance_r,irradiance_g,irradiance_b,radius,found (W per scene unit
    squared). photon_map: a .hits path or a PhotonMap read from one; points: an (N, 6) array
    x,y,z,nx,ny,nz, a DataFrame with those columns, a (positions, normals) pair or a CSV file path;
    k nearest photons (default 50) or a fixed `radius`; `scene` clips gather discs to its surfaces."""
    map_path = photon_map.path if isinstance(photon_map, PhotonMap) else os.fspath(photon_map)
    if map_path is None:
        raise BadInput("photon_map: a PhotonMap not read from a file; gisim query reads a .hits file")
    args = ["query", map_path]
    for option, value in (("--k", k), ("--radius", radius), ("--scene", scene), ("--photons", photons)):
        if value is not None:
            args += [option, str(value)]
    with tempfile.TemporaryDirectory(prefix="gisim-query-") as scratch:
        if isinstance(points, (str, os.PathLike)):
            points_file = os.fspath(points)
        else:
            points_file = os.path.join(scratch, "points.csv")
            np.savetxt(points_file, _points_table(points), delimiter=",", header="x,y,z,nx,ny,nz", comments="",
                       fmt="%.9g")
        return read_csv_text(_gisim(args + ["--points", points_file], gisim), "gisim query")
