#pragma once
// One rank's sends held back by the token buckets of its own and its receiver's links
// (rank/shaped_links.hpp), on the simulated clock. Under SMPI every rank lives in the one simulation
// process, so the ranks share one table of buckets, by world rank (a receiver's bucket is its own
// wherever the message comes from). Under MPICH the real link does this itself: nothing is paced.
#include "rank/shaped_links.hpp"

#include <mpi.h>

#include <cstdint>
#include <unordered_map>

namespace gisim {

// One rank's view: its messages held back through the process's shared table (SMPI only).
class LinkShaping {
 public:
  // `comm`: the communicator the rank's peers are numbered in. No bucket: nothing paced.
  void set_bucket(const TokenBucket& bucket, MPI_Comm comm);
  // Called as a message of `bytes` with `tag` leaves for `destination` (in the communicator): the
  // buckets' hold is recorded for its receiver; the sender goes on.
  void before_send(std::int64_t bytes, int destination, int tag);
  // Called once a message from `source` with `tag` has been received: waits (holding no core)
  // until the time its sender recorded, where that is later.
  void after_receive(int source, int tag);
  // Frees the two groups set_bucket took; call it before MPI_Finalize (Channel's destructor does).
  void release();

 private:
  int world_rank_of(int rank);

  ShapedLinks* links_ = nullptr;
  int world_rank_ = 0;
  MPI_Group group_{}, world_group_{};
  std::unordered_map<int, int> world_of_;  // peers met so far, as world ranks (no N^2 table)
};

}  // namespace gisim
