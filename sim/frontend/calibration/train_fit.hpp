#pragma once
// The streams of `gisim calibrate-network` fitted: per message size, how long a message that
// follows another on a busy link arrives after it (common/train_gaps.hpp), one way (what the
// platform's pacing uses: sim/rank/train_pacing.hpp) and both ways at once (reported beside it).
// Each gap is fitted piecewise-linearly in the size, as the ping-pong's one-way times are
// (segment_fit.hpp). The report sets both fits against the streams, size by size: the ping-pong
// fit alone prices a message behind another at its marginal time on a shared link,
// s / (B bw_factor(s)); the stream fit at its fitted gap.
#include "common/train_gaps.hpp"
#include "frontend/calibration/network_fit.hpp"

#include <cstdint>
#include <string>

namespace gisim {

struct TrainFit {
  TrainGaps one_way;
  TrainGaps both_ways;
};

// Both directions' gaps fitted on m's streams; their `alone` segments are the ping-pong fit's
// one-way time less its overheads, L lat_factor(s) + s / (B bw_factor(s)). Throws InputError naming
// the measurement file where it has fewer stream sizes than one segment needs.
TrainFit fit_trains(const PingPongMeasurement& m, const NetworkFit& pingpong);

// The gap the ping-pong's platform alone gives a message behind another of `bytes` (see above).
double pingpong_fit_gap_s(const NetworkFit& fit, std::int64_t bytes);

// The streams' section of the fit report: the fitted segments and, per size, measured gaps against
// both fits with their relative residuals.
std::string train_fit_report_markdown(const TrainFit& trains, const NetworkFit& pingpong, const PingPongMeasurement& m);

}  // namespace gisim
