#pragma once
// Where gisim finds its data and its frame-cycle programs, relative to the running executable, so
// that neither the build tree nor an installed prefix bakes a path into a binary:
//   installed:  PREFIX/bin/gisim, PREFIX/libexec/gisim/gisim_cycle_*, PREFIX/share/gisim/{platforms,scenarios}
//   build tree: build/sim/gisim beside build/sim/gisim_cycle_*, build/share/gisim linking to the sources
// Environment overrides: GISIM_DATA_DIR, GISIM_CYCLE_SMPI, GISIM_CYCLE_MPICH.
#include <string>

namespace gisim {

// The folder holding the running executable.
std::string executable_directory();

// GISIM_DATA_DIR, else EXE/../share/gisim; throws InputError naming both when neither has platforms/.
std::string data_directory();

// A scenario named on the command line: `path` as given when it exists or is absolute, else the
// same relative path inside gisim's data folder when it is there (so `gisim run
// scenarios/analytic_caustic.json` works from any folder), else `path` (whose absence the loader reports).
std::string scenario_argument(const std::string& path);

// The first of `file_name` beside the executable and in EXE/../libexec/gisim that exists, else the
// latter (whose absence the caller reports).
std::string program_beside_executable(const std::string& file_name);

}  // namespace gisim
