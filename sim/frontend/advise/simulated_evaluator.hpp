#pragma once
// The advisor's frame times from the simulator: each configuration is checked as the physical
// cycle would run it (so a slave share over the memory limit is refused as `gisim run` would refuse
// it), then run with the cheapest traffic model whose measured error is small enough: the sampled
// model from kSampledFromPhotons photons on, where results/accuracy/README.md measures its error
// against the physical cycle on the shipped physical scenes (kSampledFrameTimeBound), the physical
// cycle below that, where the sample's error grows and the physical cycle is cheap anyway.
#include "frontend/advise/advise_runs.hpp"
#include "frontend/advise/advise_search.hpp"

namespace gisim {

constexpr std::int64_t kSampledFromPhotons = 1000000;
constexpr double kSampledFraction = 0.1;
constexpr double kSampledFrameTimeBound = 0.004;  // relative, results/accuracy/traffic_models.csv

// The designs the advisor can choose from: those that run the physical cycle, by results name.
std::vector<const DesignFacts*> advisable_designs();
const DesignFacts* advisable_design(const std::string& name);  // nullptr when none has that name

class SimulatedEvaluator : public SpeedEvaluator {
 public:
  SimulatedEvaluator(AdviseRuns& runs, double memory_limit_MiB);
  SpeedEstimate estimate(const SpeedQuery& query) override;

 private:
  AdviseRuns& runs_;
  double memory_limit_MiB_ = 0;
  int count_ = 0;
};

// A name for a configuration's files: design_S_slaves_N_photons_WIRE_on_PLATFORM.
std::string configuration_stem(const SpeedQuery& q);

}  // namespace gisim
