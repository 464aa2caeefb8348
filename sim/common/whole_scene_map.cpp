#include "common/whole_scene_map.hpp"

#include "bounce_interleaved.hpp"
#include "emission.hpp"

#include <algorithm>

namespace gisim {

std::vector<Hit> trace_whole_scene_map(const Scene& scene, std::uint32_t photons, std::uint32_t seed,
                                       std::uint32_t frame, int bounce_limit) {
  WorkCounters counters;
  const WholeScene whole = build_whole_scene(scene, counters);
  const SceneView view = whole.scene_view(scene);
  const LightTable table = build_light_table(scene.lights, photons);
  const BounceParams params{seed, frame, std::uint32_t(bounce_limit)};
  // bounce_whole_scene on each photon, a batch of photons at a time with their queries interleaved
  // (the outcome, Escaped for LeftLeaf there, is not needed here).
  const std::uint32_t slots = std::uint32_t(bounce_limit) + 1;
  std::vector<Hit> hits, buffer(std::size_t(kBounceInterleavedBatch) * slots);
  std::vector<Photon> batch(kBounceInterleavedBatch);
  std::vector<BounceResult> results(kBounceInterleavedBatch);
  for (std::uint32_t first = 0; first < photons; first += kBounceInterleavedBatch) {
    const std::uint32_t count = std::min(photons - first, kBounceInterleavedBatch);
    for (std::uint32_t k = 0; k < count; ++k) batch[k] = emit_photon(table.view(), seed, frame, first + k);
    bounce_photons_interleaved(batch.data(), count, whole.leaf_view(), view, params, buffer.data(), slots,
                               results.data(), counters);
    for (std::uint32_t k = 0; k < count; ++k) {
      const Hit* mine = buffer.data() + std::size_t(k) * slots;
      hits.insert(hits.end(), mine, mine + results[k].hits_written);
    }
  }
  return hits;
}

}  // namespace gisim
