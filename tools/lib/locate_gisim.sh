# Sourced by the shell tools: locate_gisim TOOL prints the gisim to run, found as every tool finds it
# (GISIM, else the install's PREFIX/bin/gisim, else the source tree's build/sim/gisim;
# tools/gisim_tools/locate.py holds the rules), or prints why not and returns 2.
locate_gisim() {
  local lib
  lib=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
  python3 "$lib/../gisim_tools/locate.py" --tool "$1"
}
