#include "frontend/calibration/bucket_fit.hpp"

#include "json_reader.hpp"

#include <gsl/gsl_multifit.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

namespace gisim {

namespace {

constexpr std::size_t kMinProbeTrains = 6;
constexpr int kBurstGridPoints = 400;
constexpr double kShapedSpeedRatio = 2.0;  // line / rate at least this: a shaper
// A replayed median trip this much above the link's own time waited for tokens.
constexpr double kHeldShare = 0.02;
constexpr int kWarmupTrips = 2;        // pingpong_main.cpp: untimed trips before the timed ones
constexpr int kLateReceiverSends = 3;  // pingpong_main.cpp: late_receiver_send_s

struct HingeFit {
  double c = 0, per_byte = 0, extra_per_byte = 0, burst = 0, weighted_sse = 0;
  bool valid = false;
};

// c + a x + d max(0, x - b) by weighted least squares for one b; valid where a, d >= 0.
HingeFit fit_hinge(const std::vector<double>& x, const std::vector<double>& t, double burst) {
  const std::size_t n = x.size();
  gsl_matrix* design = gsl_matrix_alloc(n, 3);
  gsl_vector* y = gsl_vector_alloc(n);
  gsl_vector* w = gsl_vector_alloc(n);
  gsl_vector* p = gsl_vector_alloc(3);
  gsl_matrix* cov = gsl_matrix_alloc(3, 3);
  gsl_multifit_linear_workspace* work = gsl_multifit_linear_alloc(n, 3);
  for (std::size_t i = 0; i < n; ++i) {
    gsl_matrix_set(design, i, 0, 1.0);
    gsl_matrix_set(design, i, 1, x[i]);
    gsl_matrix_set(design, i, 2, std::max(0.0, x[i] - burst));
    gsl_vector_set(y, i, t[i]);
    gsl_vector_set(w, i, 1.0 / t[i]);
  }
  HingeFit f;
  f.burst = burst;
  if (gsl_multifit_wlinear(design, w, y, p, cov, &f.weighted_sse, work) == 0) {
    f.c = gsl_vector_get(p, 0);
    f.per_byte = gsl_vector_get(p, 1);
    f.extra_per_byte = gsl_vector_get(p, 2);
    f.valid = f.per_byte > 0 && f.extra_per_byte >= 0 && std::isfinite(f.weighted_sse);
  }
  gsl_multifit_linear_free(work);
  gsl_matrix_free(cov);
  gsl_vector_free(p);
  gsl_vector_free(w);
  gsl_vector_free(y);
  gsl_matrix_free(design);
  return f;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string fixed(double x, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << x;
  return s.str();
}

}  // namespace

BucketFit fit_token_bucket(const PingPongMeasurement& m) {
  const auto& trains = m.probe.trains;
  if (trains.size() < kMinProbeTrains)
    throw InputError(m.file + ": burst_probe.trains: a token-bucket fit needs at least " +
                     std::to_string(kMinProbeTrains) + " trains, has " + std::to_string(trains.size()));
  std::vector<double> x, t;
  for (const auto& train : trains) x.push_back(double(train.bytes)), t.push_back(train.time_s);
  const double largest = x.back();
  HingeFit best;
  for (int i = 0; i < kBurstGridPoints; ++i) {
    const double burst = 1024.0 * std::pow(largest / 1024.0, double(i) / double(kBurstGridPoints - 1));
    const HingeFit f = fit_hinge(x, t, burst);
    if (f.valid && (!best.valid || f.weighted_sse < best.weighted_sse)) best = f;
  }
  BucketFit out;
  if (!best.valid) {
    out.verdict = "no fit with a positive line speed and a rate at most the line's: not shaped";
    return out;
  }
  out.fixed_s = best.c;
  out.bucket.line_Bps = 1.0 / best.per_byte;
  out.bucket.rate_Bps = 1.0 / (best.per_byte + best.extra_per_byte);
  // The hinge is where a full bucket runs dry, having filled at R while it drained at the line's
  // speed (common/token_bucket.hpp): the bucket itself holds that less what it refilled.
  out.bucket.burst_bytes = best.burst * (1 - out.bucket.rate_Bps / out.bucket.line_Bps);
  double sum = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double model = best.c + best.per_byte * x[i] + best.extra_per_byte * std::max(0.0, x[i] - best.burst);
    out.model_s.push_back(model);
    sum += std::pow(model / t[i] - 1, 2);
  }
  out.relative_rms = std::sqrt(sum / double(x.size()));
  const double ratio = out.bucket.line_Bps / out.bucket.rate_Bps;
  const bool inside = best.burst < 0.75 * largest;
  out.shaped = ratio >= kShapedSpeedRatio && inside;
  out.verdict = out.shaped ? "shaped: the rate is " + fixed(ratio, 1) + " times below the line's speed"
                : !inside  ? "not shaped: no change of speed inside the probe's trains"
                           : "not shaped: the rate is within " + fixed(kShapedSpeedRatio, 0) +
                                " times the line's speed (" + fixed(ratio, 2) + ")";
  if (out.shaped && out.bucket.burst_bytes > out.bucket.rate_Bps * m.probe.pause_s)
    out.verdict += "; the probe's pause refills at most " + fixed(out.bucket.rate_Bps * m.probe.pause_s, 0) +
                   " B, less than the burst: the bucket may be larger than fitted";
  return out;
}

UnshapedPingPong without_shaper(const PingPongMeasurement& m, const TokenBucket& bucket) {
  UnshapedPingPong out{m, {}};
  BucketState there, back;
  double now = 0;
  bool have_base = false;
  double base_bytes = 0, base_s = 0;
  for (auto& size : out.measurement.sizes) {
    const double s = double(size.bytes);
    const double line_s = have_base ? base_s + (s - base_bytes) / bucket.line_Bps : size.one_way_s;
    const double own_s = std::min(size.one_way_s, line_s);
    std::vector<double> trips;
    for (int k = 0; k < kWarmupTrips + size.round_trips; ++k) {
      const double hold_there = there.take(bucket, now, size.bytes);
      now += hold_there + own_s;
      const double hold_back = back.take(bucket, now, size.bytes);
      now += hold_back + own_s;
      if (k >= kWarmupTrips) trips.push_back(own_s + 0.5 * (hold_there + hold_back));
    }
    for (int k = 0; k < kLateReceiverSends; ++k) {
      now += m.receiver_delay_s;
      now += there.take(bucket, now, size.bytes) + own_s;
    }
    if (median(trips) > own_s * (1 + kHeldShare)) {
      out.replaced.push_back(size.bytes);
      size.one_way_s = size.one_way_q25_s = size.one_way_q75_s = line_s;
    } else {
      have_base = true;
      base_bytes = s;
      base_s = size.one_way_s;
    }
  }
  return out;
}

std::string bucket_fit_report_markdown(const BucketFit& fit, const PingPongMeasurement& m,
                                       const std::vector<std::int64_t>& replaced) {
  std::ostringstream md;
  md << "## Burst probe: a token-bucket shaper\n\n"
     << "Trains of " << m.probe.message_bytes << "-byte messages one way, each after "
     << fixed(m.probe.pause_s * 1e3, 0) << " ms idle (medians of " << m.probe.windows
     << " windows, wall clock). Model: T(x) = c + x / line + "
     << "max(0, x - b) (1 / R - 1 / line).\n\n"
     << "| parameter | value |\n|---|---:|\n"
     << "| c (first byte and acknowledgement) | " << fixed(fit.fixed_s * 1e6, 2) << " us |\n"
     << "| line speed | " << fixed(fit.bucket.line_Bps / 1e6, 1) << " MB/s |\n"
     << "| rate R | " << fixed(fit.bucket.rate_Bps / 1e6, 1) << " MB/s |\n"
     << "| b, where a full bucket runs dry | "
     << fixed(fit.bucket.burst_bytes * fit.bucket.line_Bps / (fit.bucket.line_Bps - fit.bucket.rate_Bps), 0) << " B |\n"
     << "| bucket size (burst) | " << fixed(fit.bucket.burst_bytes, 0) << " B |\n"
     << "| relative rms residual | " << fixed(100 * fit.relative_rms, 1) << "% |\n\n"
     << "Verdict: " << fit.verdict << ".\n\n"
     << "| train bytes | measured (us) | fit (us) | error |\n|---:|---:|---:|---:|\n";
  for (std::size_t i = 0; i < m.probe.trains.size(); ++i) {
    const double measured = m.probe.trains[i].time_s, model = fit.model_s.at(i);
    md << "| " << m.probe.trains[i].bytes << " | " << fixed(measured * 1e6, 1) << " | " << fixed(model * 1e6, 1)
       << " | " << fixed(100 * (model / measured - 1), 1) << "% |\n";
  }
  if (fit.shaped) {
    md << "\nPing-pong sizes the replayed buckets held (their one-way time replaced by the line's): ";
    if (replaced.empty()) md << "none";
    for (std::size_t i = 0; i < replaced.size(); ++i) md << (i ? ", " : "") << replaced[i];
    md << ". The platform's link is the line; its `token_bucket` block paces it.\n";
  }
  return md.str();
}

}  // namespace gisim
