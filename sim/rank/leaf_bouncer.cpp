#include "rank/leaf_bouncer.hpp"

#include "rank/compute_charge.hpp"
#include "rank/design.hpp"

#include <stdexcept>
#include <utility>

namespace gisim {

LeafBouncer::LeafBouncer(const RunPlan& plan, SlavePartition share, kernels::Backend backend)
    : plan_(plan), share_(std::move(share)), backend_(backend) {
  prim_ids_.resize(share_.triangles.size() + share_.spheres.size());
  for (std::size_t i = 0; i < prim_ids_.size(); ++i) prim_ids_[i] = std::uint32_t(i);
}

void LeafBouncer::set_spheres(std::vector<Sphere> spheres) {
  share_.spheres = std::move(spheres);
  prim_ids_.resize(share_.triangles.size() + share_.spheres.size());
  for (std::size_t i = 0; i < prim_ids_.size(); ++i) prim_ids_[i] = std::uint32_t(i);
  bvh_built_for_share_ = false;
}

double LeafBouncer::begin_frame(int frame, WorkCounters& counters) {
  const auto& dev = plan_.physical.slave_device;
  const GeometryView geometry{share_.triangles.data(), std::uint32_t(share_.triangles.size()), share_.spheres.data(),
                              std::uint32_t(share_.spheres.size())};
  if (bvh_built_for_share_ && clock_is_simulated()) {
    counters.bvh_primitives_built += prim_ids_.size();  // what the rebuild it stands for counts
  } else {
    bvh_ = kernels::build_lbvh(backend_, geometry, prim_ids_, counters);
    bvh_built_for_share_ = true;
  }
  params_ = BounceParams{plan_.physical.seed, std::uint32_t(frame), std::uint32_t(plan_.cycle.bounce_limit)};
  return dev.launch(share_.triangles.size() + share_.spheres.size(), dev.lbvh_build_primitives_per_s);
}

void LeafBouncer::bounce(std::vector<Photon>& photons, BounceBatch& out, WorkCounters& counters) {
  const GeometryView geometry{share_.triangles.data(), std::uint32_t(share_.triangles.size()), share_.spheres.data(),
                              std::uint32_t(share_.spheres.size())};
  const SceneView scene{geometry, share_.materials.data(), std::uint32_t(share_.materials.size())};
  const std::uint64_t nodes_before = counters.bvh_nodes_visited;
  streams_ = kernels::PhotonStreams::from(photons);
  // bounce_limit slots per photon are always enough (a photon arrives with bounce >= 0).
  kernels::bounce_photons(backend_, share_.leaf_box, bvh_, scene, params_, std::uint32_t(plan_.cycle.bounce_limit),
                          streams_, output_, counters);
  out.left.clear();
  out.report = SlaveRoundReport{};
  for (std::uint32_t i = 0; i < streams_.size(); ++i) {
    photons[i] = streams_.get(i);
    const Photon& p = photons[i];
    switch (BounceOutcome(output_.outcome[i])) {
      case BounceOutcome::LeftLeaf:
        // Test hook: a lossy slave, so that the master's conservation check is seen to fail.
        if (plan_.physical.test_drop_every > 0 &&
            ++returned_count_ % std::uint64_t(plan_.physical.test_drop_every) == 0)
          break;
        out.left.push_back(p);
        break;
      case BounceOutcome::Absorbed:
        (p.flags & kPhotonFlagNumericalError) ? out.report.numerical++ : out.report.absorbed++;
        break;
      case BounceOutcome::CutAtLimit:
        out.report.cut_at_limit++;
        break;
      case BounceOutcome::Escaped:
      case BounceOutcome::HitBufferFull:
        throw std::logic_error("bounce: outcome impossible inside a leaf with a full hit budget");
    }
  }
  out.hits.swap(output_.hits);
  out.stored = out.hits.size();
  out.bvh_nodes = counters.bvh_nodes_visited - nodes_before;
}

std::size_t LeafBouncer::memory_bytes() const {
  return share_.bytes() + held_bytes(bvh_.nodes) + held_bytes(bvh_.prim_ids) + held_bytes(bvh_.prims) +
         held_bytes(prim_ids_) + held_bytes(streams_.floats) + held_bytes(streams_.id) + held_bytes(streams_.bounce) +
         held_bytes(streams_.flags) + held_bytes(output_.outcome) + held_bytes(output_.hits_written) +
         held_bytes(output_.hits);
}

}  // namespace gisim
