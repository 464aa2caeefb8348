#pragma once
// Many closest-hit queries traversed side by side on one host thread (host only).
//
// A single query on a large BVH spends most of its time waiting for the next node or leaf to arrive
// from memory: each step depends on the one before. Here up to kBvhInterleavedLanes queries are in
// flight; after a query's step the node or leaf it enters next is prefetched and the other queries
// step while it arrives, so the misses of different queries overlap.
//
// A small tree, mostly in the caches, gains nothing from this: its queries run one after another.
//
// Each query is still advanced by bvh_traversal_step alone, in its own order: it enters the same
// nodes and leaves, tests the same primitives and returns the same (t, primitive) as bvh_closest_hit
// on the same ray, bit for bit, and adds the same counts. Only the order in which different
// queries finish differs.
#include "bvh_traversal.hpp"

#if defined(GISIM_BVH_SSE)
#include <xmmintrin.h>
#endif

namespace gisim {

// Queries in flight at once: enough misses outstanding to cover memory latency, few enough that the
// lanes' traversal stacks stay in the first-level cache.
constexpr int kBvhInterleavedLanes = 16;

// Trees smaller than this many nodes (256 bytes each, about a megabyte, with some 2.5 times as many
// bytes of packed primitives) mostly sit in the caches, where switching between queries costs more
// than the waits it hides: their queries run one after another.
constexpr std::uint32_t kBvhInterleaveMinNodes = 4096;

// Prefetches what the step that enters `ref` will read first: a node's cache lines, or a leaf's
// packed primitives.
GISIM_FORCEINLINE void bvh_prefetch_entry(const BvhView& bvh, BvhRef ref) {
#if defined(GISIM_BVH_SSE)
  if (ref.count == 0) {
    const char* p = reinterpret_cast<const char*>(bvh.nodes + ref.index);
    for (std::size_t line = 0; line < sizeof(BvhNode); line += 64) _mm_prefetch(p + line, _MM_HINT_T0);
  } else {
    const char* first = reinterpret_cast<const char*>(bvh.prims + ref.index);
    const char* last = reinterpret_cast<const char*>(bvh.prims + ref.index + ref.count) - 1;
    for (const char* p = first; p < last; p += 64) _mm_prefetch(p, _MM_HINT_T0);
    _mm_prefetch(last, _MM_HINT_T0);
  }
#else
  (void)bvh;
  (void)ref;
#endif
}

// Runs queries from `source` until it has none left. Source is a class with
//   bool next_query(int lane, Ray& ray, float& t_min, float& t_max)
//     gives the lane its next query, or returns false when the lane has none (it is then not asked
//     again);
//   void query_done(int lane, const ClosestHit& hit)
//     takes the answer of the lane's current query (prim == kNoPrimitive and t == FLT_MAX for a miss).
// Counts as bvh_closest_hit does for each query.
// A tree of fewer than interleave_min_nodes nodes has its queries run one at a time, in lane 0 (tests
// pass 0 to interleave on small trees too).
template <class Source>
void bvh_closest_hits_interleaved(const BvhView& bvh, const GeometryView& g, Source& source, WorkCounters& counters,
                                  std::uint32_t interleave_min_nodes = kBvhInterleaveMinNodes) {
  if (bvh.node_count < interleave_min_nodes) {
    Ray ray;
    float t_min, t_max;
    while (source.next_query(0, ray, t_min, t_max))
      source.query_done(0, bvh_closest_hit(bvh, g, ray, t_min, t_max, counters));
    return;
  }
  BvhTraversal lane[kBvhInterleavedLanes];
  bool busy[kBvhInterleavedLanes];
  int live = 0;
  // Gives lane l its next query that needs a step; answers the trivial ones (root box missed) at once.
  auto start = [&](int l) {
    Ray ray;
    float t_min, t_max;
    while (source.next_query(l, ray, t_min, t_max)) {
      if (bvh_traversal_begin(lane[l], bvh, ray, t_min, t_max)) {
        bvh_prefetch_entry(bvh, lane[l].cur);
        return true;
      }
      source.query_done(l, bvh_traversal_end(lane[l], counters));
    }
    return false;
  };
  for (int l = 0; l < kBvhInterleavedLanes; ++l) live += (busy[l] = start(l));
  while (live > 0) {
    for (int l = 0; l < kBvhInterleavedLanes; ++l) {
      if (!busy[l]) continue;
      if (bvh_traversal_step(lane[l], bvh, g, false)) {
        bvh_prefetch_entry(bvh, lane[l].cur);
        continue;
      }
      source.query_done(l, bvh_traversal_end(lane[l], counters));
      if (!start(l)) {
        busy[l] = false;
        --live;
      }
    }
  }
}

// The closest hits of n rays with t in (t_min, t_max[i]): out[i] is what bvh_closest_hit gives ray i.
void bvh_closest_hits(const BvhView& bvh, const GeometryView& g, const Ray* rays, float t_min, const float* t_max,
                      std::uint32_t n, ClosestHit* out, WorkCounters& counters,
                      std::uint32_t interleave_min_nodes = kBvhInterleaveMinNodes);

}  // namespace gisim
