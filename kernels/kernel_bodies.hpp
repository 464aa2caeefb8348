#pragma once
// Per-element bodies of the kernels: GISIM_HD functions of an index. A CUDA kernel calls one with
// its thread index; the CPU twin (twins.cpp) calls the same one in a loop. Nothing here allocates,
// throws or calls virtuals (design principle 7); the per-photon physics is core's (emit_photon,
// first_leaf / next_leaf, bounce_photon, morton3_30), called, not copied.
#include "bounce.hpp"
#include "emission.hpp"
#include "kd_walk.hpp"
#include "lbvh.hpp"
#include "photon_soa.hpp"

#include <cfloat>
#include <cstdint>

namespace gisim::kernels {

// ---- emission: photon first_id + i of the frame into stream slot i ----
GISIM_HD inline void emit_body(std::uint32_t i, const LightTableView& lights, std::uint32_t seed, std::uint32_t frame,
                               std::uint32_t first_id, const PhotonSoA& out) {
  store_photon(out, i, emit_photon(lights, seed, frame, first_id + i));
}

// ---- master binning: the leaf photon i enters first ----
// A fresh flight (t_min == 0) takes first_leaf from t = 0; a photon handed back by a slave
// (t_min > 0, the exit distance of the leaf it left) takes next_leaf from t_min, which counts a
// zero-length overlap at the scene boundary as leaving. kNoLeaf: the photon escapes the scene.
GISIM_HD inline void bin_body(std::uint32_t i, const KdTreeView& tree, const PhotonSoA& photons, bool skip_empty,
                              std::uint32_t* leaf_out, float* t_enter_out, WorkCounters& counters) {
  const Ray ray{Vec3{photons.ox[i], photons.oy[i], photons.oz[i]}, Vec3{photons.dx[i], photons.dy[i], photons.dz[i]}};
  const float t_min = photons.t_min[i];
  const LeafEntry e = t_min > 0.f ? next_leaf(tree, ray, t_min, &counters, skip_empty)
                                  : first_leaf(tree, ray, 0.f, FLT_MAX, &counters, skip_empty);
  leaf_out[i] = e.leaf;
  t_enter_out[i] = e.t_enter;
}

// ---- slave bounce: photon i inside one leaf; its hits into its own `slots` slots at my_slots ----
// (the kernel passes hit_slots + i * slots; the twin reuses one photon's worth of slots)
GISIM_HD inline void bounce_body(std::uint32_t i, const LeafView& leaf, const SceneView& scene,
                                 const BounceParams& params, const PhotonSoA& photons, Hit* my_slots,
                                 std::uint32_t slots, std::uint8_t* outcome_out, std::uint32_t* hits_written_out,
                                 WorkCounters& counters) {
  Photon p = load_photon(photons, i);
  const BounceResult r = bounce_photon(p, leaf, scene, params, my_slots, slots, counters);
  store_photon(photons, i, p);
  outcome_out[i] = static_cast<std::uint8_t>(r.outcome);
  hits_written_out[i] = r.hits_written;
}

// Gathers photon i's hits from its slots to out[offset[i] ...] (offset: exclusive prefix sum of counts).
GISIM_HD inline void compact_hits_body(std::uint32_t i, const Hit* hit_slots, std::uint32_t slots,
                                       const std::uint32_t* counts, const std::uint32_t* offset, Hit* out) {
  for (std::uint32_t k = 0; k < counts[i]; ++k) out[offset[i] + k] = hit_slots[std::size_t(i) * slots + k];
}

// ---- LBVH build (see kernels/README.md for the scheme) ----

// Count of leading zero bits, 32 for 0, on both back ends.
GISIM_HD inline int clz32(std::uint32_t x) {
#if defined(__CUDA_ARCH__)
  return __clz(static_cast<int>(x));
#else
  return x == 0u ? 32 : __builtin_clz(x);
#endif
}

// Bounds of primitive ids[i] (ids sorted ascending). Returns false for a primitive with non-finite data
// or bounds (the build then fails on the host, as core's build_lbvh does); ids are range-checked before.
GISIM_HD inline bool lbvh_prepare_body(std::uint32_t i, const GeometryView& g, const std::uint32_t* ids, AABB* boxes) {
  const std::uint32_t id = ids[i];
  boxes[i] = AABB{};
  if (id >= g.triangle_count + g.sphere_count) return false;
  const AABB b = primitive_bounds(g, id);
  bool finite;
  if (id < g.triangle_count) {
    const Triangle& t = g.triangles[id];
    finite = all_finite(t.v0) && all_finite(t.v1) && all_finite(t.v2);
  } else {
    const Sphere& s = g.spheres[id - g.triangle_count];
    finite = all_finite(s.center) && is_finite(s.radius) && s.radius >= 0.f;
  }
  if (!finite || !all_finite(b.lo) || !all_finite(b.hi)) return false;
  boxes[i] = b;
  return true;
}

// Box i's centre as a point box (input of the GPU's reduction to the centres' bounds).
GISIM_HD inline void lbvh_centre_body(std::uint32_t i, const AABB* boxes, AABB* centre_boxes) {
  const Vec3 c = boxes[i].centre();
  centre_boxes[i].lo = c;
  centre_boxes[i].hi = c;
}

// Morton key: (30-bit code of the normalised centre << 32) | i, as core's build_lbvh keys them.
GISIM_HD inline void lbvh_morton_body(std::uint32_t i, const AABB* boxes, Vec3 centres_lo, Vec3 inv_extent,
                                      std::uint64_t* keys) {
  const Vec3 c = (boxes[i].centre() - centres_lo) * inv_extent;
  keys[i] = (static_cast<std::uint64_t>(morton3_30(c.x, c.y, c.z)) << 32) | i;
}

GISIM_HD inline std::uint32_t lbvh_code(const std::uint64_t* keys, std::uint32_t i) {
  return static_cast<std::uint32_t>(keys[i] >> 32);
}

// Split of the sorted range [first, last]: the last index of the left child. The rule of core's
// build_lbvh: equal end codes split at the middle; else at the highest bit where the end codes
// differ (binary search for the last index sharing first's prefix up to and including that bit).
GISIM_HD inline std::uint32_t lbvh_split(const std::uint64_t* keys, std::uint32_t first, std::uint32_t last) {
  const std::uint32_t count = last - first + 1;
  const std::uint32_t cf = lbvh_code(keys, first), cl = lbvh_code(keys, last);
  if (cf == cl) return first + (count / 2) - 1;
  const int prefix = clz32(cf ^ cl);
  std::uint32_t lo = first, hi = last;
  while (hi - lo > 1) {
    const std::uint32_t mid = lo + (hi - lo) / 2;
    if (clz32(cf ^ lbvh_code(keys, mid)) > prefix) lo = mid;
    else hi = mid;
  }
  return lo;
}

// Build-time nodes in breadth-first order (one level after the other). Two arrays double as
// scratch while the levels are built: `size` holds a node's interior flag until the size pass, and
// `preorder` the level's exclusive prefix sum of those flags until the place pass.
struct LbvhBuildNodes {
  std::uint32_t* first;  // sorted range [first, last]
  std::uint32_t* last;
  std::uint32_t* link;      // split pass: last index of the left range; after the children pass: BFS index
                            // of the left child (right = left + 1); leaf: kNoPrimitive throughout
  std::uint32_t* size;      // interior flag (0/1) while building; then nodes in the subtree
  std::uint32_t* preorder;  // level rank while building; then the index in the final depth-first array
};

// Level pass 1: is node j (BFS index) interior, and where does it split.
GISIM_HD inline void lbvh_split_body(std::uint32_t j, const LbvhBuildNodes& nd, const std::uint64_t* keys) {
  const std::uint32_t f = nd.first[j], l = nd.last[j];
  const bool interior = l - f + 1 > kBvhLeafSize;
  nd.link[j] = interior ? lbvh_split(keys, f, l) : kNoPrimitive;
  nd.size[j] = interior ? 1u : 0u;
}

// Level pass 2 (after the exclusive prefix sum of size[] over the level into preorder[]): an interior
// node j writes its children at next_begin + 2 * rank.
GISIM_HD inline void lbvh_children_body(std::uint32_t j, std::uint32_t next_begin, const LbvhBuildNodes& nd) {
  const std::uint32_t s = nd.link[j];
  if (s == kNoPrimitive) return;
  const std::uint32_t c = next_begin + 2u * nd.preorder[j];
  nd.link[j] = c;
  nd.first[c] = nd.first[j];
  nd.last[c] = s;
  nd.first[c + 1] = s + 1;
  nd.last[c + 1] = nd.last[j];
}

// Bottom-up, deepest level first: nodes in the subtree.
GISIM_HD inline void lbvh_size_body(std::uint32_t j, const LbvhBuildNodes& nd) {
  const std::uint32_t c = nd.link[j];
  nd.size[j] = c == kNoPrimitive ? 1u : 1u + nd.size[c] + nd.size[c + 1];
}

// Top-down, root first (preorder[0] = 0 set before): the children's depth-first indices, and node j
// written into its final place: left child next, right child after the left subtree. A leaf gets its
// box here (the union of its primitives' boxes); an interior node's box comes from lbvh_box_body.
GISIM_HD inline void lbvh_place_body(std::uint32_t j, const LbvhBuildNodes& nd, const std::uint64_t* keys,
                                     const AABB* boxes, BinaryBvhNode* nodes) {
  const std::uint32_t p = nd.preorder[j];
  const std::uint32_t c = nd.link[j];
  BinaryBvhNode n;
  if (c == kNoPrimitive) {
    for (std::uint32_t i = nd.first[j]; i <= nd.last[j]; ++i) n.box.expand(boxes[static_cast<std::uint32_t>(keys[i])]);
    n.right_or_first = nd.first[j];
    n.count = nd.last[j] - nd.first[j] + 1;
  } else {
    nd.preorder[c] = p + 1;
    nd.preorder[c + 1] = p + 1 + nd.size[c];
    n.right_or_first = p + 1 + nd.size[c];
    n.count = 0;
  }
  nodes[p] = n;
}

// Bottom-up again, deepest level first: an interior node's box, the union of its children's.
GISIM_HD inline void lbvh_box_body(std::uint32_t j, const LbvhBuildNodes& nd, BinaryBvhNode* nodes) {
  if (nd.link[j] == kNoPrimitive) return;
  const std::uint32_t p = nd.preorder[j];
  AABB b = nodes[p + 1].box;
  b.expand(nodes[nodes[p].right_or_first].box);
  nodes[p].box = b;
}

// Sorted slot i: the primitive's scene id and its data copied into leaf order.
GISIM_HD inline void lbvh_pack_body(std::uint32_t i, const GeometryView& g, const std::uint64_t* keys,
                                    const std::uint32_t* sorted_ids, std::uint32_t* prim_ids, PackedPrim* prims) {
  const std::uint32_t id = sorted_ids[static_cast<std::uint32_t>(keys[i])];
  prim_ids[i] = id;
  prims[i] = pack_primitive(g, id);
}

}  // namespace gisim::kernels
