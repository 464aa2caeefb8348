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

void check_share_fits(const RunPlan& plan, std::uint32_t slave, std::size_t triangles, std::size_t spheres,
                      std::size_t materials, std::int64_t photons) {
  const std::string over = share_over_memory_limit(plan, int(slave), triangles, spheres, materials, photons);
  if (!over.empty()) throw std::runtime_error(plan.physical.memory_limit_source + ": " + over);
}

PartitionedScene hand_out_partition(const RunPlan& plan, Channel& channel, std::size_t slaves, std::int64_t photons) {
  PartitionedScene out;
  out.scene = load_scene(plan.physical.scene_file);
  PartitionOptions options;
  options.leaf_count = std::uint32_t(slaves);
  options.slave_count = std::uint32_t(slaves);
  out.partition = build_partition(out.scene, options);
  out.lights = build_light_table(out.scene.lights, std::uint32_t(photons));
  const auto materials = flatten_materials(out.scene.materials);
  for (std::uint32_t s = 0; s < slaves; ++s) {
    const SlaveScene slave = extract_slave_scene(out.scene, out.partition, s);
    SlavePartition share;
    share.leaf_box = out.partition.leaves[out.partition.leaves_of_slave(s).at(0)].box;
    share.triangles = slave.scene.triangles;
    share.spheres = slave.scene.spheres;
    share.materials = materials;
    const std::vector<std::uint8_t> message = encode_partition(share);
    // Checked against what the slave will hold (validate checks the same, so a validated scenario
    // never gets here).
    check_share_fits(plan, s + 1, share.triangles.size(), share.spheres.size(), share.materials.size(), photons);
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
