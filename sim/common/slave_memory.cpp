#include "common/slave_memory.hpp"

#include <cstdio>

#include "common/round_report.hpp"

#include "bounce.hpp"
#include "lbvh.hpp"

namespace gisim {

double held_geometry_bytes(std::size_t triangles, std::size_t spheres, std::size_t materials) {
  const std::size_t flat =
      sizeof(AABB) + triangles * sizeof(Triangle) + spheres * sizeof(Sphere) + materials * sizeof(SurfaceMaterial);
  return double(flat) + double(triangles + spheres) * (sizeof(BvhNode) + sizeof(PackedPrim) + sizeof(std::uint32_t));
}

std::size_t hits_capacity_bytes(const RunPlan& plan, std::size_t photons) {
  return sizeof(SlaveRoundReport) + photons * std::size_t(plan.cycle.bounce_limit) * hit_bytes(wire_format_of(plan));
}

double partitioned_slave_bytes(const RunPlan& plan, std::size_t triangles, std::size_t spheres, std::size_t materials,
                               std::int64_t photons) {
  return held_geometry_bytes(triangles, spheres, materials) +
         double(photons) * double(photon_bytes(wire_format_of(plan)) * 2 + sizeof(Photon) * 2) +
         double(hits_capacity_bytes(plan, std::size_t(photons)));
}

double group_master_extra_bytes(const RunPlan& plan, const GroupMasterRole& role, std::int64_t photons) {
  const double photon_wire = double(photons) * double(photon_bytes(wire_format_of(plan)));
  const double hits = double(hits_capacity_bytes(plan, std::size_t(photons)));
  const double down = double(role.group_slaves) * sizeof(std::uint32_t) + photon_wire;
  return role.tree_bytes + down + photon_wire + (photon_wire + hits) + (photon_wire + hits);
}

std::string share_over_memory_limit(const RunPlan& plan, int slave, std::size_t triangles, std::size_t spheres,
                                    std::size_t materials, std::int64_t photons,
                                    const std::optional<GroupMasterRole>& role) {
  const double extra = role ? group_master_extra_bytes(plan, *role, photons) : 0.0;
  const double needed = partitioned_slave_bytes(plan, triangles, spheres, materials, photons) + extra;
  const double limit = plan.physical.memory_limit_bytes;
  if (limit <= 0 || needed <= limit) return "";
  const std::string as_group_master = role ? ", and as the group master of " + std::to_string(role->group_slaves) +
                                                 " slaves " + mib_text(extra) +
                                                 " for the k-d tree and its group's bins and replies"
                                           : "";
  return "slave " + std::to_string(slave) + " needs " + mib_text(needed) + " (its " + std::to_string(triangles) +
         " triangles and " + std::to_string(spheres) + " spheres, their BVH and photon buffers for " +
         std::to_string(photons) + " photons" + as_group_master + "), more than the limit of " + mib_text(limit) +
         " per rank";
}

std::string mib_text(double bytes) {
  char text[64];
  std::snprintf(text, sizeof text, "%.1f MiB", bytes / (1024.0 * 1024.0));
  return text;
}

}  // namespace gisim
