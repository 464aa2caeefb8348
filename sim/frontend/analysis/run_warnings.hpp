#pragma once
// Warnings a user can hit in a physical run, each with the figure behind it: photons cut at the
// bounce limit, more slaves than the scene needs, k-NN estimates at open edges, coincident photons.
#include "common/frame_record.hpp"
#include "frontend/analysis/cell_summary.hpp"

#include <string>
#include <vector>

namespace gisim {

// Photons cut at the limit above this share of the emitted warn (their light is missing).
constexpr double kCutWarnShare = 0.05;
// A cell slower than the fastest machine count for its photons by more than this warns.
constexpr double kSlaveWarnSlowdown = 0.10;

std::vector<std::string> run_warnings(const std::vector<CellSummary>& cells, const std::vector<FrameRecord>& frames,
                                      int bounce_limit);

}  // namespace gisim
