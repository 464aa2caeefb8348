#pragma once
// Moving objects for the partitioned designs: the scene's animated spheres (core/scene_motion.hpp)
// move every frame and are reallocated between slaves when their bounds enter or leave a k-d leaf.
//
// Protocol (MovingObjects, the same for every design that uses it): before the first frame the
// master tells each slave which spheres of its share move (setup message: local index, sphere id,
// velocity; not part of any frame). At each frame's start every rank places the moving spheres it
// holds by the same formula, so a sphere that stays within its leaves costs nothing; a sphere whose
// bounds now overlap another slave's leaf is sent to that slave (its id, frame-0 sphere and
// velocity) and one whose bounds left a slave's leaf is removed there (its id): one reallocation
// message per slave that gains or loses a sphere, charged like any message. The slaves learn which
// messages come from one all-reduce of the message sizes (8 bytes per rank) per frame, in animated
// scenes only. The leaves' boxes stay those of the k-d build (the master bins photons by them).
#include "common/frame_record.hpp"
#include "common/run_plan.hpp"
#include "rank/channel.hpp"
#include "rank/compute_meter.hpp"
#include "rank/leaf_bouncer.hpp"

#include "kdtree.hpp"
#include "scene.hpp"
#include "scene_motion.hpp"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace gisim {

// One moving sphere as ranks ship it.
struct MovingSphere {
  std::uint32_t id = 0;  // index in the scene's spheres
  Sphere at_frame0;
  Vec3 velocity;
};

// The master's side: who holds each moving sphere, and the messages that keep that right.
class SphereReallocation {
 public:
  // Holders at frame 0 are the partition's own assignment.
  SphereReallocation(std::vector<SphereMotion> motions, const Scene& scene, const Partition& partition);

  bool animated() const { return !moving_.empty(); }

  // Slave `slave`'s (0-based) setup message: the moving spheres of its share as the partition cut it.
  std::vector<std::uint8_t> setup_message(std::uint32_t slave) const;

  // Moves the animated spheres to `frame` (in `scene` too, unless null); per slave (0-based) its
  // reallocation message (empty: nothing changes there). `reallocated` counts the spheres added or
  // removed on a slave.
  std::vector<std::vector<std::uint8_t>> advance(int frame, Scene* scene, std::uint64_t& reallocated);

  // The reallocation message that brings slave `slave`'s share as setup_message describes it (where
  // the partition put the spheres) to what it holds now: for a share handed to another rank mid-run.
  std::vector<std::uint8_t> catch_up_message(std::uint32_t slave) const;

  std::size_t memory_bytes() const;

 private:
  const Partition& partition_;
  std::uint32_t first_sphere_id_;  // primitive id of sphere 0: triangles come first
  std::vector<MovingSphere> moving_;
  std::vector<std::vector<std::uint32_t>> holders_;  // per moving sphere: the slaves holding it, sorted
  std::vector<std::vector<std::uint32_t>> placed_;   // ... and those the partition gave it (frame 0's setup)
};

// A slave's side: its static spheres and the moving ones it holds now.
class MovingShare {
 public:
  // Splits the share's spheres by the setup message.
  MovingShare(std::vector<Sphere> share_spheres, const std::uint8_t* setup, std::size_t bytes);

  // Applies one reallocation message (adds, then removes).
  void apply(const std::uint8_t* message, std::size_t bytes);

  // The spheres this slave holds at `frame`: the static ones, then the moving ones by id.
  std::vector<Sphere> spheres_at(int frame) const;

  std::size_t memory_bytes() const;

 private:
  std::vector<Sphere> static_;
  std::vector<MovingSphere> moving_;  // sorted by id
};

// One rank's side of the protocol above; inert (sends nothing) for a static scene.
class MovingObjects {
 public:
  // Collective over the channel's communicator, after the partition was handed out: the master
  // passes its scene and partition, a slave its bouncer's share.
  MovingObjects(const RunPlan& plan, Channel& channel, Scene* master_scene, const Partition* master_partition,
                const SlavePartition* slave_share);

  bool animated() const { return animated_; }

  // Collective, at the start of frame `frame`, before the slaves build their BVH: the master moves
  // the spheres and sends the reallocations (recorded in `record`, the master's); a slave applies
  // its message, if any, and gives `bouncer` its spheres at `frame`.
  void begin_frame(int frame, LeafBouncer* bouncer, FrameRecord* record, ComputeMeter& meter);

  std::size_t memory_bytes() const;

 private:
  const RunPlan& plan_;
  Channel& channel_;
  bool animated_ = false;
  Scene* scene_ = nullptr;                            // the master's
  std::unique_ptr<SphereReallocation> reallocation_;  // master
  std::unique_ptr<MovingShare> share_;                // slave
  std::vector<std::uint8_t> buffer_;
};

// The largest reallocation message for a scene with `moving` moving spheres, bytes.
std::size_t reallocation_message_capacity(std::size_t moving);

// Collective over the channel's communicator: the master (`messages` non-null, one per slave,
// 0-based) sends each slave its message, if not empty, after one all-reduce of the sizes (8 bytes per
// rank) tells every slave whether one comes and how large; a slave receives its own into `buffer`.
// Returns the bytes sent (master) or received (slave, 0: none came).
std::size_t deliver_from_master(Channel& channel, const std::vector<std::vector<std::uint8_t>>* messages,
                                std::vector<std::uint8_t>& buffer, int tag);

}  // namespace gisim
