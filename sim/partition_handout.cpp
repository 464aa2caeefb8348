#include "partition_handout.hpp"

#include "design.hpp"
#include "leaf_bouncer.hpp"
#include "slave_memory.hpp"

#include "scene_loader.hpp"
#include "wire_format.hpp"

#include <stdexcept>
#include <string>

namespace gisim {

namespace {
constexpr int kTagPartition = 15;

}  // namespace

std::size_t hits_capacity_bytes(const RunPlan& plan, std::size_t photons) {
  return sizeof(SlaveRoundReport) +
         photons * std::size_t(plan.cycle.bounce_limit) * hit_bytes(wire_format_of(plan));
}

PartitionedScene partition_scene(const RunPlan& plan, std::size_t slaves, std::int64_t photons) {
  PartitionedScene out;
  out.scene = load_scene(plan.physical.scene_file);
  PartitionOptions options;
  options.leaf_count = std::uint32_t(slaves);
  options.slave_count = std::uint32_t(slaves);
  out.partition = build_partition(out.scene, options);
  out.lights = build_light_table(out.scene.lights, std::uint32_t(photons));
  return out;
}

SlavePartition slave_share(const PartitionedScene& whole, std::uint32_t slave,
                           const std::vector<SurfaceMaterial>& materials) {
  const SlaveScene part = extract_slave_scene(whole.scene, whole.partition, slave);
  SlavePartition share;
  share.leaf_box = whole.partition.leaves[whole.partition.leaves_of_slave(slave).at(0)].box;
  share.triangles = part.scene.triangles;
  share.spheres = part.scene.spheres;
  share.materials = materials;
  return share;
}

PartitionedScene hand_out_partition(const RunPlan& plan, Channel& channel, std::size_t slaves, std::int64_t photons) {
  PartitionedScene out = partition_scene(plan, slaves, photons);
  const WireFormat format = wire_format_of(plan);
  const auto materials = flatten_materials(out.scene.materials);
  for (std::uint32_t s = 0; s < slaves; ++s) {
    const SlavePartition share = slave_share(out, s, materials);
    const std::vector<std::uint8_t> message = encode_partition(share);
    // Checked against what the slave will hold: its share and its BVH, and its photon buffers.
    const double needed = held_geometry_bytes(share.triangles.size(), share.spheres.size(), share.materials.size()) +
                          double(photons) * double(photon_bytes(format) * 2 + sizeof(Photon) * 2) +
                          double(hits_capacity_bytes(plan, std::size_t(photons)));
    if (plan.physical.memory_limit_bytes > 0 && needed > plan.physical.memory_limit_bytes)
      throw std::runtime_error(plan.physical.memory_limit_source + ": slave " + std::to_string(s + 1) + " needs " +
                               mib_text(needed) + " (its " + std::to_string(share.triangles.size()) + " triangles and " +
                               std::to_string(share.spheres.size()) +
                               " spheres, their BVH and photon buffers), more than the limit of " +
                               mib_text(plan.physical.memory_limit_bytes) + " per rank");
    const std::uint64_t size = message.size();
    channel.send(&size, sizeof size, int(s) + 1, kTagPartition);
    channel.send(message.data(), message.size(), int(s) + 1, kTagPartition);
  }
  return out;
}

SlavePartition receive_partition(Channel& channel) {
  // Size first, then the share: no probing (see channel.hpp).
  std::uint64_t size = 0;
  channel.receive(&size, sizeof size, 0, kTagPartition);
  std::vector<std::uint8_t> message(size);
  channel.receive(message.data(), message.size(), 0, kTagPartition);
  return decode_partition(message);
}

}  // namespace gisim
