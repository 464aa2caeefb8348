#pragma once
// A slave's side of the designs: its share of the scene, the LBVH over it (rebuilt every frame, as
// the paper does with HLBVH, section 3.2.2) and the bounce of a batch of photons inside its leaf,
// both run through the kernels' dispatcher (kernels/dispatch.hpp): the CUDA kernels where the plan's
// slave back end is CUDA, their CPU twins elsewhere; the same bodies give the same photon map.
// Which ranks the photons came from and go to is the design's business; this is the work.
#include "common/partition_message.hpp"
#include "common/round_report.hpp"
#include "common/run_plan.hpp"
#include "common/slave_memory.hpp"

#include "dispatch.hpp"

#include "bounce.hpp"
#include "lbvh.hpp"
#include "work_counters.hpp"

#include <cstdint>
#include <vector>

namespace gisim {

// What one batch gave: photons that left the leaf, the hits stored (in photon order) and the
// terminal counts.
struct BounceBatch {
  std::vector<Photon> left;
  std::vector<Hit> hits;   // sized by what was stored, not by the bounce limit
  std::size_t stored = 0;  // hits[0, stored) are this batch's
  SlaveRoundReport report;
  std::uint64_t bvh_nodes = 0;  // visited by this batch
};

class LeafBouncer {
 public:
  LeafBouncer(const RunPlan& plan, SlavePartition share, kernels::Backend backend);

  // Rebuilds the BVH for `frame`; returns the modelled seconds of the build, charged every frame.
  // On the simulated clock an unchanged share keeps the tree it has (the same bytes), so the host
  // does the work once while the model still pays a rebuild per frame; an MPICH run really rebuilds.
  double begin_frame(int frame, WorkCounters& counters);
  // Bounces every photon of `photons` inside the leaf (they are updated in place).
  void bounce(std::vector<Photon>& photons, BounceBatch& out, WorkCounters& counters);

  const SlavePartition& share() const { return share_; }
  // Replaces the share's spheres (moving objects, moving_spheres.hpp); takes effect at begin_frame.
  void set_spheres(std::vector<Sphere> spheres);
  kernels::Backend backend() const { return backend_; }
  std::size_t memory_bytes() const;  // share, BVH and hit slots

 private:
  const RunPlan& plan_;
  SlavePartition share_;
  kernels::Backend backend_;
  std::vector<std::uint32_t> prim_ids_;  // every primitive of the share, in id order
  kernels::PhotonStreams streams_;
  kernels::BounceOutput output_;
  Lbvh bvh_;
  bool bvh_built_for_share_ = false;  // false until built, and again when the share's spheres change
  BounceParams params_;
  std::uint64_t returned_count_ = 0;  // for the test hook that loses photons
};

}  // namespace gisim
