#include "bounce_interleaved.hpp"

namespace gisim {

namespace {

// The photons as closest-hit queries: a lane holds one photon from its first flight to its end.
struct PhotonQuerySource {
  Photon* photons;
  std::uint32_t n;
  const LeafView& leaf;
  const SceneView& scene;
  const BounceParams& params;
  Hit* slots;
  std::uint32_t hit_capacity;
  BounceResult* results;
  WorkCounters& counters;
  std::uint32_t next_photon = 0;
  std::uint32_t held[kBvhInterleavedLanes] = {};
  bool flight_due[kBvhInterleavedLanes] = {};  // the held photon's next flight is prepared
  BounceFlight flight[kBvhInterleavedLanes] = {};

  bool next_query(int lane, Ray& ray, float& t_min, float& t_max) {
    while (!flight_due[lane]) {
      if (next_photon == n) return false;
      const std::uint32_t i = next_photon++;
      held[lane] = i;
      results[i] = BounceResult{};
      flight_due[lane] = bounce_begin_flight(photons[i], leaf, params, results[i], flight[lane], counters);
    }
    ray = flight[lane].ray;
    t_min = 0.f;
    t_max = flight[lane].t_search;
    return true;
  }

  void query_done(int lane, const ClosestHit& hit) {
    const std::uint32_t i = held[lane];
    Photon& p = photons[i];
    BounceResult& r = results[i];
    flight_due[lane] = bounce_finish_flight(p, scene, params, flight[lane], hit, slots + std::size_t(i) * hit_capacity,
                                            hit_capacity, r, counters) &&
                       bounce_begin_flight(p, leaf, params, r, flight[lane], counters);
  }
};

}  // namespace

void bounce_photons_interleaved(Photon* photons, std::uint32_t n, const LeafView& leaf, const SceneView& scene,
                                const BounceParams& params, Hit* slots, std::uint32_t hit_capacity,
                                BounceResult* results, WorkCounters& counters, std::uint32_t interleave_min_nodes) {
  PhotonQuerySource source{photons, n, leaf, scene, params, slots, hit_capacity, results, counters};
  bvh_closest_hits_interleaved(leaf.bvh, scene.geometry, source, counters, interleave_min_nodes);
}

}  // namespace gisim
