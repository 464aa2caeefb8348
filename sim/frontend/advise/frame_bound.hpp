#pragma once
// What bounds a cell's frame time, read from its frames' per-rank breakdown (frames.jsonl's
// rank_times): the master's link (its sends and receives), the master's compute, the busiest
// slave's compute, or the slaves' own traffic (hand-off rounds where photons cross leaves in more
// rounds than bounces).
#include "common/frame_record.hpp"

#include <string>
#include <vector>

namespace gisim {

struct FrameBound {
  std::string kind;  // "master link", "master compute", "slave compute", "hand-off rounds", "slave links"
  double share = 0;  // of the mean frame time, on the frames' clock
  // The kind with its share: "master link (N % of the simulated frame in the master's sends and receives)".
  std::string text;
};

// `frames`: one cell's records. An empty kind when they hold no per-rank times.
FrameBound frame_bound(const std::vector<FrameRecord>& frames, int bounce_limit);

}  // namespace gisim
