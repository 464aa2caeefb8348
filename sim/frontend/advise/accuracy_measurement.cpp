#include "frontend/advise/accuracy_measurement.hpp"

#include "frontend/advise/advise_search.hpp"
#include "frontend/advise/simulated_evaluator.hpp"
#include "json_reader.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace gisim {

std::vector<DensityChoice> advised_density_rules() {
  return {
      {"fixed_k(50)", {{"rule", "fixed_k"}, {"k", 50}}},
      {"growing_k(20@1000^0.5)", {{"rule", "growing_k"}, {"k", 20}, {"reference_photons", 1000}, {"exponent", 0.5}}}};
}

namespace {

std::int64_t at_log_fraction(std::int64_t min, std::int64_t max, double fraction) {
  const double n = std::exp(std::log(double(min)) + fraction * (std::log(double(max)) - std::log(double(min))));
  return std::clamp(round_up_photons(std::int64_t(std::llround(n))), min, max);
}

// The map errors of one run's cells, in photon order.
std::vector<ErrorSample> measured_errors(const ScenarioResult& r, const std::string& what) {
  std::vector<ErrorSample> out;
  for (const auto& c : r.cells) {
    if (!c.accuracy || c.accuracy->points == 0)
      throw InputError("gisim advise: " + what + ": the run measured no map error");
    out.push_back({c.photons, c.accuracy->rms_rel_error});
  }
  return out;
}

}  // namespace

AccuracyPlan accuracy_plan(std::int64_t min, std::int64_t max, std::int64_t reference_photons, double tolerance,
                           const std::string& platform_file) {
  AccuracyPlan p;
  p.fitted = {min, at_log_fraction(min, max, 0.5), max};
  p.fitted.erase(std::unique(p.fitted.begin(), p.fitted.end()), p.fitted.end());
  p.held_out = at_log_fraction(min, max, 0.75);
  p.reference_photons = reference_photons;
  p.tolerance = tolerance;
  p.platform_file = platform_file;
  return p;
}

namespace {

// The 1-slave blocking master measuring its map under `rule`.
Variant map_variant(const AdviseRuns& runs, const AccuracyPlan& plan, const DensityChoice& rule, const Scene& scene) {
  Variant v;
  v.design = advisable_design("master_blocking");
  v.platform_file = plan.platform_file;
  v.slaves = 1;
  v.accuracy = accuracy_object(runs.base(), scene, plan.reference_photons, rule.density);
  v.name = "advise_accuracy";
  v.description = "gisim advise: photon-map error against photons, " + rule.label;
  v.output = runs.shared_output();
  return v;
}

}  // namespace

AccuracyModel measure_accuracy_model(AdviseRuns& runs, const AccuracyPlan& plan,
                                     const std::vector<DensityChoice>& rules, const Scene& scene) {
  std::vector<RuleErrorModel> models;
  for (const DensityChoice& rule : rules) {
    Variant v = map_variant(runs, plan, rule, scene);
    nlohmann::ordered_json doc = scenario_variant(runs.base(), v);
    std::vector<std::int64_t> counts = plan.fitted;
    counts.push_back(plan.held_out);
    std::sort(counts.begin(), counts.end());
    counts.erase(std::unique(counts.begin(), counts.end()), counts.end());
    doc["sweep"]["photons"] = counts;
    const std::vector<ErrorSample> measured =
        measured_errors(runs.measure_maps(doc, "accuracy_" + rule.density.value("rule", std::string())), rule.label);
    RuleErrorModel m;
    m.rule = rule.label;
    ErrorSample held_out;
    for (const auto& s : measured) {
      if (s.photons == plan.held_out) held_out = s;
      if (std::find(plan.fitted.begin(), plan.fitted.end(), s.photons) != plan.fitted.end()) m.fitted.push_back(s);
    }
    m.law = fit_power_law(m.fitted);
    m.held_out = check_held_out(m.law, held_out, plan.tolerance);
    m.measured = measured;

    v.wire_format = "compact";
    nlohmann::ordered_json compact = scenario_variant(runs.base(), v);
    compact["sweep"]["photons"] = plan.fitted;
    set_compact_factor(
        m, measured,
        measured_errors(runs.measure_maps(compact, "accuracy_compact_" + rule.density.value("rule", std::string())),
                        rule.label));
    m.measured_compact = m.compact_samples;
    models.push_back(m);
  }
  return AccuracyModel(std::move(models));
}

void measure_near_target(AdviseRuns& runs, const AccuracyPlan& plan, const std::vector<DensityChoice>& rules,
                         const Scene& scene, const std::vector<std::int64_t>& axis, double max_error,
                         AccuracyModel& model) {
  constexpr int kRounds = 2;
  const std::vector<std::string> usable = model.usable_rules();
  for (const DensityChoice& rule : rules) {
    if (std::find(usable.begin(), usable.end(), rule.label) == usable.end()) continue;
    for (const std::string wire : {"float", "compact"}) {
      for (int round = 0; round < kRounds; ++round) {
        const auto fewest = model.fewest_on_axis(rule.label, wire, max_error, axis);
        const std::size_t at = fewest ? *fewest : axis.size() - 1;
        const RuleErrorModel& known = std::as_const(model).rule_model(rule.label);
        std::vector<std::int64_t> counts;
        for (std::size_t j = at == 0 ? 0 : at - 1; j <= at + 1 && j < axis.size(); ++j)
          if (!measured_error(known, wire, axis[j])) counts.push_back(axis[j]);
        if (counts.empty()) break;
        Variant v = map_variant(runs, plan, rule, scene);
        v.wire_format = wire;
        nlohmann::ordered_json doc = scenario_variant(runs.base(), v);
        doc["sweep"]["photons"] = counts;
        const std::string stem =
            "near_target_" + rule.density.value("rule", std::string()) + "_" + wire + "_" + std::to_string(round);
        for (const ErrorSample& map : measured_errors(runs.measure_maps(doc, stem), rule.label))
          model.add_measured(rule.label, wire, map);
      }
    }
  }
}

}  // namespace gisim
