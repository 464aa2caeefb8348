#pragma once
// Which clock a rank runs on, and reading it.

namespace gisim {

// True when running inside SimGrid SMPI (simulated clock), false under MPICH (wall clock).
bool clock_is_simulated();

// The rank's clock in seconds: simulated under SMPI, wall under MPICH. Under SMPI it is read from
// SimGrid, not by MPI_Wtime: that is an MPI call there, which stops and restarts SMPI's per-call
// CPU timers (two system calls) to return the same value under the smpi/wtime:0 and
// smpi/simulate-computation:no that gisim runs with.
double rank_clock_s();

}  // namespace gisim
