#pragma once
// A lower bound on the memory a run will take, known before it starts, so that validate refuses a
// sweep that could only end in std::bad_alloc minutes later (issue 14). Lower bound: only the
// buffers whose size follows from the scenario alone (photon and hit buffers, the scene's
// primitives); anything that depends on the partition comes on top.
#include "common/run_plan.hpp"
#include "photon.hpp"
#include "scene.hpp"
#include "wire_format.hpp"

#include <cstdint>
#include <string>

namespace gisim {

struct MemoryEstimate {
  int machines = 0;  // the cell that needs the most
  std::int64_t photons = 0;
  double master_bytes = 0;  // rank 0 holds
  double slave_bytes = 0;   // each slave rank holds
  // Physical traffic: the receive bounds each slave must be able to take (every photon of a frame,
  // one hit per bounce), which a per-rank memory limit is checked against; the bounds are reserved
  // as address space and held only as far as messages fill them (receive_buffer.hpp).
  double slave_bound_bytes = 0;
  double total_bytes() const { return master_bytes + slave_bytes * machines; }
};

// The largest over `plan`'s cells. `triangles` and `spheres` count the scene's primitives
// (physical traffic only).
MemoryEstimate estimate_run_memory(const RunPlan& plan, std::size_t triangles, std::size_t spheres);

// This machine's physical memory in bytes (0 when unknown).
double physical_memory_bytes();

// The hits a whole-scene map (whole_scene_map.hpp) of `photons` photons will hold, estimated from a
// sample of photons traced as the map's are, for refusing a map that cannot fit before minutes of
// tracing end in std::bad_alloc. The sample is traced only when the map could outgrow
// `budget_bytes` at `bytes_per_hit` with every photon storing a hit per bounce.
double estimated_whole_scene_hits(const Scene& scene, std::uint64_t photons, std::uint32_t seed, int bounce_limit,
                                  double bytes_per_hit, double budget_bytes);

// What a reference map holds at its peak, per hit: the traced hits, the sorted copy and the packed
// records photon_map_file writes. A render holds the traced hits.
constexpr double kReferenceMapBytesPerHit = 2.0 * sizeof(Hit) + double(kFloatHitBytes);
constexpr double kRenderMapBytesPerHit = double(sizeof(Hit));

// "" when such a map fits this machine's memory at `bytes_per_hit`, else what it needs, with the figures.
std::string whole_scene_map_memory_problem(const Scene& scene, std::uint64_t photons, std::uint32_t seed,
                                           int bounce_limit, double bytes_per_hit);

}  // namespace gisim
