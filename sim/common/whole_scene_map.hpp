#pragma once
// One frame's photon map traced in this process over the whole scene (no partition, no MPI): the
// reference the distributed cycle equals with the float wire format ("partitioned equals whole"),
// used by `gisim render SCENARIO` and for reference maps.
#include "photon.hpp"
#include "scene.hpp"

#include <cstdint>
#include <vector>

namespace gisim {

// `threads`: how many trace contiguous ranges of the photons at once (0: one per hardware thread).
// Each photon's path depends on its index only, so the map is the same hit for hit, in photon order,
// whatever the count.
std::vector<Hit> trace_whole_scene_map(const Scene& scene, std::uint32_t photons, std::uint32_t seed,
                                       std::uint32_t frame, int bounce_limit, unsigned threads = 0);

}  // namespace gisim
