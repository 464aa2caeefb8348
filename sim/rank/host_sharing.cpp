#include "rank/host_sharing.hpp"

#include <cstring>
#include <vector>

#if defined(GISIM_SMPI)
#include <simgrid/host.h>
#endif

namespace gisim {

namespace {

struct HostPlace {
  int ranks_on_host = 1;  // the cell's ranks on this rank's host, this one included
  int index_on_host = 0;  // how many of them come before this one in the cell
  int cores = 1;
};

#if defined(GISIM_SMPI)
HostPlace place_on_host(MPI_Comm cell_comm) {
  char mine[MPI_MAX_PROCESSOR_NAME] = {};
  int length = 0;
  MPI_Get_processor_name(mine, &length);
  int ranks = 0, rank = 0;
  MPI_Comm_size(cell_comm, &ranks);
  MPI_Comm_rank(cell_comm, &rank);
  std::vector<char> all(std::size_t(ranks) * MPI_MAX_PROCESSOR_NAME);
  MPI_Allgather(mine, MPI_MAX_PROCESSOR_NAME, MPI_CHAR, all.data(), MPI_MAX_PROCESSOR_NAME, MPI_CHAR, cell_comm);
  HostPlace place;
  place.ranks_on_host = 0;
  for (int r = 0; r < ranks; ++r) {
    if (std::strncmp(&all[std::size_t(r) * MPI_MAX_PROCESSOR_NAME], mine, MPI_MAX_PROCESSOR_NAME) != 0) continue;
    place.ranks_on_host += 1;
    if (r < rank) place.index_on_host += 1;
  }
  place.cores = sg_host_core_count(sg_host_self());
  return place;
}
#endif

}  // namespace

double cell_poll_slice(MPI_Comm cell_comm, double poll_slice_s) {
#if defined(GISIM_SMPI)
  if (!(poll_slice_s > 0)) return 0.0;
  const HostPlace place = place_on_host(cell_comm);
  return place.ranks_on_host > place.cores ? poll_slice_s : 0.0;
#else
  (void)cell_comm;
  (void)poll_slice_s;
  return 0.0;
#endif
}

TickSchedule cell_tick_schedule(MPI_Comm cell_comm, double tick_s) {
  TickSchedule s;
#if defined(GISIM_SMPI)
  if (!(tick_s > 0)) return s;
  const HostPlace place = place_on_host(cell_comm);
  if (place.ranks_on_host <= place.cores) return s;
  s.tick_s = tick_s;
  s.cores = place.cores;
  s.ranks_on_host = place.ranks_on_host;
  s.index_on_host = place.index_on_host;
#else
  (void)cell_comm;
  (void)tick_s;
#endif
  return s;
}

}  // namespace gisim
