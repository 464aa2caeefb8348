#include "frontend/analysis/scaling_analysis.hpp"

#include "frontend/analysis/csv_table.hpp"

#include <gsl/gsl_fit.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace gisim {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Fits y = s x by least squares (gsl_fit_mul) and scores the speedups the model gives.
template <typename SpeedupOf>
SerialFractionFit fit_through_origin(const std::vector<double>& x, const std::vector<double>& y,
                                     const std::vector<double>& measured, SpeedupOf speedup_of) {
  SerialFractionFit fit{kNaN, kNaN, kNaN, ""};
  if (x.size() < std::size_t(kMinFitPoints)) {
    fit.verdict = "too few points (" + std::to_string(x.size()) + " slave counts beyond the baseline; a fit needs " +
                  std::to_string(kMinFitPoints) + ")";
    return fit;
  }
  double s = 0, variance = 0, sum_squares = 0;
  gsl_fit_mul(x.data(), 1, y.data(), 1, x.size(), &s, &variance, &sum_squares);
  if (!(s >= 0.0 && s <= 1.0)) {  // the law's serial fraction is a share of the time: no such share fits
    fit.verdict = "the law does not apply (no serial fraction from 0 to 1 fits these speedups)";
    return fit;
  }
  fit.verdict = "fitted";
  fit.serial_fraction = s;
  fit.standard_error = std::sqrt(variance);
  double sum = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double e = speedup_of(i, s) / measured[i] - 1.0;
    sum += e * e;
  }
  fit.rms_relative_error = std::sqrt(sum / double(x.size()));
  return fit;
}

}  // namespace

ScalingAnalysis analyse_scaling(const std::vector<CellSummary>& cells) {
  std::map<std::int64_t, std::vector<const CellSummary*>> by_photons;
  for (const auto& c : cells) by_photons[c.photons].push_back(&c);
  ScalingAnalysis a;
  for (auto& [photons, row] : by_photons) {
    std::sort(row.begin(), row.end(),
              [](const CellSummary* l, const CellSummary* r) { return l->machines < r->machines; });
    const CellSummary& base = *row.front();
    PhotonCountScaling count;
    count.photons = photons;
    count.baseline_slaves = base.machines;
    count.clock = base.clock;
    const CellSummary* fastest = &base;
    std::vector<double> ratio, amdahl_x, amdahl_y, gustafson_x, gustafson_y, measured;
    for (const CellSummary* c : row) {
      ScalingPoint p;
      p.photons = photons;
      p.slaves = c->machines;
      p.baseline_slaves = base.machines;
      p.clock = c->clock;
      p.mean_frame_ms = c->mean_ms;
      const double r = double(c->machines) / double(base.machines);
      p.speedup = base.mean_ms / c->mean_ms;
      p.efficiency = p.speedup / r;
      p.karp_flatt = r > 1 ? (1.0 / p.speedup - 1.0 / r) / (1.0 - 1.0 / r) : kNaN;
      a.points.push_back(p);
      if (c->mean_ms < fastest->mean_ms) fastest = c;
      if (r > 1) {
        ratio.push_back(r);
        measured.push_back(p.speedup);
        amdahl_x.push_back(1.0 - 1.0 / r);  // T/T1 - 1/r = s (1 - 1/r)
        amdahl_y.push_back(1.0 / p.speedup - 1.0 / r);
        gustafson_x.push_back(r - 1.0);  // r - S = s (r - 1)
        gustafson_y.push_back(r - p.speedup);
      }
    }
    count.optimum_slaves = fastest->machines;
    count.optimum_mean_frame_ms = fastest->mean_ms;
    count.optimum_speedup = base.mean_ms / fastest->mean_ms;
    count.points = int(ratio.size());
    count.amdahl = fit_through_origin(amdahl_x, amdahl_y, measured,
                                      [&](std::size_t i, double s) { return 1.0 / (s + (1.0 - s) / ratio[i]); });
    count.gustafson = fit_through_origin(gustafson_x, gustafson_y, measured,
                                         [&](std::size_t i, double s) { return ratio[i] - s * (ratio[i] - 1.0); });
    a.counts.push_back(count);
  }
  return a;
}

std::string scaling_csv(const ScalingAnalysis& a) {
  CsvTable t({"photons", "slaves", "baseline_slaves", "clock", "mean_frame_ms", "speedup", "efficiency",
              "karp_flatt_serial_fraction"});
  for (const auto& p : a.points) {
    t.add(p.photons).add(p.slaves).add(p.baseline_slaves).add(p.clock).add_or_empty(p.mean_frame_ms);
    t.add_or_empty(p.speedup).add_or_empty(p.efficiency).add_or_empty(p.karp_flatt).end_row();
  }
  return t.str();
}

std::string scaling_fits_csv(const ScalingAnalysis& a) {
  CsvTable t({"photons", "baseline_slaves", "clock", "optimum_slaves", "optimum_mean_frame_ms", "optimum_speedup",
              "points", "amdahl_fit", "amdahl_serial_fraction", "amdahl_serial_fraction_stderr",
              "amdahl_rms_speedup_rel_error", "gustafson_fit", "gustafson_serial_fraction",
              "gustafson_serial_fraction_stderr", "gustafson_rms_speedup_rel_error"});
  for (const auto& c : a.counts) {
    t.add(c.photons).add(c.baseline_slaves).add(c.clock).add(c.optimum_slaves);
    t.add_or_empty(c.optimum_mean_frame_ms).add_or_empty(c.optimum_speedup).add(c.points);
    t.add(c.amdahl.verdict).add_or_empty(c.amdahl.serial_fraction).add_or_empty(c.amdahl.standard_error);
    t.add_or_empty(c.amdahl.rms_relative_error).add(c.gustafson.verdict);
    t.add_or_empty(c.gustafson.serial_fraction).add_or_empty(c.gustafson.standard_error);
    t.add_or_empty(c.gustafson.rms_relative_error).end_row();
  }
  return t.str();
}

}  // namespace gisim
