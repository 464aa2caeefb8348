#pragma once
// Whether a cell's ranks oversubscribe their host, and so whether their blocking MPI waits
// busy-poll (the platform's "oversubscription" block, sim/platform_model.hpp).
//
// MPICH's blocking calls spin. A spinning rank with a core to itself costs nobody anything and sees a
// message within microseconds; only where a host holds more of the cell's ranks than it has cores do
// the spinners take core time from the busy ranks, in OS time slices. So the poll slice applies to
// the ranks of such hosts only, decided once per cell (a sweep's ranks outside the cell hold no core).
#include <mpi.h>

namespace gisim {

// The poll slice this rank's waits use in the cell: `poll_slice_s` where the ranks of `cell_comm`
// on this rank's host outnumber its cores, else 0. Collective over `cell_comm`. Always 0 outside
// SMPI (a real run polls for real).
double cell_poll_slice(MPI_Comm cell_comm, double poll_slice_s);

}  // namespace gisim
