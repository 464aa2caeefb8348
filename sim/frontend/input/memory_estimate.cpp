#include "frontend/input/memory_estimate.hpp"

#include "common/slave_memory.hpp"
#include "common/whole_scene_map.hpp"

#include "common/worst_case_traffic.hpp"
#include "photon.hpp"
#include "scene.hpp"
#include "wire_format.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace gisim {

MemoryEstimate estimate_run_memory(const RunPlan& plan, std::size_t triangles, std::size_t spheres) {
  MemoryEstimate worst;
  const bool physical = plan.cycle.traffic == "physical";
  for (const Cell& c : plan.cells) {
    MemoryEstimate e;
    e.machines = c.machines;
    e.photons = c.photons;
    if (physical) {
      const WireFormat f = wire_format_of(plan);
      const double n = double(c.photons);
      // A slave must be able to take a whole frame's photons in one message and one hit per bounce of
      // each, but holds only what it is sent, which the scenario alone does not bound from below.
      e.slave_bound_bytes = n * double(photon_bytes(f)) + n * double(plan.cycle.bounce_limit) * double(hit_bytes(f));
      // The master holds the scene and the frame's emitted photons.
      e.master_bytes = double(triangles) * sizeof(Triangle) + double(spheres) * sizeof(Sphere) + n * sizeof(Photon);
    } else {
      // The worst-case cycle's ranks of a cell hold one buffer of that cell's largest share each.
      const double element = double(std::max(plan.cycle.photon_bytes, plan.cycle.hit_bytes));
      e.slave_bytes = e.master_bytes = double(photons_for_slave(c.photons, c.machines, 1)) * element;
    }
    if (e.total_bytes() > worst.total_bytes() ||
        (e.total_bytes() == worst.total_bytes() && e.slave_bytes > worst.slave_bytes))
      worst = e;
  }
  return worst;
}

double physical_memory_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? double(pages) * double(page) : 0.0;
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
                static_cast<unsigned long long>(std::min<std::uint64_t>(photons, kMapSamplePhotons)),
                mib_text(bytes).c_str(), mib_text(ram).c_str());
  return text;
}

}  // namespace gisim
