"""Which gisim the package runs, by the rules every gisim tool follows (tools/gisim_tools/locate.py):
  1. the path given to a function (gisim=PATH);
  2. the GISIM environment variable;
  3. the gisim installed beside the package: PREFIX/share/gisim/python/gisim runs PREFIX/bin/gisim;
  4. build/sim/gisim of the source tree the package is in (python/gisim runs ../build/sim/gisim).
A path given (1, 2) that is not an executable file is an error, not a reason to look further."""
import os

from ._errors import BadInput

PACKAGE_DIR = os.path.dirname(os.path.abspath(__file__))
# python/ of the source tree, or PREFIX/share/gisim/python of an install
_ROOT = os.path.dirname(os.path.dirname(PACKAGE_DIR))


def _installed():
    share, gisim = os.path.split(_ROOT)
    return gisim == "gisim" and os.path.basename(share) == "share"


def candidates():
    """(where, path) tried after an explicit path and GISIM."""
    if _installed():
        return [("installed beside the package", os.path.normpath(os.path.join(_ROOT, "..", "..", "bin", "gisim")))]
    return [("the source tree's build", os.path.join(_ROOT, "build", "sim", "gisim"))]


def _executable(path):
    return os.path.isfile(path) and os.access(path, os.X_OK)


def find_gisim(path=None):
    """The gisim executable to run (an absolute path); BadInput naming every place tried if none."""
    for given, value in (("gisim", path), ("GISIM", os.environ.get("GISIM"))):
        if value:
            if not _executable(value):
                raise BadInput(f"{given}={value}: not an executable file")
            return os.path.abspath(value)
    tried = []
    for where, candidate in candidates():
        if _executable(candidate):
            return candidate
        tried.append(f"{candidate} ({where})")
    raise BadInput("no gisim found; tried: gisim= (not given), GISIM (not set), " + ", ".join(tried) +
                   ". Build it (./run.sh or tools/build.sh), or name one: GISIM=PATH or gisim=PATH")


def data_dir(gisim=None):
    """gisim's data folder (platforms/, scenarios/), as gisim finds it: GISIM_DATA_DIR, else
    ../share/gisim beside the executable (the build tree links it to the sources)."""
    env = os.environ.get("GISIM_DATA_DIR")
    if env:
        if not os.path.isdir(os.path.join(env, "platforms")):
            raise BadInput(f"GISIM_DATA_DIR={env}: no platforms/ folder there")
        return env
    exe = os.path.realpath(find_gisim(gisim))
    beside = os.path.normpath(os.path.join(os.path.dirname(exe), "..", "share", "gisim"))
    if not os.path.isdir(os.path.join(beside, "platforms")):
        # the source tree's build/sim/gisim: build/share/gisim links to the sources
        beside = os.path.normpath(os.path.join(os.path.dirname(exe), "..", "..", "share", "gisim"))
    if not os.path.isdir(os.path.join(beside, "platforms")):
        raise BadInput(f"{exe}: gisim's data (platforms/, scenarios/) is not beside it; set GISIM_DATA_DIR")
    return beside
