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

// Warnings that say the same but for their figures (one per photon count, say), as one: the first
// of them and how many there are, in the order each first appears. Shown once with the count on the
// terminal and in report.html; summary.json keeps every one under "warnings".
struct WarningGroup {
  std::string first;
  std::size_t count = 0;
};
std::vector<WarningGroup> group_warnings(const std::vector<std::string>& warnings);

}  // namespace gisim
