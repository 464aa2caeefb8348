#include "memory_estimate.hpp"

#include "slave_memory.hpp"

#include "photon.hpp"
#include "scene.hpp"
#include "wire_format.hpp"
#include "worst_case_traffic.hpp"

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
    if (e.total_bytes() > worst.total_bytes() || (e.total_bytes() == worst.total_bytes() && e.slave_bytes > worst.slave_bytes))
      worst = e;
  }
  return worst;
}

double physical_memory_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? double(pages) * double(page) : 0.0;
}


}  // namespace gisim
