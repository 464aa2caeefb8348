#include "common/whole_scene_map.hpp"

#include "bounce.hpp"
#include "emission.hpp"

namespace gisim {

std::vector<Hit> trace_whole_scene_map(const Scene& scene, std::uint32_t photons, std::uint32_t seed,
                                       std::uint32_t frame, int bounce_limit) {
  WorkCounters counters;
  const WholeScene whole = build_whole_scene(scene, counters);
  const SceneView view = whole.scene_view(scene);
  const LightTable table = build_light_table(scene.lights, photons);
  const BounceParams params{seed, frame, std::uint32_t(bounce_limit)};
  std::vector<Hit> hits, buffer(std::size_t(bounce_limit) + 1);
  for (std::uint32_t i = 0; i < photons; ++i) {
    Photon p = emit_photon(table.view(), seed, frame, i);
    const BounceResult r =
        bounce_whole_scene(p, whole.leaf_view(), view, params, buffer.data(), std::uint32_t(buffer.size()), counters);
    hits.insert(hits.end(), buffer.begin(), buffer.begin() + r.hits_written);
  }
  return hits;
}

}  // namespace gisim
