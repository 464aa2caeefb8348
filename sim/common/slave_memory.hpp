#pragma once
// What a slave needs to hold geometry and its photon buffers, estimated before anything is sent: the
// run refuses a memory limit with it (the designs), and so does `validate` (scenario.cpp) with the
// same figures, from the same partition.
#include "common/hierarchy_groups.hpp"
#include "common/run_plan.hpp"

#include <cstddef>
#include <cstdint>
#include <string>

namespace gisim {

// A slave holding `triangles`, `spheres` and `materials`: the flat arrays and its leaf box, a BVH of
// at most one node per primitive (every node has two children or more) and one packed copy and one
// id per primitive.
double held_geometry_bytes(std::size_t triangles, std::size_t spheres, std::size_t materials);

// Bytes a slave may need for the hits of `photons` photons of one batch: its round report and at
// most one hit per bounce of each.
std::size_t hits_capacity_bytes(const RunPlan& plan, std::size_t photons);

// A slave of a partitioned design (master, peer_to_peer) with that share, in cells of `photons`
// photons: its geometry as above, a frame's photons on the wire and unpacked, in and out, and room
// for every hit of every bounce.
double partitioned_slave_bytes(const RunPlan& plan, std::size_t triangles, std::size_t spheres, std::size_t materials,
                               std::int64_t photons);

// What a group master of the hierarchical design holds beyond its share, in cells of `photons`
// photons: the k-d tree, and since the top master may send one group every photon of a frame, the
// group's message from the top master, its bins for its slaves, its slaves' replies (photons and
// hits) and its own reply up (photons and hits).
double group_master_extra_bytes(const RunPlan& plan, const GroupMasterRole& role, std::int64_t photons);

// Why slave `slave` (1-based) with that share, and a group master's role if it has one, does not fit
// the plan's memory limit per rank ("slave 2 needs 40.0 MiB (its ...), more than the limit of 16.0 MiB
// per rank"); "" when it fits or there is no limit. The run refuses with it before sending anything,
// validate before running anything.
std::string share_over_memory_limit(const RunPlan& plan, int slave, std::size_t triangles, std::size_t spheres,
                                    std::size_t materials, std::int64_t photons,
                                    const std::optional<GroupMasterRole>& role = std::nullopt);

// "12.5 MiB": bytes as the memory-limit messages print them.
std::string mib_text(double bytes);

}  // namespace gisim
