#include "frontend/advise/verification.hpp"

#include "frontend/advise/simulated_evaluator.hpp"
#include "json_reader.hpp"

#include <stdexcept>

namespace gisim {

double Verification::fps_prediction_error() const {
  return verified_fps > 0 ? candidate.fps() / verified_fps - 1 : 0.0;
}

double Verification::error_prediction_error() const {
  return verified_error > 0 ? candidate.predicted_error / verified_error - 1 : 0.0;
}

namespace {

const nlohmann::json& density_of(const std::string& label) {
  static const std::vector<DensityChoice> rules = advised_density_rules();
  for (const auto& r : rules)
    if (r.label == label) return r.density;
  throw std::logic_error("gisim advise: no density rule " + label);
}

Variant physical_variant(const AdviseRuns& runs, const Candidate& c, double memory_limit_MiB,
                         const std::string& output) {
  Variant v;
  v.design = advisable_design(c.config.design);
  v.platform_file = c.config.platform;
  v.slaves = c.config.slaves;
  v.photons = c.config.photons;
  v.wire_format = c.config.wire_format;
  v.memory_limit_MiB = memory_limit_MiB;
  v.name = "advised";
  v.description = "gisim advise's configuration for " + runs.base().name + ": " + c.config.design + " on " +
                  std::to_string(c.config.slaves) + " slaves, " + std::to_string(c.config.photons) + " photons, " +
                  c.config.wire_format + " wire format, density rule " + c.density_rule + "; physical cycle";
  v.output = output;
  return v;
}

}  // namespace

nlohmann::ordered_json chosen_scenario(const AdviseRuns& runs, const Candidate& c, const Scene& scene,
                                       std::int64_t reference_photons, double memory_limit_MiB,
                                       const std::string& output) {
  Variant v = physical_variant(runs, c, memory_limit_MiB, output);
  // A design that keeps the map on its slaves would have to gather it to measure it, which costs
  // frame time: its scenario runs as advised, without the measurement.
  if (!design_takes_key(*v.design, "gather_map"))
    v.accuracy = accuracy_object(runs.base(), scene, reference_photons, density_of(c.density_rule));
  return scenario_variant(runs.base(), v);
}

std::vector<Verification> verify_candidates(AdviseRuns& runs, const std::vector<Candidate>& top, const Targets& targets,
                                            const Scene& scene, std::int64_t reference_photons,
                                            double memory_limit_MiB) {
  std::vector<Verification> out;
  int n = 0;
  for (const Candidate& c : top) {
    Verification check;
    check.candidate = c;
    const std::string stem = "verify_" + std::to_string(++n) + "_" + configuration_stem(c.config);
    try {
      // The frame rate as advised; the error from the same configuration with its map measured,
      // gathered at the master in a second run where the design keeps it on the slaves.
      const ScenarioResult speed =
          runs.run(chosen_scenario(runs, c, scene, reference_photons, memory_limit_MiB, runs.shared_output()), stem);
      check.verified_fps = speed.cells.at(0).fps;
      const ScenarioResult* measured = &speed;
      ScenarioResult gathered;
      Variant v = physical_variant(runs, c, memory_limit_MiB, runs.shared_output());
      if (design_takes_key(*v.design, "gather_map")) {
        v.accuracy = accuracy_object(runs.base(), scene, reference_photons, density_of(c.density_rule));
        v.gather_map = true;
        gathered = runs.run(scenario_variant(runs.base(), v), stem + "_map");
        measured = &gathered;
      }
      const auto& a = measured->cells.at(0).accuracy;
      if (!a || a->points == 0) throw std::runtime_error("the run measured no map error");
      check.verified_error = a->rms_rel_error;
      check.meets_targets = check.verified_fps >= targets.fps && check.verified_error <= targets.max_error;
    } catch (const std::exception& e) {
      check.problem = e.what();
    }
    out.push_back(check);
  }
  return out;
}

}  // namespace gisim
