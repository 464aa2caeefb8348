#pragma once
// The physical frame cycle (Algorithm 1 with the real photon core): the master emits photons from
// the scene's lights and bins them into the first k-d leaf along their rays; each slave bounces the
// photons of its leaf against its own primitives (an LBVH rebuilt every frame) and returns those
// that left its leaf and the hits they stored; the master re-bins the returned photons into the
// next leaf along their rays, until no photon is left. Traffic comes from the scene, not from an
// assumption.
//
// Protocol per frame and round: master -> slave photons (kTagPhysicalPhotons); slave -> master the
// photons that left its leaf (kTagPhysicalBounced) and its hits behind a SlaveRoundReport
// (kTagPhysicalHits). After the last round, master -> every slave kTagPhysicalEndFrame (no payload). The blocking variant sends and receives in
// slave order, as the paper implemented; the asynchronous variant (its design, section 3.2.2) posts
// every receive, sends without waiting, and re-bins each slave's photons as they arrive.
//
// Compute is charged from the work counters through device models (device_costs.hpp) plus the
// platform's per-element host costs; the copies of photon buffers to and from a slave's device are
// charged at the device's bandwidth. Device time does not overlap host time here.
#include "channel.hpp"
#include "compute_meter.hpp"
#include "frame_record.hpp"
#include "partition_message.hpp"
#include "photon_map_file.hpp"
#include "run_plan.hpp"

#include "bounce.hpp"
#include "emission.hpp"
#include "kdtree.hpp"
#include "lbvh.hpp"
#include "wire_format.hpp"

#include <vector>

namespace gisim {

enum PhysicalTag : int {
  kTagPhysicalPhotons = 11,
  kTagPhysicalEndFrame = 12,
  kTagPhysicalBounced = 13,
  kTagPhysicalHits = 14,
  kTagPartition = 15,
};

// Terminal photons a slave counted in one round, sent ahead of its hits.
struct SlaveRoundReport {
  std::uint64_t absorbed = 0;
  std::uint64_t cut_at_limit = 0;
  std::uint64_t numerical = 0;
};

class PhysicalCycle {
 public:
  // Collective over the channel's communicator: the master loads the scene, partitions it into one
  // leaf per slave and sends each slave its share; every rank then holds only what it needs.
  PhysicalCycle(const RunPlan& plan, Channel& channel, int machines, std::int64_t photons);

  void master_frame(int frame, FrameRecord& record);
  void slave_frame(int frame);

  std::size_t memory_bytes() const;  // what this rank holds: geometry, BVH, buffers
  double compute_s() const { return meter_.total_s(); }
  void reset_meter() { meter_.reset(); }
  const std::vector<Hit>& photon_map() const { return photon_map_; }  // master: the last frame's hits

 private:
  void distribute_partition();
  void receive_partition();
  void bin(const Photon& p, bool fresh, std::vector<std::vector<Photon>>& pending, PhotonBudget& budget);
  void process_bounced(int slave, const std::uint8_t* data, std::size_t bytes,
                       std::vector<std::vector<Photon>>& next, FrameRecord& record);
  void process_hits(const std::uint8_t* data, std::size_t bytes, FrameRecord& record);
  std::size_t hits_capacity_bytes(std::size_t photons) const;

  const RunPlan& plan_;
  Channel& channel_;
  int machines_;
  std::int64_t photons_;
  WireFormat format_;
  ComputeMeter meter_;
  WorkCounters counters_;

  // Master.
  Scene scene_;
  Partition partition_;
  LightTable lights_;
  std::vector<Photon> emitted_;
  std::vector<Hit> photon_map_;
  std::vector<std::vector<std::uint8_t>> send_buffers_, bounced_buffers_, hit_buffers_;

  // Slave.
  SlavePartition share_;
  Lbvh bvh_;
  std::vector<std::uint8_t> receive_buffer_, out_photons_, out_hits_;
  std::vector<Photon> in_photons_, returned_;
  std::vector<Hit> hits_;
  std::uint64_t returned_count_ = 0;  // for the test hook that loses photons
};

}  // namespace gisim
