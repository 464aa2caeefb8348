// gisim --version: the version, the commit and how this gisim was built.
#include "cli/commands.hpp"

#include "build_info.hpp"

namespace gisim::cli {

std::string version_number() { return build_info::kVersion; }

std::string version_text() {
  using namespace build_info;
  return std::string("gisim ") + kVersion + "\ncommit: " + kCommit + "\nbuild type: " + kBuildType +
         "\nSimGrid: " + kSimGrid + "\nMPICH: " + kMpich + "\nCUDA: " + kCuda;
}

void add_version_flag(CLI::App& app) {
  app.set_version_flag("--version", version_text, "print the version, the commit and what gisim was built with");
}

}  // namespace gisim::cli
