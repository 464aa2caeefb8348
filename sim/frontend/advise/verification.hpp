#pragma once
// The advisor's answer checked by full runs: each of the top configurations run again with the
// physical cycle, its frame rate and its map's error measured, against what the search predicted.
#include "frontend/advise/accuracy_measurement.hpp"
#include "frontend/advise/advise_runs.hpp"
#include "frontend/advise/advise_search.hpp"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace gisim {

struct Verification {
  Candidate candidate;
  double verified_fps = 0;    // physical cycle, simulated clock
  double verified_error = 0;  // measured RMS relative error of its map
  bool meets_targets = false;
  std::string problem;                    // the run failed: why ("" otherwise)
  double fps_prediction_error() const;    // predicted / verified - 1
  double error_prediction_error() const;  // predicted / verified - 1
};

// The scenario that runs `c` as it is: the physical cycle, and its map measured.
nlohmann::ordered_json chosen_scenario(const AdviseRuns& runs, const Candidate& c, const Scene& scene,
                                       std::int64_t reference_photons, double memory_limit_MiB,
                                       const std::string& output);

std::vector<Verification> verify_candidates(AdviseRuns& runs, const std::vector<Candidate>& top, const Targets& targets,
                                            const Scene& scene, std::int64_t reference_photons,
                                            double memory_limit_MiB);

}  // namespace gisim
