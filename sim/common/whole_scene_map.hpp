#pragma once
// One frame's photon map traced in this process over the whole scene (no partition, no MPI): the
// reference the distributed cycle equals with the float wire format ("partitioned equals whole"),
// used by `gisim render SCENARIO`.
#include "photon.hpp"
#include "scene.hpp"

#include <cstdint>
#include <vector>

namespace gisim {

std::vector<Hit> trace_whole_scene_map(const Scene& scene, std::uint32_t photons, std::uint32_t seed,
                                       std::uint32_t frame, int bounce_limit);

}  // namespace gisim
