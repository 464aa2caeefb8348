#pragma once
// What `gisim advise` is asked, as typed on its command line, and the same checked: the targets,
// the space to search and where to write. Every refusal names its option and the allowed range
// (InputError: gisim exits 2).
#include "frontend/advise/advise_search.hpp"
#include "frontend/advise/scenario_variant.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace gisim {

struct AdviseOptions {
  std::string scenario;
  double fps = 0;                      // frames per second, simulated clock
  double max_error = 0;                // photon-map RMS relative error
  std::vector<std::string> platforms;  // names under gisim's platforms/ or files; none: the scenario's
  std::vector<std::string> designs;    // none: every design that runs the physical cycle
  int max_slaves = 64;
  std::string photons = "1000:100000";
  double memory_limit_MiB = 0;  // 0: the scenario's own, if any
  std::string minimize = "slaves";
  double wall_budget_s = 0;            // 0: none
  std::string output;                  // "" : advise_<scenario name>
  std::int64_t reference_photons = 0;  // 0: 20 x the most photons
  double fit_tolerance = 0.25;
  int verify = 3;
};

struct AdviseRequest {
  BaseScenario base;
  Targets targets;
  SearchSpace space;
  std::int64_t reference_photons = 0;
  double fit_tolerance = 0;
  int verify = 0;
  double memory_limit_MiB = 0;
  std::string output;               // checked as a results folder
  std::vector<std::string> inputs;  // every file the advice reads
};

// The photon axis of "MIN:MAX" (every count at two significant digits in the range) or
// "N1,N2,..." (those counts); InputError naming --photons.
std::vector<std::int64_t> parse_photon_space(const std::string& text);
// A platform's file: `name` itself when it is a file, else gisim's platforms/NAME.json.
std::string platform_file(const std::string& name);

AdviseRequest check_advise_options(const AdviseOptions& options);

}  // namespace gisim
