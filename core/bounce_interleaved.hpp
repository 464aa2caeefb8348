#pragma once
// bounce_photon over many photons on one host thread, their closest-hit queries interleaved
// (bvh_interleaved.hpp) so that the memory waits of different photons overlap (host only).
//
// Each photon goes through bounce_photon's own steps (bounce_begin_flight, the closest hit,
// bounce_finish_flight) in its own order: the same photon, result, hits and counts as calling
// bounce_photon on each in turn. Only the order in which photons finish differs, which the caller
// does not see.
#include "bounce.hpp"
#include "bvh_interleaved.hpp"

namespace gisim {

// Photons per call that the callers use: enough to keep every lane busy most of the time, few enough
// that the photons' hit slots stay in cache.
constexpr std::uint32_t kBounceInterleavedBatch = 256;

// Bounces photons[0, n) in the leaf. Photon i's hits go to slots[i * hit_capacity ...] (n * hit_capacity
// entries), its result to results[i]. interleave_min_nodes: see bvh_closest_hits_interleaved.
void bounce_photons_interleaved(Photon* photons, std::uint32_t n, const LeafView& leaf, const SceneView& scene,
                                const BounceParams& params, Hit* slots, std::uint32_t hit_capacity,
                                BounceResult* results, WorkCounters& counters,
                                std::uint32_t interleave_min_nodes = kBvhInterleaveMinNodes);

}  // namespace gisim
