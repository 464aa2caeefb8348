#pragma once
// Trains of messages: how long a message that follows another on a busy link takes to arrive after
// it, as measured by the streams of `gisim calibrate-network` (sim/rank/pingpong_main.cpp) and
// fitted piecewise-linearly in the message size (frontend/calibration/train_fit.hpp). A shaped or
// slow link lets an isolated message through faster than a train: a token-bucket shaper's bucket
// fills while the link is idle, and the first message of a train drains it. The ping-pong (one
// message at a time) prices the first; these gaps price the ones behind it (rank/train_pacing.hpp).
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace gisim {

class JsonObjectReader;

// From `from_bytes` (up to the next segment's): gap = intercept_s + seconds_per_byte * bytes.
struct GapSegment {
  std::int64_t from_bytes = 0;
  double intercept_s = 0, seconds_per_byte = 0;
};

struct TrainGaps {
  // How long a message alone holds the link, from leaving to arriving (the ping-pong fit's one-way
  // time less the per-message overheads): a message asked to leave within it follows it in a train.
  std::vector<GapSegment> alone;
  std::vector<GapSegment> second;  // the second message of a train arrives this long after the first
  std::vector<GapSegment> later;   // the third and later ones, each after the one before
  bool empty() const { return alone.empty() && second.empty() && later.empty(); }
};

// The gap of a message of `bytes` from `segments`; 0 below the first segment (no pacing there).
double gap_s(const std::vector<GapSegment>& segments, std::int64_t bytes);

// {"alone": [{"from_bytes", "intercept_s", "seconds_per_byte"}, ...], "second_gap": [...], "later_gap": [...]}
nlohmann::ordered_json train_gaps_json(const TrainGaps& gaps);
// Reads that form from `block` (each list non-empty, from_bytes strictly ascending, values >= 0);
// other keys of the block are the caller's to read.
TrainGaps read_train_gaps(const JsonObjectReader& block);

}  // namespace gisim
