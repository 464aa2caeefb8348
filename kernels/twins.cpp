// CPU twins: the kernels' GISIM_HD bodies (kernel_bodies.hpp) in a loop on the calling thread, in index
// order. Same bodies as the CUDA kernels, so the same integer decisions; kernel_s is the loop's wall time.
// The bounce runs bounce_photon's steps for many photons at once (core's bounce_interleaved.hpp), so
// that one photon's closest-hit query need not wait alone on memory: the same photons, hits and counts.
#include "backends.hpp"
#include "bounce_interleaved.hpp"
#include "kernel_bodies.hpp"

#include <algorithm>
#include <chrono>
#include <memory>
#include <stdexcept>
#include <string>

namespace gisim::kernels::twin {

namespace {
double now_s() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

struct Stopwatch {
  KernelTiming* timing;
  double t0 = now_s();
  ~Stopwatch() {
    if (timing) {
      *timing = KernelTiming{};
      timing->kernel_s = now_s() - t0;
    }
  }
};
}  // namespace

void emit_photons(const LightTable& lights, std::uint32_t seed, std::uint32_t frame, std::uint32_t first_id,
                  std::uint32_t count, PhotonStreams& out, WorkCounters& counters, KernelTiming* timing) {
  if (std::uint64_t(first_id) + count > lights.photon_count())
    throw std::invalid_argument("emit_photons: photons " + std::to_string(first_id) + ".." +
                                std::to_string(std::uint64_t(first_id) + count) + " beyond the light table's " +
                                std::to_string(lights.photon_count()));
  out.resize(count);
  Stopwatch sw{timing};
  const LightTableView lv = lights.view();
  const PhotonSoA s = out.view();
  for (std::uint32_t i = 0; i < count; ++i) emit_body(i, lv, seed, frame, first_id, s);
  counters.photons_emitted += count;
}

void bin_photons(const KdTreeView& tree, PhotonStreams& photons, bool skip_empty, BinOutput& out,
                 WorkCounters& counters, KernelTiming* timing) {
  const std::uint32_t n = photons.size();
  out.leaf.resize(n);
  out.t_enter.resize(n);
  Stopwatch sw{timing};
  const PhotonSoA s = photons.view();
  for (std::uint32_t i = 0; i < n; ++i) bin_body(i, tree, s, skip_empty, out.leaf.data(), out.t_enter.data(), counters);
}

void bounce_photons(const AABB& leaf_box, const Lbvh& bvh, const SceneView& scene, const BounceParams& params,
                    std::uint32_t hit_slots, PhotonStreams& photons, BounceOutput& out, WorkCounters& counters,
                    KernelTiming* timing) {
  const std::uint32_t n = photons.size();
  out.outcome.resize(n);
  out.hits_written.resize(n);
  out.hits.clear();
  Stopwatch sw{timing};
  const LeafView leaf{leaf_box, bvh.view()};
  const PhotonSoA s = photons.view();
  // The kernel's per-photon work (bounce_body: load, bounce_photon, store) for a batch of photons at a
  // time, their closest-hit queries interleaved on this thread; then the batch's hits appended in photon
  // order (the kernel's compaction).
  const std::uint32_t slots_per_photon = std::max<std::uint32_t>(hit_slots, 1u);
  std::vector<Photon> batch(kBounceInterleavedBatch);
  std::vector<BounceResult> results(kBounceInterleavedBatch);
  std::vector<Hit> slots(std::size_t(kBounceInterleavedBatch) * slots_per_photon);
  for (std::uint32_t first = 0; first < n; first += kBounceInterleavedBatch) {
    const std::uint32_t count = std::min(n - first, kBounceInterleavedBatch);
    for (std::uint32_t k = 0; k < count; ++k) batch[k] = load_photon(s, first + k);
    bounce_photons_interleaved(batch.data(), count, leaf, scene, params, slots.data(), hit_slots, results.data(),
                               counters);
    for (std::uint32_t k = 0; k < count; ++k) {
      store_photon(s, first + k, batch[k]);
      out.outcome[first + k] = static_cast<std::uint8_t>(results[k].outcome);
      out.hits_written[first + k] = results[k].hits_written;
      const Hit* mine = slots.data() + std::size_t(k) * hit_slots;
      out.hits.insert(out.hits.end(), mine, mine + results[k].hits_written);
    }
  }
}

Lbvh build_lbvh(const GeometryView& g, const std::vector<std::uint32_t>& prim_ids, WorkCounters& counters,
                KernelTiming* timing) {
  Lbvh out;
  std::vector<std::uint32_t> sorted;
  const LbvhInput input = lbvh_input(g, prim_ids, sorted, counters);
  if (input.count == 0) return out;
  const std::uint32_t n = input.count;
  const std::uint32_t* ids = input.ids;
  Stopwatch sw{timing};
  std::vector<AABB> boxes(n);
  for (std::uint32_t i = 0; i < n; ++i)
    if (!lbvh_prepare_body(i, g, ids, boxes.data())) lbvh_throw_non_finite(ids[i]);
  AABB centres;
  for (std::uint32_t i = 0; i < n; ++i) {
    out.bounds.expand(boxes[i]);
    centres.expand(boxes[i].centre());
  }
  const Vec3 inv = lbvh_inverse_extent(centres);
  std::vector<std::uint64_t> keys(n);
  for (std::uint32_t i = 0; i < n; ++i) lbvh_morton_body(i, boxes.data(), centres.lo, inv, keys.data());
  std::sort(keys.begin(), keys.end());

  // Level-synchronous top-down build over breadth-first node arrays: at most 2n - 1 nodes, in one
  // allocation left uninitialised (pages a smaller tree never reaches are never touched).
  const std::size_t cap = 2 * std::size_t(n);
  const std::unique_ptr<std::uint32_t[]> scratch(new std::uint32_t[5 * cap]);
  const LbvhBuildNodes nd{scratch.get(), scratch.get() + cap, scratch.get() + 2 * cap, scratch.get() + 3 * cap,
                          scratch.get() + 4 * cap};
  std::uint32_t* const size = nd.size;
  std::uint32_t* const preorder = nd.preorder;
  nd.first[0] = 0;
  nd.last[0] = n - 1;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> levels;
  levels.reserve(kBvhStackSize + 1);
  std::uint32_t begin = 0, end = 1;
  while (end > begin) {
    levels.emplace_back(begin, end);
    for (std::uint32_t j = begin; j < end; ++j) lbvh_split_body(j, nd, keys.data());
    std::uint32_t sum = 0;
    for (std::uint32_t j = begin; j < end; ++j) {
      preorder[j] = sum;
      sum += size[j];
    }
    for (std::uint32_t j = begin; j < end; ++j) lbvh_children_body(j, end, nd);
    begin = end;
    end = end + 2 * sum;
  }
  if (levels.size() > std::size_t(kBvhStackSize))
    throw std::runtime_error("build_lbvh: depth " + std::to_string(levels.size()) + " exceeds the traversal stack");
  for (std::size_t l = levels.size(); l-- > 0;)
    for (std::uint32_t j = levels[l].first; j < levels[l].second; ++j) lbvh_size_body(j, nd);
  std::vector<BinaryBvhNode> binary(end);
  preorder[0] = 0;
  for (const auto& lv : levels)
    for (std::uint32_t j = lv.first; j < lv.second; ++j)
      lbvh_place_body(j, nd, keys.data(), boxes.data(), binary.data());
  for (std::size_t l = levels.size(); l-- > 0;)
    for (std::uint32_t j = levels[l].first; j < levels[l].second; ++j) lbvh_box_body(j, nd, binary.data());
  out.prim_ids.resize(n);
  out.prims.resize(n);
  for (std::uint32_t i = 0; i < n; ++i) lbvh_pack_body(i, g, keys.data(), ids, out.prim_ids.data(), out.prims.data());
  // The level-parallel build yields a binary tree; core's collapse makes it the 8-wide tree that
  // bvh_closest_hit traverses, the same way build_lbvh does.
  collapse_binary_lbvh(binary, out);
  return out;
}

}  // namespace gisim::kernels::twin
