#pragma once
// Moving spheres in the replicated design (replicated.cpp): the reallocation of moving_spheres.hpp
// (SphereReallocation on the master, MovingShare on a slave) with a k-d leaf, not a slave, as the unit
// that holds spheres, since a replica holds several leaves and leaves change hands when the partition
// boundaries are re-chosen. The master's SphereReallocation runs over the design's tree, which has one
// "slave" per leaf; a slave keeps one MovingShare per leaf it holds.
// - A slave given a leaf (at the start, or when a boundary moves) gets, after the leaf's share, its
//   motion state: a header (two sizes, 16 bytes), the leaf's setup message and its catch-up message
//   (the spheres that entered or left the leaf since frame 0). Mid-run these bytes are the frame's
//   reallocation bytes, beside the share's partition_bytes_moved.
// - At each frame's start the master moves the spheres and sends every live slave one message with
//   the reallocation messages of the leaves it holds (leaf id and size, 8 bytes, then the message, for
//   each leaf that changes): a sphere entering a partition goes to each of its live replicas. The
//   sizes go by one all-reduce (deliver_from_master), in animated scenes only. spheres_reallocated
//   counts the spheres added to or removed from a leaf, once however many replicas hold it.
// - A stopped slave is sent nothing: its replicas hold the same leaves, so no sphere is lost.
// A sphere crossing between two leaves of one partition is sent too (to the slave, for the leaf that
// gains it), though the slave holds it already: the unit is the leaf.
#include "common/frame_record.hpp"
#include "common/run_plan.hpp"
#include "rank/channel.hpp"
#include "rank/compute_meter.hpp"
#include "rank/moving_spheres.hpp"

#include "kdtree.hpp"
#include "scene.hpp"

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <vector>

namespace gisim::designs {

class LeafMotion {
 public:
  // Every rank; no message. The master passes its scene as loaded (not moved: shares are cut from it)
  // and the design's tree (one slave per leaf).
  LeafMotion(const RunPlan& plan, const Scene* master_scene, const Partition& tree);

  bool animated() const { return animated_; }

  // Master: sends leaf `leaf`'s motion state to slave rank `rank`, after its share; returns its bytes.
  std::size_t send_leaf(Channel& channel, std::uint32_t leaf, int rank) const;
  // Slave: receives leaf `leaf`'s motion state; `share_spheres` are the spheres of the leaf's share.
  void receive_leaf(Channel& channel, std::uint32_t leaf, const std::vector<Sphere>& share_spheres);
  // Slave: forgets a leaf it no longer holds.
  void drop(std::uint32_t leaf) { shares_.erase(leaf); }
  void drop_all() { shares_.clear(); }

  // Collective, at the start of frame `frame`: the master moves the spheres and sends each slave rank
  // for which `receives(rank)` the changes of the leaves `holds(rank, leaf)` (recorded in `record`);
  // a slave applies what it gets.
  void begin_frame(Channel& channel, int frame, const std::function<bool(int)>& receives,
                   const std::function<bool(int, std::uint32_t)>& holds, FrameRecord& record, ComputeMeter& meter);

  // Slave: the spheres leaf `leaf` holds at `frame` (its static ones, then the moving ones).
  std::vector<Sphere> spheres_at(std::uint32_t leaf, int frame) const { return shares_.at(leaf).spheres_at(frame); }

  std::size_t memory_bytes() const;

 private:
  const RunPlan& plan_;
  bool animated_ = false;
  std::unique_ptr<SphereReallocation> reallocation_;  // master
  std::map<std::uint32_t, MovingShare> shares_;       // slave: per leaf held
  std::vector<std::uint8_t> buffer_;
};

}  // namespace gisim::designs
