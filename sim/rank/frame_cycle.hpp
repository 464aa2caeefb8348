#pragma once
// The frame loop every design shares (Algorithm 1's outer loop): per frame, counters reset, a
// barrier, the design's frame, a barrier that ends it, then the master's record: clocks, its
// traffic counters, every rank's compute / send / receive / idle time and memory, and the
// conservation check (design principle 6), which ends the run when a photon went missing.
#include "common/frame_record.hpp"
#include "common/run_plan.hpp"

#include <mpi.h>

#include <vector>

namespace gisim {

// Runs every frame of cell `cell_index` on the ranks of `cell_comm`; the master returns the records
// (the other ranks an empty list) and writes the last photon map when the plan asks for it.
std::vector<FrameRecord> run_cell(const RunPlan& plan, int cell_index, MPI_Comm cell_comm);

}  // namespace gisim
