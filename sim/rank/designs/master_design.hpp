#pragma once
// What the paper's master designs (master_blocking, master_async: sim/rank/designs/) share, on the real
// photon core: the master emits photons from the scene's lights and bins them into the first k-d
// leaf along their rays; each slave bounces the photons of its leaf against its own primitives
// (LeafBouncer) and returns those that left its leaf and the hits they stored; the master re-bins
// the returned photons into the next leaf along their rays, until no photon is left. Traffic comes
// from the scene, not from an assumption.
//
// Protocol per frame and round: master -> slave photons (kTagPhysicalPhotons); slave -> master the
// photons that left its leaf (kTagPhysicalBounced) and its hits behind a SlaveRoundReport
// (kTagPhysicalHits). After the last round, master -> every slave kTagPhysicalEndFrame (no payload).
// How a round's messages are ordered is the one thing the designs differ in (exchange_round).
//
// What each rank holds: the master the whole scene, the k-d tree, the frame's photons and map and
// one send / reply buffer per slave; a slave its share, its BVH and its batch buffers. Receive
// buffers reserve their bound as address space and hold what arrives (receive_buffer.hpp): a slave
// the photons it was really sent, the master a slave's real replies, not one hit per bounce.
// Compute is charged from the work counters through device models plus the platform's per-element
// host costs; the copies of photon buffers to and from a slave's device are charged at the device's
// bandwidth. Device time does not overlap host time here.
#include "common/partition_message.hpp"
#include "rank/design.hpp"
#include "rank/leaf_bouncer.hpp"
#include "rank/moving_spheres.hpp"
#include "rank/receive_buffer.hpp"

#include "emission.hpp"
#include "kdtree.hpp"
#include "wire_format.hpp"

#include "rank/designs/master_tags.hpp"

#include <memory>
#include <vector>

namespace gisim {

class MasterDesign : public Design {
 public:
  // Collective over the channel's communicator: the master loads the scene, partitions it into one
  // leaf per slave and sends each slave its share; every rank then holds only what it needs.
  // `first_tag`: the first of the design's block of MPI tags.
  MasterDesign(const DesignContext& cell, int first_tag);

  void run_frame(int frame, FrameRecord& record) override;
  std::size_t memory_bytes() const override;
  std::string conservation_failure(const FrameRecord& record) const override;
  const std::vector<Hit>* photon_map() const override { return &photon_map_; }

 protected:
  using Bins = std::vector<std::vector<Photon>>;  // per rank (index 0 unused)

  // One round on the master: sends slave s the photons of pending[s], takes its replies through
  // take_bounced / take_hits, which re-bin the returned photons into `next`.
  virtual void exchange_round(Bins& pending, Bins& next, FrameRecord& record) = 0;

  // Packs pending[s] into slave s's send buffer (charged); returns it.
  const std::vector<std::uint8_t>& pack_for(std::size_t s, const Bins& pending, FrameRecord& record);
  // The largest replies slave s can send for `sent` photons (bounced photons, then the hit report),
  // with its reply buffers reserved that large.
  std::pair<std::size_t, std::size_t> ready_replies(std::size_t s, std::size_t sent);
  void take_bounced(int slave, std::size_t bytes, Bins& next, FrameRecord& record);
  void take_hits(int slave, std::size_t bytes, FrameRecord& record);
  int mpi_tag(PhysicalTag t) const { return first_tag_ + t; }

  Channel& channel_;
  std::size_t slaves_;
  std::vector<std::vector<std::uint8_t>> send_buffers_;
  std::vector<ReceiveBuffer> bounced_buffers_, hit_buffers_;

 private:
  void master_frame(int frame, FrameRecord& record);
  void slave_frame(int frame);
  void bin(const Photon& p, bool fresh, Bins& pending, PhotonBudget& budget);

  const RunPlan& plan_;
  std::int64_t photons_;
  int first_tag_;
  int rank_ = 0;
  WireFormat format_;
  WorkCounters counters_;

  // Master.
  kernels::Backend master_backend_ = kernels::Backend::CpuTwin;
  Scene scene_;
  Partition partition_;
  LightTable lights_;
  kernels::PhotonStreams emitted_streams_;
  std::vector<Photon> emitted_;
  std::vector<Hit> photon_map_;
  Bins pending_, next_;  // this round's photons per slave, and the next round's

  // Slave.
  std::unique_ptr<LeafBouncer> bouncer_;
  ReceiveBuffer receive_buffer_;
  std::vector<std::uint8_t> out_photons_, out_hits_;
  std::vector<Photon> in_photons_;
  BounceBatch batch_;

  // Both: the scene's moving spheres (moving_spheres.hpp), after the partition is handed out.
  std::unique_ptr<MovingObjects> motion_;
};

}  // namespace gisim
