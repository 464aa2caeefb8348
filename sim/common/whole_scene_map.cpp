#include "common/whole_scene_map.hpp"

#include "bounce_interleaved.hpp"
#include "emission.hpp"

#include <algorithm>
#include <thread>

namespace gisim {

namespace {

// Photons [first, last) of the frame: bounce_whole_scene on each, a batch at a time with their
// queries interleaved (the outcome, Escaped for LeftLeaf there, is not needed here).
std::vector<Hit> trace_range(const WholeScene& whole, const SceneView& view, const LightTable& table,
                             const BounceParams& params, std::uint32_t first, std::uint32_t last) {
  WorkCounters counters;
  const std::uint32_t slots = params.max_bounces + 1;
  std::vector<Hit> hits, buffer(std::size_t(kBounceInterleavedBatch) * slots);
  std::vector<Photon> batch(kBounceInterleavedBatch);
  std::vector<BounceResult> results(kBounceInterleavedBatch);
  for (std::uint32_t start = first; start < last; start += kBounceInterleavedBatch) {
    const std::uint32_t count = std::min(last - start, kBounceInterleavedBatch);
    for (std::uint32_t k = 0; k < count; ++k)
      batch[k] = emit_photon(table.view(), params.seed, params.frame, start + k);
    bounce_photons_interleaved(batch.data(), count, whole.leaf_view(), view, params, buffer.data(), slots,
                               results.data(), counters);
    for (std::uint32_t k = 0; k < count; ++k) {
      const Hit* mine = buffer.data() + std::size_t(k) * slots;
      hits.insert(hits.end(), mine, mine + results[k].hits_written);
    }
  }
  return hits;
}

// Below this many photons a range is not worth a thread of its own.
constexpr std::uint32_t kPhotonsPerThread = 16 * kBounceInterleavedBatch;

}  // namespace

std::vector<Hit> trace_whole_scene_map(const Scene& scene, std::uint32_t photons, std::uint32_t seed,
                                       std::uint32_t frame, int bounce_limit, unsigned threads) {
  WorkCounters counters;
  const WholeScene whole = build_whole_scene(scene, counters);
  const SceneView view = whole.scene_view(scene);
  const LightTable table = build_light_table(scene.lights, photons);
  const BounceParams params{seed, frame, std::uint32_t(bounce_limit)};
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = std::max(1u, std::min(threads, photons / kPhotonsPerThread));
  // Range boundaries on whole batches, so each range traces the batches one thread alone would.
  const std::uint32_t batches = (photons + kBounceInterleavedBatch - 1) / kBounceInterleavedBatch;
  std::vector<std::vector<Hit>> parts(threads);
  std::vector<std::thread> workers;
  for (unsigned t = 0; t < threads; ++t) {
    const std::uint32_t first =
        std::min(photons, std::uint32_t(std::uint64_t(batches) * t / threads) * kBounceInterleavedBatch);
    const std::uint32_t last =
        std::min(photons, std::uint32_t(std::uint64_t(batches) * (t + 1) / threads) * kBounceInterleavedBatch);
    auto work = [&, t, first, last] { parts[t] = trace_range(whole, view, table, params, first, last); };
    if (t + 1 == threads) work();
    else workers.emplace_back(work);
  }
  for (auto& w : workers) w.join();
  std::vector<Hit> hits = std::move(parts.front());
  for (unsigned t = 1; t < threads; ++t) hits.insert(hits.end(), parts[t].begin(), parts[t].end());
  return hits;
}

}  // namespace gisim
