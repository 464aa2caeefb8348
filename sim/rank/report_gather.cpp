#include "rank/report_gather.hpp"

#include <algorithm>
#include <cstddef>
#include <utility>

namespace gisim {

void gather_by_tree(MPI_Comm comm, const double* mine, int count, std::vector<double>& all) {
  int rank = 0, ranks = 0;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &ranks);
  // Rank r collects the parts of ranks r .. r + lowest_bit(r) - 1 (to the end for rank 0), from the
  // children r + 1, r + 2, r + 4, ... in turn, each sending its own collected block, then sends the
  // block to its parent r - lowest_bit(r).
  std::vector<double> block(mine, mine + count);
  for (int step = 1; step < ranks; step <<= 1) {
    if (rank & step) {
      MPI_Send(block.data(), int(block.size()), MPI_DOUBLE, rank - step, kTagRankReports, comm);
      all.clear();
      return;
    }
    const int child = rank + step;
    if (child >= ranks) continue;
    const std::size_t parts = std::size_t(std::min(step, ranks - child));
    const std::size_t held = block.size();
    block.resize(held + parts * std::size_t(count));
    MPI_Recv(block.data() + held, int(parts) * count, MPI_DOUBLE, child, kTagRankReports, comm, MPI_STATUS_IGNORE);
  }
  all = std::move(block);  // rank 0: every other rank left the loop at its lowest bit
}

}  // namespace gisim
