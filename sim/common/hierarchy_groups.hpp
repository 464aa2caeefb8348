#pragma once
// The hierarchical design's grouping of slaves, shared by its ranks and by the checks made before a
// run (a group master holds more than a slave, and validate must find the same group masters).
#include "common/run_plan.hpp"

#include "kdtree.hpp"

#include <algorithm>
#include <cstdint>
#include <optional>

namespace gisim {

// The slaves (ranks 1..slaves) cut into `groups` runs as even as they go, the longer runs first.
// Arithmetic, not a table: no rank holds per-slave state for the grouping.
class HierarchyGroups {
 public:
  HierarchyGroups(int slaves, int groups) : count_(groups), base_(slaves / groups), longer_(slaves % groups) {}
  int count() const { return count_; }
  int size(int g) const { return base_ + (g < longer_ ? 1 : 0); }
  int first(int g) const { return 1 + g * base_ + std::min(g, longer_); }  // also the group master's rank
  int of(int slave) const {
    const int s = slave - 1, split = longer_ * (base_ + 1);
    return s < split ? s / (base_ + 1) : longer_ + (s - split) / base_;
  }

 private:
  int count_, base_, longer_;
};

// cycle.hierarchy.groups, or round(sqrt(slaves)) when the plan leaves it at 0; 1..slaves.
int hierarchy_groups_for(const RunPlan& plan, int slaves);

// What a group master holds beyond its own share as a slave.
struct GroupMasterRole {
  int group_slaves = 0;   // the slaves of its group, itself included
  double tree_bytes = 0;  // the k-d tree it bins with
};

// The role of slave `slave` (1-based) of `slaves` when the plan's design is hierarchical and that
// slave masters its group; none otherwise.
std::optional<GroupMasterRole> group_master_role(const RunPlan& plan, int slaves, int slave,
                                                 const Partition& partition);

}  // namespace gisim
