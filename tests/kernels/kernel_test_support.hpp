#pragma once
// Shared fixtures of the kernels tests: the shipped Cornell box with spheres, its SAH partition, a
// leaf's BVH, and exact / ulp comparisons of photons, hits and BVH nodes.
#include "bounce.hpp"
#include "dispatch.hpp"
#include "emission.hpp"
#include "kdtree.hpp"
#include "lbvh.hpp"
#include "scene_loader.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace gisim::kernels::testing {

inline Scene cornell_scene() {
  return load_scene(std::string(GISIM_SOURCE_DIR) + "/scenarios/scenes/cornell_mirror_glass.json");
}

inline std::uint32_t float_bits(float x) {
  std::uint32_t u;
  std::memcpy(&u, &x, 4);
  return u;
}

// Distance in units in the last place (0 for bit-identical, also for +0 / -0 pairs).
inline std::int64_t ulp_distance(float a, float b) {
  if (a == b) return 0;
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b) ? 0 : INT64_MAX;
  auto key = [](float x) {
    std::int32_t i;
    std::memcpy(&i, &x, 4);
    return i < 0 ? std::int64_t(INT32_MIN) - i : std::int64_t(i);
  };
  const std::int64_t d = key(a) - key(b);
  return d < 0 ? -d : d;
}
inline std::int64_t ulp_distance(Vec3 a, Vec3 b) {
  return std::max(ulp_distance(a.x, b.x), std::max(ulp_distance(a.y, b.y), ulp_distance(a.z, b.z)));
}
inline bool same_bits(Vec3 a, Vec3 b) {
  return ulp_distance(a, b) == 0 && std::signbit(a.x) == std::signbit(b.x) && std::signbit(a.y) == std::signbit(b.y) &&
         std::signbit(a.z) == std::signbit(b.z);
}

inline bool same_photon(const Photon& a, const Photon& b) {
  return same_bits(a.origin, b.origin) && same_bits(a.direction, b.direction) && same_bits(a.power, b.power) &&
         float_bits(a.t_min) == float_bits(b.t_min) && a.id == b.id && a.bounce == b.bounce && a.flags == b.flags;
}
inline bool same_hit(const Hit& a, const Hit& b) {
  return same_bits(a.position, b.position) && same_bits(a.incoming, b.incoming) && same_bits(a.normal, b.normal) &&
         same_bits(a.power, b.power) && a.photon_id == b.photon_id && a.bounce == b.bounce && a.flags == b.flags;
}
// zero_sign: whether +0 and -0 count as different (fminf/fmaxf may pick either sign for a ±0 pair, and
// CUDA's and glibc's pick differently; no traversal decision depends on it).
inline bool same_box(const AABB& a, const AABB& b, bool zero_sign) {
  return zero_sign ? same_bits(a.lo, b.lo) && same_bits(a.hi, b.hi)
                   : ulp_distance(a.lo, b.lo) == 0 && ulp_distance(a.hi, b.hi) == 0;
}
inline bool same_node(const BvhNode& a, const BvhNode& b, bool zero_sign = true) {
  for (int c = 0; c < 4; ++c)
    if (!same_box(a.box(c), b.box(c), zero_sign) || a.child[c].index != b.child[c].index ||
        a.child[c].count != b.child[c].count)
      return false;
  return true;
}
inline bool same_prim(const PackedPrim& a, const PackedPrim& b) {
  return same_bits(a.a, b.a) && same_bits(a.b, b.b) && same_bits(a.c, b.c) && a.id == b.id;
}
inline bool same_counters(const WorkCounters& a, const WorkCounters& b) {
  return a.photons_emitted == b.photons_emitted && a.kd_nodes_visited == b.kd_nodes_visited &&
         a.bvh_nodes_visited == b.bvh_nodes_visited && a.primitives_tested == b.primitives_tested &&
         a.photons_bounced == b.photons_bounced && a.hits_stored == b.hits_stored &&
         a.bvh_primitives_built == b.bvh_primitives_built;
}

// Count of node mismatches between two BVHs (0 = the same tree, bit for bit).
inline std::size_t lbvh_differences(const Lbvh& a, const Lbvh& b, bool zero_sign = true) {
  std::size_t d = 0;
  if (a.nodes.size() != b.nodes.size() || a.prims.size() != b.prims.size()) return SIZE_MAX;
  for (std::size_t i = 0; i < a.nodes.size(); ++i) d += !same_node(a.nodes[i], b.nodes[i], zero_sign);
  for (std::size_t i = 0; i < a.prims.size(); ++i)
    d += !same_prim(a.prims[i], b.prims[i]) || a.prim_ids[i] != b.prim_ids[i];
  d += !same_box(a.bounds, b.bounds, zero_sign);
  d += a.root.index != b.root.index || a.root.count != b.root.count;
  return d;
}

// Rays from random points of the scene box in random directions (a fixed LCG: reproducible).
inline std::vector<Ray> random_rays(const AABB& box, std::size_t n, std::uint32_t seed) {
  std::uint64_t s = seed * 6364136223846793005ull + 1442695040888963407ull;
  auto u = [&] {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<float>((s >> 40) & 0xffffff) * 0x1p-24f;
  };
  std::vector<Ray> rays(n);
  for (Ray& r : rays) {
    r.origin = box.lo + (box.hi - box.lo) * Vec3{u(), u(), u()};
    const float z = 1.f - 2.f * u(), phi = 6.2831853f * u(), rr = std::sqrt(std::max(0.f, 1.f - z * z));
    r.direction = Vec3{rr * std::cos(phi), rr * std::sin(phi), z};
  }
  return rays;
}

}  // namespace gisim::kernels::testing
