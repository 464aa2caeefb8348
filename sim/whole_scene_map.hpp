#pragma once
// One frame's photon map traced in this process over the whole scene (no partition, no MPI): the
// reference the distributed cycle equals with the float wire format ("partitioned equals whole"),
// used by `gisim render SCENARIO`.
#include "photon.hpp"
#include "scene.hpp"
#include "wire_format.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace gisim {

std::vector<Hit> trace_whole_scene_map(const Scene& scene, std::uint32_t photons, std::uint32_t seed,
                                       std::uint32_t frame, int bounce_limit);

// The hits a whole-scene map of `photons` photons will hold, estimated from a sample of photons
// traced as the map's are, for refusing a map that cannot fit before
// minutes of tracing end in std::bad_alloc. The sample is traced only when the map could outgrow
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
