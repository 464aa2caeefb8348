#pragma once
// Measures the maps the accuracy model (accuracy_model.hpp) is fitted to: per density rule, one
// 1-slave physical run of the blocking master (float wire format) at the fitted photon counts and the
// held-out one, and one compact-format run at the fitted counts for the compact factor; then the
// float maps near the target.
#include "frontend/advise/accuracy_model.hpp"
#include "frontend/advise/advise_runs.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace gisim {

struct DensityChoice {
  std::string label;  // as tables show it (density_rule_label)
  nlohmann::json density;
};

// The density rules the advisor compares: the k nearest (fixed k = 50) and a k growing with N
// (20 at 1,000 photons, exponent 1/2), the two the accuracy study measures.
std::vector<DensityChoice> advised_density_rules();

struct AccuracyPlan {
  std::vector<std::int64_t> fitted;  // photon counts the law is fitted to
  std::int64_t held_out = 0;         // and the one it is checked on
  std::int64_t reference_photons = 0;
  double tolerance = 0;  // of the held-out check, relative
  std::string platform_file;
};

// Fitted at MIN, the geometric middle and MAX; held out at three quarters of the way (log scale).
AccuracyPlan accuracy_plan(std::int64_t min, std::int64_t max, std::int64_t reference_photons, double tolerance,
                           const std::string& platform_file);

AccuracyModel measure_accuracy_model(AdviseRuns& runs, const AccuracyPlan& plan,
                                     const std::vector<DensityChoice>& rules, const Scene& scene);

// Measures each usable rule's float map around the count of `axis` the model picks for `max_error`
// (that count and its neighbours, in up to two rounds as the pick moves), so that the photons the
// answer asks for rest on measured maps rather than on the law and its margin.
void measure_near_target(AdviseRuns& runs, const AccuracyPlan& plan, const std::vector<DensityChoice>& rules,
                         const Scene& scene, const std::vector<std::int64_t>& axis, double max_error,
                         AccuracyModel& model);

}  // namespace gisim
