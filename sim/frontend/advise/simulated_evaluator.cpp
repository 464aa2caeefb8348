#include "frontend/advise/simulated_evaluator.hpp"

#include "frontend/advise/frame_bound.hpp"
#include "json_reader.hpp"

#include <filesystem>

namespace gisim {

std::vector<const DesignFacts*> advisable_designs() {
  std::vector<const DesignFacts*> out;
  for (const auto& f : design_catalogue())
    if (runs_traffic(f, "physical")) out.push_back(&f);
  return out;
}

const DesignFacts* advisable_design(const std::string& name) {
  for (const DesignFacts* f : advisable_designs())
    if (f->design == name) return f;
  return nullptr;
}

std::string configuration_stem(const SpeedQuery& q) {
  return q.design + "_" + std::to_string(q.slaves) + "_slaves_" + std::to_string(q.photons) + "_photons_" +
         q.wire_format + "_on_" + std::filesystem::path(q.platform).stem().string();
}

SimulatedEvaluator::SimulatedEvaluator(AdviseRuns& runs, double memory_limit_MiB)
    : runs_(runs), memory_limit_MiB_(memory_limit_MiB) {}

SpeedEstimate SimulatedEvaluator::estimate(const SpeedQuery& q) {
  SpeedEstimate e;
  Variant v;
  v.design = advisable_design(q.design);
  v.platform_file = q.platform;
  v.slaves = q.slaves;
  v.photons = q.photons;
  v.wire_format = q.wire_format;
  v.memory_limit_MiB = memory_limit_MiB_;
  v.name = "advise_speed";
  v.description = "gisim advise: frame time of " + q.design + " on " + std::to_string(q.slaves) + " slaves";
  v.output = runs_.shared_output();
  const std::string stem = "speed_" + std::to_string(++count_) + "_" + configuration_stem(q);
  try {
    runs_.check(scenario_variant(runs_.base(), v), stem + "_check");
  } catch (const InputError& refusal) {
    e.refused = refusal.what();
    if (e.refused.find("memory_limit_per_rank_MiB") != std::string::npos)
      e.bound = "memory (a slave's share outgrows the per-rank limit)";
    return e;
  }
  if (q.photons >= kSampledFromPhotons && runs_traffic(*v.design, "sampled")) {
    v.traffic = "sampled";
    v.sample_fraction = kSampledFraction;
    e.model_error_bound = kSampledFrameTimeBound;
  }
  e.traffic = v.traffic;
  try {
    const ScenarioResult r = runs_.run(scenario_variant(runs_.base(), v), stem);
    if (r.cells.empty()) throw std::runtime_error("the run recorded no cell");
    e.frame_ms = r.cells.front().mean_ms;
    e.bound = frame_bound(r.frames, runs_.base().bounce_limit).text;
  } catch (const std::exception& failure) {
    e.refused = std::string("the run failed: ") + failure.what();
  }
  return e;
}

}  // namespace gisim
