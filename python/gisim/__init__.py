"""gisim from Python: run a scenario and read its results, over the gisim command line and its
documented file formats (pure Python; needs numpy and pandas, Debian python3-numpy python3-pandas).

    import gisim
    s = gisim.load_scenario("scenarios/analytic_point_plane.json")   # a dict, paths absolute
    s["sweep"] = {"machines": [1, 2], "photons": [10000]}
    r = gisim.run(s)                     # gisim run; results in ./results/runs/analytic_point_plane
    r.cells, r.frames                    # pandas DataFrames (cells.csv, frames.jsonl)
    m = r.photon_map(0)                  # a PhotonMap: m.position, m.power (NumPy), m.emitted
    gisim.query(m, [[0, 0, 0, 0, 1, 0]]) # irradiance at points (gisim query), a DataFrame
    gisim.load("results/runs/NAME")      # any results folder gisim wrote
    a = gisim.advise(s, fps=30, max_error=0.15, output="advice")  # gisim advise: a.answer, a.chosen

Which gisim: gisim=PATH, else GISIM, else the one installed beside the package, else the source
tree's build/sim/gisim (README.md, section Python).
"""
from ._commands import advise, output_folder, query, run, validate, version
from ._errors import BadInput, GisimError, RunFailed, UsageError
from ._locate import data_dir, find_gisim
from .photon_map import PhotonMap, estimate_irradiance, read_photon_map
from .results import Advice, Result, load, read_frames
from .scenario import load_scenario

__all__ = ["run", "validate", "advise", "Advice", "output_folder", "query", "version", "load", "load_scenario", "read_photon_map",
           "estimate_irradiance",
           "read_frames", "find_gisim", "data_dir", "Result", "PhotonMap", "GisimError", "BadInput", "UsageError",
           "RunFailed"]
__version__ = "0.1"
