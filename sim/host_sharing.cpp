#include "host_sharing.hpp"

#include <cstring>
#include <vector>

#if defined(GISIM_SMPI)
#include <simgrid/host.h>
#endif

namespace gisim {

double cell_poll_slice(MPI_Comm cell_comm, double poll_slice_s) {
#if defined(GISIM_SMPI)
  if (!(poll_slice_s > 0)) return 0.0;
  char mine[MPI_MAX_PROCESSOR_NAME] = {};
  int length = 0;
  MPI_Get_processor_name(mine, &length);
  int ranks = 0;
  MPI_Comm_size(cell_comm, &ranks);
  std::vector<char> all(std::size_t(ranks) * MPI_MAX_PROCESSOR_NAME);
  MPI_Allgather(mine, MPI_MAX_PROCESSOR_NAME, MPI_CHAR, all.data(), MPI_MAX_PROCESSOR_NAME, MPI_CHAR, cell_comm);
  int on_my_host = 0;
  for (int r = 0; r < ranks; ++r)
    on_my_host += std::strncmp(&all[std::size_t(r) * MPI_MAX_PROCESSOR_NAME], mine, MPI_MAX_PROCESSOR_NAME) == 0;
  return on_my_host > sg_host_core_count(sg_host_self()) ? poll_slice_s : 0.0;
#else
  (void)cell_comm;
  (void)poll_slice_s;
  return 0.0;
#endif
}

}  // namespace gisim
