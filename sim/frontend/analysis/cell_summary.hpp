#pragma once
// Per-cell statistics over a cell's frames (the paper's Table 4 metrics and more).
#include "common/frame_record.hpp"
#include "frontend/analysis/accuracy.hpp"

#include <optional>

#include <string>
#include <vector>

namespace gisim {

struct CellSummary {
  int machines = 0;
  std::int64_t photons = 0;
  int frames = 0;
  std::string clock;  // "simulated" or "wall": the clock of every *_ms and fps figure
  double mean_ms = 0, min_ms = 0, median_ms = 0, max_ms = 0;
  double fps = 0;  // frames per second as section 5.1.4 defines it: 1 s / mean frame time
  int rounds = 0;
  std::uint64_t master_messages_per_frame = 0;  // sent + received by the master
  std::uint64_t master_bytes_per_frame = 0;     // sent + received by the master
  std::uint64_t elements_per_frame = 0;
  double clock_total_s = 0;              // sum of frame times on `clock`
  double wall_total_s = 0;               // wall-clock seconds spent simulating (or running) the frames
  std::optional<CellAccuracy> accuracy;  // the last frame's photon map against the scene's reference
};

// Groups frame records by cell (in order of first appearance) and summarises each.
std::vector<CellSummary> summarise_cells(const std::vector<FrameRecord>& frames);

// Reproducible columns only (no wall-clock figures): the same scenario gives the same bytes.
// Cells with accuracy add reference, density_rule, k, accuracy_points, rms_rel_error, bias,
// mean_knn_radius at the end.
std::string cells_csv(const std::vector<CellSummary>& cells);
// Physical traffic: per cell, means over its frames of the photon budget, the rounds, the photons
// that left each partition, memory per rank and where the master's and the slaves' time went.
std::string physical_cells_csv(const std::vector<FrameRecord>& frames);

// Wall-clock seconds per cell: how long the simulation itself took.
std::string cells_wall_csv(const std::vector<CellSummary>& cells);

}  // namespace gisim
