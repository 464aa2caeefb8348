#pragma once
// Error of one cell's photon map against the scene's closed form (core/analytic_irradiance.hpp), at
// the scenario's query points, under its density rule: what cells.csv and summary.json report next
// to the frame time.
//
//   rms_rel_error   sqrt(mean((E_est / E_exact − 1)²)) over the points with E_exact > 0
//   bias            mean(E_est / E_exact − 1)
//   mean_radius     mean gather radius r_k (scene units)
// Also counted, for the run's warnings: estimates whose r_k was 0 (coincident photons), and points
// whose gather disc reaches past an open edge (less than 95 % of it on the surface).
#include "frontend/input/accuracy_spec.hpp"
#include "photon_map.hpp"
#include "scene.hpp"

#include <string>
#include <vector>

namespace gisim {

struct CellAccuracy {
  std::string reference;
  std::string density_rule;  // density_rule_label
  std::uint32_t k = 0;       // neighbours gathered (0: fixed radius)
  std::size_t points = 0;
  double rms_rel_error = 0;
  double bias = 0;
  double mean_radius = 0;
  std::size_t coincident_estimates = 0;
  std::size_t edge_points = 0;  // disc < 95 % on the surface
  double edge_bias = 0;         // mean relative error over those points (0 when none)
  bool bias_known = true;       // false for the spread across seeds (no reference to be biased against)
};

// The closed-form irradiance at a point (one channel: the lights' first); bounce_limit as the run's.
double reference_irradiance(const AccuracySpec& spec, const Scene& scene, int bounce_limit, const QueryPoint& p);

// One estimate under the rule, boundary-corrected when the rule says so.
IrradianceEstimate estimate_at(const PhotonMap& map, const Scene& scene, const DensityRule& rule, double emitted,
                               const QueryPoint& p, std::vector<Neighbour>& scratch, WorkCounters& counters);

// Against `reference` (one value per point) where given, else against the closed form.
CellAccuracy measure_accuracy(const AccuracySpec& spec, const Scene& scene, int bounce_limit, const PhotonMap& map,
                              double emitted, const std::vector<double>* reference = nullptr);

// "x,y,z,nx,ny,nz,irradiance_r,irradiance_g,irradiance_b,radius,found" rows (W per scene unit²).
// A point where every photon gathered sits on the point itself has an unbounded irradiance ("inf",
// radius 0); `unbounded_points`, when given, counts such points.
std::string irradiance_table_csv(const PhotonMap& map, const Scene* scene, const DensityRule& rule, double emitted,
                                 const std::vector<QueryPoint>& points, std::size_t* unbounded_points = nullptr);

}  // namespace gisim
