#include "rank/rank_clock.hpp"

#include <mpi.h>

#if defined(GISIM_SMPI)
#include <simgrid/engine.h>
#endif

namespace gisim {

bool clock_is_simulated() {
#if defined(GISIM_SMPI)
  return true;
#else
  return false;
#endif
}

double rank_clock_s() {
#if defined(GISIM_SMPI)
  return simgrid_get_clock();
#else
  return MPI_Wtime();
#endif
}

}  // namespace gisim
