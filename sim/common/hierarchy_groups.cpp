#include "common/hierarchy_groups.hpp"

#include <algorithm>
#include <cmath>

namespace gisim {

int hierarchy_groups_for(const RunPlan& plan, int slaves) {
  const int asked = plan.physical.hierarchy_groups;
  const int groups = asked > 0 ? asked : int(std::lround(std::sqrt(double(slaves))));
  return std::clamp(groups, 1, slaves);
}

std::optional<GroupMasterRole> group_master_role(const RunPlan& plan, int slaves, int slave,
                                                 const Partition& partition) {
  if (plan.cycle.distribution != "hierarchical") return std::nullopt;
  const HierarchyGroups groups(slaves, hierarchy_groups_for(plan, slaves));
  const int group = groups.of(slave);
  if (groups.first(group) != slave) return std::nullopt;
  GroupMasterRole role;
  role.group_slaves = groups.size(group);
  role.tree_bytes = double(partition.nodes.size() * sizeof(KdNode) + partition.leaves.size() * sizeof(KdLeaf) +
                           partition.leaf_primitives.size() * sizeof(std::uint32_t));
  return role;
}

}  // namespace gisim
