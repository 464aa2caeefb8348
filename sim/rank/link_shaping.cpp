#include "rank/link_shaping.hpp"

#include <memory>
#include <mutex>

#if defined(GISIM_SMPI)
#include <simgrid/actor.h>
#include <simgrid/engine.h>
#endif

namespace gisim {

#if defined(GISIM_SMPI)
namespace {
// Deliberately shared by every rank of the simulation process: each rank's buckets are the table's.
ShapedLinks* process_links(const TokenBucket& bucket, int world_ranks) {
  static std::mutex guard;
  static std::unique_ptr<ShapedLinks> links;
  const std::lock_guard<std::mutex> lock(guard);
  if (!links) links = std::make_unique<ShapedLinks>(bucket, world_ranks);
  return links.get();
}
}  // namespace
#endif

void LinkShaping::set_bucket(const TokenBucket& bucket, MPI_Comm comm) {
#if defined(GISIM_SMPI)
  if (bucket.empty()) return;
  int world_ranks = 0;
  MPI_Comm_size(MPI_COMM_WORLD, &world_ranks);
  MPI_Comm_rank(MPI_COMM_WORLD, &world_rank_);
  MPI_Comm_group(MPI_COMM_WORLD, &world_group_);
  MPI_Comm_group(comm, &group_);
  links_ = process_links(bucket, world_ranks);
#else
  (void)bucket;
  (void)comm;
#endif
}

void LinkShaping::release() {
#if defined(GISIM_SMPI)
  if (!links_) return;
  MPI_Group_free(&group_);
  MPI_Group_free(&world_group_);
  links_ = nullptr;
  world_of_.clear();
#endif
}

int LinkShaping::world_rank_of(int rank) {
  const auto known = world_of_.find(rank);
  if (known != world_of_.end()) return known->second;
  int world = 0;
  MPI_Group_translate_ranks(group_, 1, &rank, world_group_, &world);
  world_of_.emplace(rank, world);
  return world;
}

void LinkShaping::before_send(std::int64_t bytes, int destination, int tag) {
#if defined(GISIM_SMPI)
  if (!links_) return;
  const double now = simgrid_get_clock();
  const int receiver = world_rank_of(destination);
  const double hold = links_->hold_s(world_rank_, receiver, now, bytes);
  // The earliest it can arrive: held, then at the line's speed (the network's latency comes on top).
  links_->sent(world_rank_, receiver, tag, now + hold + double(bytes) / links_->bucket().line_Bps);
#else
  (void)bytes;
  (void)destination;
  (void)tag;
#endif
}

void LinkShaping::after_receive(int source, int tag) {
#if defined(GISIM_SMPI)
  if (!links_) return;
  const double arrival = links_->received(world_rank_of(source), world_rank_, tag);
  if (arrival > simgrid_get_clock()) sg_actor_sleep_until(arrival);
#else
  (void)source;
  (void)tag;
#endif
}

}  // namespace gisim
