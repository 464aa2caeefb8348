#pragma once
// The per-rank reports of a frame (time, memory, bytes), gathered at the master after the frame's
// end. They are the simulator's bookkeeping, not the modelled cycle's traffic, yet under SMPI they
// still travel as simulated messages. MPI_Gather under SMPI's default algorithm sends every rank's
// part straight to the root, which then matches N queued messages (SimGrid's per-message cost grows
// with the queue: N^2 at the root); SMPI's binomial gather gives every inner rank a buffer of the
// whole communicator. This binomial tree over point-to-point messages gives the root ceil(log2 N)
// messages and each rank a buffer of its own subtree's parts only.
#include <mpi.h>

#include <vector>

namespace gisim {

// Collective over `comm`: rank 0 gets every rank's `count` doubles in rank order in `all`; the
// other ranks get `all` empty. Uses tag kTagRankReports, which no design's block holds.
void gather_by_tree(MPI_Comm comm, const double* mine, int count, std::vector<double>& all);

constexpr int kTagRankReports = 9;  // a shared tag (common/design_catalogue.hpp: kSharedTags)

}  // namespace gisim
