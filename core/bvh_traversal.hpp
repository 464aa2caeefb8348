#pragma once
// Closest-hit traversal of an Lbvh (host and device).
//
// A fixed stack of kBvhStackSize entries, nearer child first, counting bvh_nodes_visited (interior
// nodes and leaves entered) and primitives_tested. Ties in t go to the lower primitive id, so the
// answer does not depend on the tree's shape: a BVH over any superset of the primitives a ray can
// reach returns the same (t, primitive) bit for bit — what "partitioned equals whole" needs.
//
// The traversal is a state (BvhTraversal) advanced one node or leaf at a time (bvh_traversal_step).
// On the host the slab tests of a node's eight children and the triangle tests of a leaf run as SSE
// code (the slab tests as one AVX pass where the translation unit is built with AVX); the device runs
// the portable loops. Every form performs the same float operations in the same order (no FMA: the
// build forbids contraction), so they return the same hits and the same counts, and tests compare
// them bit for bit.
#include "lbvh.hpp"

// The host's SIMD slab test (SSE2 is part of x86-64); GISIM_BVH_SCALAR forces the portable loop.
#if !defined(__CUDA_ARCH__) && defined(__SSE2__) && !defined(GISIM_BVH_SCALAR)
#define GISIM_BVH_SSE 1
#include <emmintrin.h>
#include <xmmintrin.h>
#if defined(__AVX__)
#include <immintrin.h>
#endif
#endif

namespace gisim {

// The next float above a non-negative x (inline: nextafterf is a libm call in the innermost loop).
GISIM_HD inline float next_float_up(float x) {
  if (!(x < FLT_MAX)) return x == FLT_MAX ? INFINITY : x;
  std::uint32_t b;
  std::memcpy(&b, &x, 4);
  b = x == 0.f ? 1u : b + 1u;
  float y;
  std::memcpy(&y, &b, 4);
  return y;
}

struct ClosestHit {
  float t = FLT_MAX;
  std::uint32_t prim = kNoPrimitive;
};

// A ray prepared for slab tests: its origin, the reciprocals of its direction, and per axis whether a
// box's near plane is its high one. The choice goes by the reciprocal's sign bit, so a -0 component
// (reciprocal -inf) is handled like a negative one: a ray parallel to a slab then gets -inf or NaN on
// the near side and +inf or NaN on the far side, and NaN is ignored — inside the closed slab it passes,
// outside it misses, for either sign of zero. Sorting the two distances instead would pair NaN with
// -inf on the far side and miss a box the ray runs along.
struct SlabRay {
  Vec3 o, inv;
  bool near_is_hi[3];
};

GISIM_HD inline SlabRay slab_ray(const Ray& ray) {
  SlabRay r;
  r.o = ray.origin;
  r.inv = Vec3{1.f / ray.direction.x, 1.f / ray.direction.y, 1.f / ray.direction.z};
  for (int axis = 0; axis < 3; ++axis) {
    std::uint32_t bits;
    std::memcpy(&bits, &r.inv[axis], 4);
    r.near_is_hi[axis] = (bits >> 31) != 0;  // the sign bit: set for -0's reciprocal -inf too
  }
  return r;
}

// Entry distance into a box over (t_min, t_max), or FLT_MAX for a miss. The far distance is inflated by
// 1 + 2 gamma(3) so rounding never culls a box the ray touches (the rule of intersect_box). A box
// with lo = +inf and hi = -inf (an unused child slot) is missed by every finite ray.
GISIM_HD inline float bvh_box_entry(const AABB& b, const SlabRay& r, float t_min, float t_max) {
  float t0 = t_min, t1 = t_max;
  const float inflate = 1.f + 2.f * rounding_gamma(3);
  for (int axis = 0; axis < 3; ++axis) {
    const float tn = ((r.near_is_hi[axis] ? b.hi[axis] : b.lo[axis]) - r.o[axis]) * r.inv[axis];
    const float tf = ((r.near_is_hi[axis] ? b.lo[axis] : b.hi[axis]) - r.o[axis]) * r.inv[axis] * inflate;
    t0 = tn > t0 ? tn : t0;  // a NaN leaves the bound as it was
    t1 = tf < t1 ? tf : t1;
  }
  return t0 <= t1 ? t0 : FLT_MAX;
}

// A node's child planes in the order the ray meets them: per axis the near and far planes' arrays.
struct NodePlanes {
  const float *near_x, *far_x, *near_y, *far_y, *near_z, *far_z;
};

GISIM_HD inline NodePlanes node_planes(const BvhNode& n, const SlabRay& r) {
  NodePlanes p;
  p.near_x = r.near_is_hi[0] ? n.hi_x : n.lo_x;
  p.far_x = r.near_is_hi[0] ? n.lo_x : n.hi_x;
  p.near_y = r.near_is_hi[1] ? n.hi_y : n.lo_y;
  p.far_y = r.near_is_hi[1] ? n.lo_y : n.hi_y;
  p.near_z = r.near_is_hi[2] ? n.hi_z : n.lo_z;
  p.far_z = r.near_is_hi[2] ? n.lo_z : n.hi_z;
  return p;
}

// Slab tests of a node's children over (t_min, t_best): writes each child's entry distance and returns
// the mask of children hit, by the rules of bvh_box_entry (the same answers, bit for bit). Unused slots
// (lo +inf, hi -inf) are never hit. The portable form (the device's, and the reference in tests):
GISIM_HD inline unsigned bvh_child_entries_scalar(const BvhNode& n, const SlabRay& r, float t_min, float t_best,
                                                  float* entry) {
  const NodePlanes pl = node_planes(n, r);
  const float inflate = 1.f + 2.f * rounding_gamma(3);
  unsigned hit_mask = 0;
  for (int c = 0; c < kBvhWidth; ++c) {
    const float nx = (pl.near_x[c] - r.o.x) * r.inv.x, fx = (pl.far_x[c] - r.o.x) * r.inv.x * inflate;
    const float ny = (pl.near_y[c] - r.o.y) * r.inv.y, fy = (pl.far_y[c] - r.o.y) * r.inv.y * inflate;
    const float nz = (pl.near_z[c] - r.o.z) * r.inv.z, fz = (pl.far_z[c] - r.o.z) * r.inv.z * inflate;
    float t0 = t_min, t1 = t_best;
    t0 = nx > t0 ? nx : t0;
    t0 = ny > t0 ? ny : t0;
    t0 = nz > t0 ? nz : t0;
    t1 = fx < t1 ? fx : t1;
    t1 = fy < t1 ? fy : t1;
    t1 = fz < t1 ? fz : t1;
    entry[c] = t0;
    hit_mask |= unsigned(t0 <= t1) << c;
  }
  return hit_mask;
}

#if defined(GISIM_BVH_SSE)
// The host's form: the very same operations four children at a time (maxps(a, b) is a > b ? a : b and
// minps(a, b) is a < b ? a : b, so NaN is handled alike).
inline unsigned bvh_child_entries_sse(const BvhNode& n, const SlabRay& r, float t_min, float t_best, float* entry) {
  const NodePlanes pl = node_planes(n, r);
  const __m128 ox = _mm_set1_ps(r.o.x), oy = _mm_set1_ps(r.o.y), oz = _mm_set1_ps(r.o.z);
  const __m128 ix = _mm_set1_ps(r.inv.x), iy = _mm_set1_ps(r.inv.y), iz = _mm_set1_ps(r.inv.z);
  const __m128 inflate = _mm_set1_ps(1.f + 2.f * rounding_gamma(3));
  const __m128 tmin = _mm_set1_ps(t_min), tbest = _mm_set1_ps(t_best);
  unsigned hit_mask = 0;
  for (int c = 0; c < kBvhWidth; c += 4) {
    const __m128 nx = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(pl.near_x + c), ox), ix);
    const __m128 ny = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(pl.near_y + c), oy), iy);
    const __m128 nz = _mm_mul_ps(_mm_sub_ps(_mm_load_ps(pl.near_z + c), oz), iz);
    const __m128 fx = _mm_mul_ps(_mm_mul_ps(_mm_sub_ps(_mm_load_ps(pl.far_x + c), ox), ix), inflate);
    const __m128 fy = _mm_mul_ps(_mm_mul_ps(_mm_sub_ps(_mm_load_ps(pl.far_y + c), oy), iy), inflate);
    const __m128 fz = _mm_mul_ps(_mm_mul_ps(_mm_sub_ps(_mm_load_ps(pl.far_z + c), oz), iz), inflate);
    const __m128 t0 = _mm_max_ps(nz, _mm_max_ps(ny, _mm_max_ps(nx, tmin)));
    const __m128 t1 = _mm_min_ps(fz, _mm_min_ps(fy, _mm_min_ps(fx, tbest)));
    _mm_storeu_ps(entry + c, t0);
    hit_mask |= unsigned(_mm_movemask_ps(_mm_cmple_ps(t0, t1))) << c;
  }
  return hit_mask;
}
#endif

#if defined(GISIM_BVH_SSE) && defined(__AVX__)
// The same operations on all eight children in one 256-bit pass (_CMP_LE_OQ: <=, false for NaN as
// cmpleps is).
inline unsigned bvh_child_entries_avx(const BvhNode& n, const SlabRay& r, float t_min, float t_best, float* entry) {
  const NodePlanes pl = node_planes(n, r);
  const __m256 ox = _mm256_set1_ps(r.o.x), oy = _mm256_set1_ps(r.o.y), oz = _mm256_set1_ps(r.o.z);
  const __m256 ix = _mm256_set1_ps(r.inv.x), iy = _mm256_set1_ps(r.inv.y), iz = _mm256_set1_ps(r.inv.z);
  const __m256 inflate = _mm256_set1_ps(1.f + 2.f * rounding_gamma(3));
  const __m256 nx = _mm256_mul_ps(_mm256_sub_ps(_mm256_load_ps(pl.near_x), ox), ix);
  const __m256 ny = _mm256_mul_ps(_mm256_sub_ps(_mm256_load_ps(pl.near_y), oy), iy);
  const __m256 nz = _mm256_mul_ps(_mm256_sub_ps(_mm256_load_ps(pl.near_z), oz), iz);
  const __m256 fx = _mm256_mul_ps(_mm256_mul_ps(_mm256_sub_ps(_mm256_load_ps(pl.far_x), ox), ix), inflate);
  const __m256 fy = _mm256_mul_ps(_mm256_mul_ps(_mm256_sub_ps(_mm256_load_ps(pl.far_y), oy), iy), inflate);
  const __m256 fz = _mm256_mul_ps(_mm256_mul_ps(_mm256_sub_ps(_mm256_load_ps(pl.far_z), oz), iz), inflate);
  const __m256 t0 = _mm256_max_ps(nz, _mm256_max_ps(ny, _mm256_max_ps(nx, _mm256_set1_ps(t_min))));
  const __m256 t1 = _mm256_min_ps(fz, _mm256_min_ps(fy, _mm256_min_ps(fx, _mm256_set1_ps(t_best))));
  _mm256_storeu_ps(entry, t0);
  return unsigned(_mm256_movemask_ps(_mm256_cmp_ps(t0, t1, _CMP_LE_OQ)));
}
#endif

GISIM_HD GISIM_FORCEINLINE unsigned bvh_child_entries(const BvhNode& n, const SlabRay& r, float t_min, float t_best,
                                                      float* entry) {
#if defined(GISIM_BVH_SSE) && defined(__AVX__)
  return bvh_child_entries_avx(n, r, t_min, t_best, entry);
#elif defined(GISIM_BVH_SSE)
  return bvh_child_entries_sse(n, r, t_min, t_best, entry);
#else
  return bvh_child_entries_scalar(n, r, t_min, t_best, entry);
#endif
}

// Index of the lowest set bit of a non-zero mask.
GISIM_HD inline int lowest_set_bit(unsigned m) {
#if defined(__CUDA_ARCH__)
  return __ffs(m) - 1;
#else
  return __builtin_ctz(m);
#endif
}

// One ray's traversal in progress. Plain arrays: BvhRef's member initialisers would zero the whole
// stack on every ray.
struct BvhTraversal {
  Ray ray;
  SlabRay slab;
  float t_min = 0.f;
  ClosestHit best;
  BvhRef cur;  // the node or leaf the next step enters
  int sp = 0;
  std::uint64_t visited = 0, tested = 0;
  std::uint32_t stack_index[kBvhStackSize], stack_count[kBvhStackSize];
  float stack_t[kBvhStackSize];  // entry distance of a pushed child's box: skipped without a re-test
};

// Starts a closest-hit query for t in (t_min, t_max): tests the root box (counted as one node visited).
// Returns false when no step is needed (empty tree, non-finite ray, root box missed).
GISIM_HD inline bool bvh_traversal_begin(BvhTraversal& q, const BvhView& bvh, const Ray& ray, float t_min,
                                         float t_max) {
  q.ray = ray;
  q.t_min = t_min;
  q.best = ClosestHit{};
  q.best.t = t_max;
  q.sp = 0;
  q.visited = q.tested = 0;
  if (bvh.root.count == 0 && bvh.node_count == 0) return false;
  // A non-finite ray hits nothing (and must not reach the unused child slots, which only finite rays miss).
  if (!all_finite(ray.origin) || !all_finite(ray.direction)) return false;
  q.slab = slab_ray(ray);
  q.visited = 1;  // the root box test
  if (bvh_box_entry(bvh.root_box, q.slab, t_min, t_max) == FLT_MAX) return false;
  q.cur = bvh.root;
  return true;
}

// Keeps t (a primitive's hit distance, negative for a miss) if it is the closest so far, the lower id
// winning a tie.
GISIM_HD inline void bvh_keep_closest(ClosestHit& best, float t, float t_min, std::uint32_t prim) {
  if (t >= 0.f && t > t_min && (t < best.t || (t == best.t && prim < best.prim))) {
    best.t = t;
    best.prim = prim;
  }
}

#if defined(GISIM_BVH_SSE)
// Möller–Trumbore on a leaf of up to four triangles at once: the operations of intersect_triangle_edges
// in the same order in every lane (so the same t, bit for bit), its early exits replaced by masks.
// One upper bound for the whole leaf (the closest hit before it) is enough: a t above the bound a
// one-by-one loop would have used fails bvh_keep_closest all the same.
inline void bvh_test_triangles_sse(ClosestHit& best, const Ray& ray, float t_min, const PackedPrim* pp,
                                   std::uint32_t count) {
  const PackedPrim* lane_prim[4];
  for (std::uint32_t i = 0; i < 4; ++i) lane_prim[i] = pp + (i < count ? i : count - 1);  // repeat the last
  // Lanes are primitives: rows (x, y, z, next) of v0, e1, e2 transposed to x[4], y[4], z[4].
  __m128 ax = _mm_loadu_ps(&lane_prim[0]->a.x), ay = _mm_loadu_ps(&lane_prim[1]->a.x);
  __m128 az = _mm_loadu_ps(&lane_prim[2]->a.x), aw = _mm_loadu_ps(&lane_prim[3]->a.x);
  _MM_TRANSPOSE4_PS(ax, ay, az, aw);
  __m128 bx = _mm_loadu_ps(&lane_prim[0]->b.x), by = _mm_loadu_ps(&lane_prim[1]->b.x);
  __m128 bz = _mm_loadu_ps(&lane_prim[2]->b.x), bw = _mm_loadu_ps(&lane_prim[3]->b.x);
  _MM_TRANSPOSE4_PS(bx, by, bz, bw);
  __m128 cx = _mm_loadu_ps(&lane_prim[0]->c.x), cy = _mm_loadu_ps(&lane_prim[1]->c.x);
  __m128 cz = _mm_loadu_ps(&lane_prim[2]->c.x), cw = _mm_loadu_ps(&lane_prim[3]->c.x);
  _MM_TRANSPOSE4_PS(cx, cy, cz, cw);
  const __m128 dx = _mm_set1_ps(ray.direction.x), dy = _mm_set1_ps(ray.direction.y), dz = _mm_set1_ps(ray.direction.z);
  const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.f);
  // p = cross(d, e2); det = dot(e1, p)
  const __m128 px = _mm_sub_ps(_mm_mul_ps(dy, cz), _mm_mul_ps(dz, cy));
  const __m128 py = _mm_sub_ps(_mm_mul_ps(dz, cx), _mm_mul_ps(dx, cz));
  const __m128 pz = _mm_sub_ps(_mm_mul_ps(dx, cy), _mm_mul_ps(dy, cx));
  const __m128 det = _mm_add_ps(_mm_add_ps(_mm_mul_ps(bx, px), _mm_mul_ps(by, py)), _mm_mul_ps(bz, pz));
  const __m128 abs_det = _mm_andnot_ps(_mm_set1_ps(-0.f), det);
  __m128 ok = _mm_and_ps(_mm_cmpneq_ps(det, zero), _mm_cmple_ps(abs_det, _mm_set1_ps(FLT_MAX)));
  const __m128 inv_det = _mm_div_ps(one, det);
  // s = o - v0; u = dot(s, p) / det
  const __m128 sx = _mm_sub_ps(_mm_set1_ps(ray.origin.x), ax);
  const __m128 sy = _mm_sub_ps(_mm_set1_ps(ray.origin.y), ay);
  const __m128 sz = _mm_sub_ps(_mm_set1_ps(ray.origin.z), az);
  const __m128 u =
      _mm_mul_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(sx, px), _mm_mul_ps(sy, py)), _mm_mul_ps(sz, pz)), inv_det);
  ok = _mm_andnot_ps(_mm_or_ps(_mm_cmplt_ps(u, zero), _mm_cmpgt_ps(u, one)), ok);
  // q = cross(s, e1); v = dot(d, q) / det; t = dot(e2, q) / det
  const __m128 qx = _mm_sub_ps(_mm_mul_ps(sy, bz), _mm_mul_ps(sz, by));
  const __m128 qy = _mm_sub_ps(_mm_mul_ps(sz, bx), _mm_mul_ps(sx, bz));
  const __m128 qz = _mm_sub_ps(_mm_mul_ps(sx, by), _mm_mul_ps(sy, bx));
  const __m128 v =
      _mm_mul_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, qx), _mm_mul_ps(dy, qy)), _mm_mul_ps(dz, qz)), inv_det);
  ok = _mm_andnot_ps(_mm_or_ps(_mm_cmplt_ps(v, zero), _mm_cmpgt_ps(_mm_add_ps(u, v), one)), ok);
  const __m128 t =
      _mm_mul_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(cx, qx), _mm_mul_ps(cy, qy)), _mm_mul_ps(cz, qz)), inv_det);
  const float hi = best.prim == kNoPrimitive ? best.t : next_float_up(best.t);
  ok = _mm_and_ps(ok, _mm_and_ps(_mm_cmpgt_ps(t, _mm_set1_ps(t_min)), _mm_cmplt_ps(t, _mm_set1_ps(hi))));
  const int hit_lanes = _mm_movemask_ps(ok) & ((1 << count) - 1);
  if (hit_lanes == 0) return;
  float ts[4];
  _mm_storeu_ps(ts, t);
  for (std::uint32_t i = 0; i < count; ++i)
    if (hit_lanes & (1 << i)) bvh_keep_closest(best, ts[i], t_min, pp[i].id);
}
#endif

// Tests a leaf's primitives one by one, keeping the closest (lower id on a tie). The portable form
// (the device's, and the reference in tests).
GISIM_HD inline void bvh_test_leaf_scalar(ClosestHit& best, const Ray& ray, float t_min, const PackedPrim* pp,
                                          std::uint32_t count, const GeometryView& g) {
  for (std::uint32_t i = 0; i < count; ++i) {
    const std::uint32_t prim = pp[i].id;
    // Accept t == best.t too (lower id wins), hence the widened upper bound.
    const float hi = best.prim == kNoPrimitive ? best.t : next_float_up(best.t);
    float t;
    if (prim < g.triangle_count) {
      t = intersect_triangle_edges(pp[i].a, pp[i].b, pp[i].c, ray, t_min, hi);
    } else {
      Sphere sph;
      sph.center = pp[i].a;
      sph.radius = pp[i].b.x;
      t = intersect_sphere(sph, ray, t_min, hi);
    }
    bvh_keep_closest(best, t, t_min, prim);
  }
}

// A leaf's primitives: on the host an all-triangle leaf goes through the SSE test (no early-exit
// branches to mispredict), anything else one by one.
GISIM_HD GISIM_FORCEINLINE void bvh_test_leaf(BvhTraversal& q, const BvhView& bvh, const GeometryView& g, BvhRef leaf) {
  const PackedPrim* pp = bvh.prims + leaf.index;
  q.tested += leaf.count;
#if defined(GISIM_BVH_SSE)
  bool all_triangles = true;
  for (std::uint32_t i = 0; i < leaf.count; ++i) all_triangles &= pp[i].id < g.triangle_count;
  if (all_triangles) {
    for (std::uint32_t first = 0; first < leaf.count; first += 4)
      bvh_test_triangles_sse(q.best, q.ray, q.t_min, pp + first, leaf.count - first < 4 ? leaf.count - first : 4);
    return;
  }
#endif
  bvh_test_leaf_scalar(q.best, q.ray, q.t_min, pp, leaf.count, g);
}

// A hint that a pushed child will be entered later: its first three cache lines (most of a 256-byte
// node, or a leaf's up to four 40-byte primitives) start arriving while the nearer child is traversed.
// On the 1M-triangle benchmark a step waits mostly on memory; this took the closest-hit rate from
// 0.53-0.56x to 0.61-0.63x Embree's (three alternating runs of bench_bounce 100000 5 sphere).
// Force-inlined: g++ 12 judges a helper whose only effect is a prefetch to have none, and deletes
// the calls to it (checked on the object code: no prefetcht0 left).
GISIM_HD GISIM_FORCEINLINE void bvh_prefetch(const BvhView& bvh, BvhRef child) {
#if defined(GISIM_BVH_SSE)
  const char* p = child.count == 0 ? reinterpret_cast<const char*>(bvh.nodes + child.index)
                                   : reinterpret_cast<const char*>(bvh.prims + child.index);
  _mm_prefetch(p, _MM_HINT_T0);
  _mm_prefetch(p + 64, _MM_HINT_T0);
  _mm_prefetch(p + 128, _MM_HINT_T0);
#else
  (void)bvh;
  (void)child;
#endif
}

// Enters q.cur: tests a leaf's primitives, or an interior node's child boxes (descending into the
// nearest child hit and pushing the others). Then picks the next node to enter; returns false when
// none is left. prefetch_pushed: hint the pushed children's data (a caller that prefetches each step's
// next node itself passes false, so that children never entered take no memory bandwidth).
GISIM_HD GISIM_FORCEINLINE bool bvh_traversal_step(BvhTraversal& q, const BvhView& bvh, const GeometryView& g,
                                                   bool prefetch_pushed = true) {
  ++q.visited;
  if (q.cur.count > 0) {
    bvh_test_leaf(q, bvh, g, q.cur);
  } else {
    const BvhNode& n = bvh.nodes[q.cur.index];
    float entry[kBvhWidth];
    const unsigned hit_mask = bvh_child_entries(n, q.slab, q.t_min, q.best.t, entry);
    if (hit_mask != 0) {
      if ((hit_mask & (hit_mask - 1)) == 0) {  // one child hit: descend, nothing to order or push
        q.cur = n.child[lowest_set_bit(hit_mask)];
        return true;
      }
      // Entry distances of the children hit, sorted ascending (insertion sort, stable in slot order).
      float ct[kBvhWidth];
      BvhRef cr[kBvhWidth];
      int nh = 0;
      for (unsigned m = hit_mask; m != 0; m &= m - 1) {
        const int c = lowest_set_bit(m);
        const float t = entry[c];
        int j = nh++;
        while (j > 0 && ct[j - 1] > t) {
          ct[j] = ct[j - 1];
          cr[j] = cr[j - 1];
          --j;
        }
        ct[j] = t;
        cr[j] = n.child[c];
      }
      if (prefetch_pushed)
        for (int j = 1; j < nh; ++j) bvh_prefetch(bvh, cr[j]);
      // farthest first on the stack, so the next nearest is popped next
      for (int j = nh - 1; j >= 1; --j) {
        if (q.sp < kBvhStackSize) {
          q.stack_index[q.sp] = cr[j].index;
          q.stack_count[q.sp] = cr[j].count;
          q.stack_t[q.sp++] = ct[j];
        }
      }
      q.cur = cr[0];
      return true;
    }
  }
  while (q.sp > 0) {
    --q.sp;
    if (q.stack_t[q.sp] <= q.best.t) {
      q.cur.index = q.stack_index[q.sp];
      q.cur.count = q.stack_count[q.sp];
      return true;
    }
  }
  return false;
}

// The query's answer (prim == kNoPrimitive and t == FLT_MAX for a miss); adds its work to counters.
GISIM_HD inline ClosestHit bvh_traversal_end(const BvhTraversal& q, WorkCounters& counters) {
  counters.bvh_nodes_visited += q.visited;
  counters.primitives_tested += q.tested;
  ClosestHit h = q.best;
  if (h.prim == kNoPrimitive) h.t = FLT_MAX;
  return h;
}

// Closest primitive hit with t in (t_min, t_max). Returns prim == kNoPrimitive for a miss.
GISIM_HD inline ClosestHit bvh_closest_hit(const BvhView& bvh, const GeometryView& g, const Ray& ray, float t_min,
                                           float t_max, WorkCounters& counters) {
  BvhTraversal q;
  if (bvh_traversal_begin(q, bvh, ray, t_min, t_max))
    while (bvh_traversal_step(q, bvh, g)) {
    }
  return bvh_traversal_end(q, counters);
}

// Reference: every primitive of the list tested, same tie rule. For tests.
GISIM_HD inline ClosestHit brute_force_closest_hit(const GeometryView& g, const std::uint32_t* prims, std::uint32_t n,
                                                   const Ray& ray, float t_min, float t_max) {
  ClosestHit best;
  for (std::uint32_t i = 0; i < n; ++i) {
    const float t = intersect_primitive(g, prims[i], ray, t_min, t_max);
    if (t >= 0.f && t > t_min && (t < best.t || (t == best.t && prims[i] < best.prim))) {
      best.t = t;
      best.prim = prims[i];
    }
  }
  return best;
}

}  // namespace gisim
