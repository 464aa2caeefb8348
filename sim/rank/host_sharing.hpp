#pragma once
// Whether a cell's ranks oversubscribe their host, and so whether their blocking MPI waits
// busy-poll (the platform's "oversubscription" block, sim/frontend/input/platform_model.hpp).
//
// MPICH's blocking calls spin. A spinning rank with a core to itself costs nobody anything and sees a
// message within microseconds; only where a host holds more of the cell's ranks than it has cores do
// the spinners take core time from the busy ranks. Two models of that, decided once per cell (a
// sweep's ranks outside the cell hold no core):
// - a poll slice: a failed test charges a slice of CPU, shared fluidly with the host's other ranks;
// - scheduler ticks (TickSchedule): spinners never sleep, so every rank of the host is always
//   runnable and the kernel alone decides who runs. Each rank stays on the core it was given, and a
//   non-preemptive kernel switches between a core's ranks only at its tick, so each core runs its
//   ranks in turn, one tick each. On this project's machine (HZ=250, no preemption) real frames of
//   3-5 ranks on 2 cores come in whole 4 ms ticks (results/fidelity/README.md).
#include "rank/tick_schedule.hpp"

#include <mpi.h>

namespace gisim {

// The poll slice this rank's waits use in the cell: `poll_slice_s` where the ranks of `cell_comm`
// on this rank's host outnumber its cores, else 0. Collective over `cell_comm`. Always 0 outside
// SMPI (a real run polls for real).
double cell_poll_slice(MPI_Comm cell_comm, double poll_slice_s);

// The schedule of this rank in the cell: active where the cell's ranks on its host outnumber its
// cores and `tick_s` > 0. Collective over `cell_comm`. Never active outside SMPI.
TickSchedule cell_tick_schedule(MPI_Comm cell_comm, double tick_s);

}  // namespace gisim
