#include "whole_scene_map.hpp"

#include "bounce.hpp"
#include "emission.hpp"
#include "memory_estimate.hpp"
#include "slave_memory.hpp"

#include <algorithm>
#include <cstdio>

namespace gisim {

std::vector<Hit> trace_whole_scene_map(const Scene& scene, std::uint32_t photons, std::uint32_t seed,
                                       std::uint32_t frame, int bounce_limit) {
  WorkCounters counters;
  const WholeScene whole = build_whole_scene(scene, counters);
  const SceneView view = whole.scene_view(scene);
  const LightTable table = build_light_table(scene.lights, photons);
  const BounceParams params{seed, frame, std::uint32_t(bounce_limit)};
  std::vector<Hit> hits, buffer(std::size_t(bounce_limit) + 1);
  for (std::uint32_t i = 0; i < photons; ++i) {
    Photon p = emit_photon(table.view(), seed, frame, i);
    const BounceResult r = bounce_whole_scene(p, whole.leaf_view(), view, params, buffer.data(),
                                              std::uint32_t(buffer.size()), counters);
    hits.insert(hits.end(), buffer.begin(), buffer.begin() + r.hits_written);
  }
  return hits;
}

namespace {
constexpr std::uint64_t kMapSamplePhotons = 4096;
}  // namespace

double estimated_whole_scene_hits(const Scene& scene, std::uint64_t photons, std::uint32_t seed, int bounce_limit,
                                  double bytes_per_hit, double budget_bytes) {
  const double most = double(photons) * double(bounce_limit + 1);  // the buffer a photon may fill
  if (most * bytes_per_hit <= budget_bytes) return most;
  // Photon i's path does not depend on the map's size, so the first photons are a sample of it.
  const std::uint64_t sample = std::min<std::uint64_t>(photons, kMapSamplePhotons);
  const auto hits = trace_whole_scene_map(scene, std::uint32_t(sample), seed, 0, bounce_limit);
  return double(hits.size()) * double(photons) / double(sample);
}

std::string whole_scene_map_memory_problem(const Scene& scene, std::uint64_t photons, std::uint32_t seed,
                                           int bounce_limit, double bytes_per_hit) {
  const double ram = physical_memory_bytes();
  if (ram <= 0) return "";
  const double hits = estimated_whole_scene_hits(scene, photons, seed, bounce_limit, bytes_per_hit, ram);
  const double bytes = hits * bytes_per_hit;
  if (bytes <= ram) return "";
  char text[256];
  std::snprintf(text, sizeof text,
                "%llu photons make about %.4g hits on %s (from its first %llu photons), a map of at least %s, more "
                "than this machine's memory of %s",
                static_cast<unsigned long long>(photons), hits, scene.source.c_str(),
                static_cast<unsigned long long>(std::min<std::uint64_t>(photons, kMapSamplePhotons)), mib_text(bytes).c_str(),
                mib_text(ram).c_str());
  return text;
}

}  // namespace gisim
