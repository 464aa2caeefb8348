#pragma once
// Handing out the partition before the first frame, for the partitioned designs: the master loads
// the scene, partitions it with the SAH k-d tree into one leaf per slave and sends each slave its
// leaf's primitives (design principle 5); a per-rank memory limit the share would exceed is refused
// before anything is sent, naming the scenario key.
#include "common/partition_message.hpp"
#include "common/run_plan.hpp"
#include "common/slave_memory.hpp"
#include "rank/channel.hpp"

#include "bounce.hpp"
#include "emission.hpp"
#include "kdtree.hpp"
#include "scene.hpp"

#include <cstdint>

namespace gisim {

struct PartitionedScene {
  Scene scene;
  Partition partition;
  LightTable lights;  // for the frame's photon count
};

// The plan's scene, partitioned into one k-d leaf per slave, with its light table for `photons`.
PartitionedScene partition_scene(const RunPlan& plan, std::size_t slaves, std::int64_t photons);
// What slave `slave` (0-based) holds of `whole`: its leaf box, primitives and the flattened materials.
SlavePartition slave_share(const PartitionedScene& whole, std::uint32_t slave,
                           const std::vector<SurfaceMaterial>& materials);

// The master's side (rank 0 of the channel); `photons` sizes the memory check and the light table.
PartitionedScene hand_out_partition(const RunPlan& plan, Channel& channel, std::size_t slaves, std::int64_t photons);
// A slave's side: its share.
SlavePartition receive_partition(Channel& channel);

// Refuses (std::runtime_error naming the scenario key and the figures) a share of `triangles` and
// `spheres` that, with its BVH, the photon buffers of `photons` photons and a group master's role if
// the slave has one, exceeds the plan's memory limit per rank (slave_memory.hpp's rule, which
// validate applies first).
void check_share_fits(const RunPlan& plan, std::uint32_t slave, std::size_t triangles, std::size_t spheres,
                      std::size_t materials, std::int64_t photons,
                      const std::optional<GroupMasterRole>& role = std::nullopt);

}  // namespace gisim
