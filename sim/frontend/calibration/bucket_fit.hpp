#pragma once
// A token-bucket shaper found in the burst probe of `gisim calibrate-network`
// (sim/rank/pingpong_main.cpp), and the ping-pong as the link without it would have measured it.
//
// A train of x bytes after a pause that refilled the bucket takes
//     T(x) = c + x / line + max(0, x - b) (1 / R - 1 / line)
// (c: the first byte and the acknowledgement; the burst b passes at the line's speed, the rest at
// the rate R; b is the bucket's size plus what it refills while a burst drains at the line's speed,
// b = burst line / (line - R)). Fitted by weighted least squares (weights 1 / T: the long trains set the rate, the
// short ones the line) for each b of a log-spaced grid, the best b kept. A link is shaped where the
// rate is at most half the line's speed and the burst lies inside the probe's range.
//
// The ping-pong on a shaped link measures a steady state that depends on its own rhythm (a message
// finds the tokens refilled during the reply), so its sizes are replayed through the fitted buckets,
// one per direction, in the ping-pong's order (2 warm-up trips, the timed ones, the 3 sends to a late
// receiver), each trip's own time the link's without its shaper. A size whose replayed median trip
// waits for tokens is replaced by the line's time from the last size that did not:
// t(s) = t(s0) + (s - s0) / line. The platform's link is then the line, and the bucket paces it
// (common/token_bucket.hpp).
#include "common/token_bucket.hpp"
#include "frontend/calibration/network_fit.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace gisim {

struct BucketFit {
  bool shaped = false;
  TokenBucket bucket;           // the fit, shaped or not
  double fixed_s = 0;           // c
  double relative_rms = 0;      // of the fit over the probe's trains
  std::string verdict;          // why shaped or not, in words
  std::vector<double> model_s;  // per probe train, the fit's time
};

// Throws InputError naming the measurement where its probe has fewer than 6 trains.
BucketFit fit_token_bucket(const PingPongMeasurement& m);

struct UnshapedPingPong {
  PingPongMeasurement measurement;     // sizes replaced where the shaper held them
  std::vector<std::int64_t> replaced;  // those sizes
};
UnshapedPingPong without_shaper(const PingPongMeasurement& m, const TokenBucket& bucket);

// The report's section: the fit, per train measured against fitted, and where shaped the sizes
// without_shaper replaced.
std::string bucket_fit_report_markdown(const BucketFit& fit, const PingPongMeasurement& m,
                                       const std::vector<std::int64_t>& replaced);

}  // namespace gisim
