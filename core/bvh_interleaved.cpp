#include "bvh_interleaved.hpp"

namespace gisim {

namespace {
// Hands out the rays in index order; remembers which ray each lane holds.
struct RayArraySource {
  const Ray* rays;
  float t_min;
  const float* t_max;
  std::uint32_t n;
  ClosestHit* out;
  std::uint32_t next = 0;
  std::uint32_t held[kBvhInterleavedLanes] = {};

  bool next_query(int lane, Ray& ray, float& lo, float& hi) {
    if (next == n) return false;
    held[lane] = next;
    ray = rays[next];
    lo = t_min;
    hi = t_max[next];
    ++next;
    return true;
  }
  void query_done(int lane, const ClosestHit& hit) { out[held[lane]] = hit; }
};
}  // namespace

void bvh_closest_hits(const BvhView& bvh, const GeometryView& g, const Ray* rays, float t_min, const float* t_max,
                      std::uint32_t n, ClosestHit* out, WorkCounters& counters, std::uint32_t interleave_min_nodes) {
  RayArraySource source{rays, t_min, t_max, n, out};
  bvh_closest_hits_interleaved(bvh, g, source, counters, interleave_min_nodes);
}

}  // namespace gisim
