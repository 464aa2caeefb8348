#include "rank/partition_handout.hpp"

#include "common/slave_memory.hpp"
#include "rank/design.hpp"
#include "rank/leaf_bouncer.hpp"

#include "scene_loader.hpp"
#include "wire_format.hpp"

#include <stdexcept>
#include <string>

namespace gisim {

namespace {
constexpr int kTagPartition = 1;  // a shared tag (common/design_catalogue.hpp: kSharedTags)

}  // namespace

void check_share_fits(const RunPlan& plan, std::uint32_t slave, std::size_t triangles, std::size_t spheres,
                      std::size_t materials, std::int64_t photons, const std::optional<GroupMasterRole>& role) {
  const std::string over = share_over_memory_limit(plan, int(slave), triangles, spheres, materials, photons, role);
  if (!over.empty()) throw std::runtime_error(plan.physical.memory_limit_source + ": " + over);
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
  const auto materials = flatten_materials(out.scene.materials);
  for (std::uint32_t s = 0; s < slaves; ++s) {
    const SlavePartition share = slave_share(out, s, materials);
    const std::vector<std::uint8_t> message = encode_partition(share);
    // Checked against what the slave will hold (validate checks the same, so a validated scenario
    // never gets here).
    check_share_fits(plan, s + 1, share.triangles.size(), share.spheres.size(), share.materials.size(), photons,
                     group_master_role(plan, int(slaves), int(s) + 1, out.partition));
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
