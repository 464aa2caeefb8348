#pragma once
// Scaling analysis of a sweep: per photon count, speedup and parallel efficiency against one slave
// (or, where the sweep has no 1-slave cell, against its fewest slaves, named in every row), the
// optimum slave count, and Amdahl's and Gustafson's laws fitted to the speedups with their serial
// fractions (least squares through the origin, GSL). Times are mean frame times on the cells' clock.
#include "frontend/analysis/cell_summary.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace gisim {

struct ScalingPoint {
  std::int64_t photons = 0;
  int slaves = 0;
  int baseline_slaves = 0;  // the speedup's reference: 1 where the sweep has a 1-slave cell
  std::string clock;        // of mean_frame_ms
  double mean_frame_ms = 0;
  double speedup = 0;     // T(baseline) / T(slaves)
  double efficiency = 0;  // speedup / (slaves / baseline_slaves)
  double karp_flatt = 0;  // experimentally determined serial fraction; NaN at the baseline itself
};

// A fit needs at least this many slave counts beyond the baseline: with fewer, one free parameter
// meets every point (a single point gives rms error 0) and the fraction says nothing.
constexpr int kMinFitPoints = 3;

// A serial fraction fitted over the points of one photon count beyond the baseline. Reported only
// where it means something: with at least kMinFitPoints points and inside [0, 1]; otherwise the
// figures are NaN and `verdict` says why.
struct SerialFractionFit {
  double serial_fraction = 0;     // NaN unless the law applies
  double standard_error = 0;      // of serial_fraction, from the fit's residuals
  double rms_relative_error = 0;  // of the model's speedups against the measured ones
  std::string verdict;            // "fitted", "too few points (...)" or "the law does not apply (...)"
  bool applies() const { return verdict == "fitted"; }
};

struct PhotonCountScaling {
  std::int64_t photons = 0;
  int baseline_slaves = 0;
  std::string clock;
  int optimum_slaves = 0;  // the fastest cell (fewest slaves on a tie)
  double optimum_mean_frame_ms = 0;
  double optimum_speedup = 0;
  int points = 0;  // slave counts beyond the baseline that the fits used
  // Amdahl (fixed problem): T(r)/T(1) = s + (1 - s)/r, r = slaves / baseline_slaves.
  SerialFractionFit amdahl;
  // Gustafson (scaled speedup): S(r) = r - s (r - 1), read on the same measured speedups.
  SerialFractionFit gustafson;
};

struct ScalingAnalysis {
  std::vector<ScalingPoint> points;        // photons-major, slaves ascending
  std::vector<PhotonCountScaling> counts;  // one per photon count, ascending
};

ScalingAnalysis analyse_scaling(const std::vector<CellSummary>& cells);

// results: scaling.csv (a row per photon count and slave count, with `speedup` and `efficiency`)
// and scaling_fits.csv (a row per photon count: optimum, Amdahl and Gustafson serial fractions).
// A figure that does not exist (NaN) is an empty field, so a spreadsheet shows an empty cell; each
// law's `_fit` column says why its figures are empty (too few points, or the law does not apply).
std::string scaling_csv(const ScalingAnalysis& analysis);
std::string scaling_fits_csv(const ScalingAnalysis& analysis);

}  // namespace gisim
