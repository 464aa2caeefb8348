"""How every gisim tool finds gisim, in this order:
  1. --gisim PATH, where a tool has the option;
  2. the GISIM environment variable;
  3. the gisim installed beside the tool: a tool in PREFIX/share/gisim/tools runs PREFIX/bin/gisim;
  4. build/sim/gisim of the source tree the tool is in (what ./run.sh and tools/build.sh build).
A path given (1, 2) that is not an executable file is an error, not a reason to look further; none
found ends the tool with exit 2, naming every place tried.

Shell tools use the same rules through tools/lib/locate_gisim.sh, which runs this file:
  python3 locate.py [--tool NAME]   prints the path, or the error and exit 2
"""
import os
import sys

if __package__ in (None, ""):  # run as a script by tools/lib/locate_gisim.sh
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from gisim_tools.cli import EXIT_BAD_INPUT, fail  # noqa: E402

TOOLS_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# The folder above tools/: the source tree, or PREFIX/share/gisim of an install. Both hold platforms/
# and scenarios/, which tools read from here.
DATA_ROOT = os.path.dirname(TOOLS_DIR)


def installed():
    """True when the tools are an install's PREFIX/share/gisim/tools."""
    share, gisim = os.path.split(DATA_ROOT)
    return gisim == "gisim" and os.path.basename(share) == "share"


def candidates():
    """(where, path) in the order tried after --gisim and GISIM."""
    if installed():
        return [("installed beside the tool", os.path.normpath(os.path.join(DATA_ROOT, "..", "..", "bin", "gisim")))]
    return [("the source tree's build", os.path.join(DATA_ROOT, "build", "sim", "gisim"))]


def executable(path):
    return os.path.isfile(path) and os.access(path, os.X_OK)


def find_gisim(override=None, option="--gisim"):
    """The gisim to run (an absolute path), or the tool ends with exit 2 saying what was tried."""
    for given, value in ((option, override), ("GISIM", os.environ.get("GISIM"))):
        if value:
            if not executable(value):
                fail(f"{given}={value}: not an executable file")
            return os.path.abspath(value)
    tried = []
    for where, path in candidates():
        if executable(path):
            return path
        tried.append(f"{path} ({where})")
    fail("no gisim found; tried: " + (f"{option} (not given), " if option else "") + "GISIM (not set), " +
         ", ".join(tried) + ". Build it (./run.sh or tools/build.sh), or name one: GISIM=PATH" +
         (f" or {option} PATH" if option else ""), EXIT_BAD_INPUT)


def main():
    from gisim_tools.cli import ToolParser
    ap = ToolParser(description=__doc__)
    ap.add_argument("--tool", default="locate.py", help="the tool asking, named in an error")
    args = ap.parse_args()
    sys.argv[0] = args.tool
    print(find_gisim(option=None))


if __name__ == "__main__":
    main()
