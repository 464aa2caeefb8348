#pragma once
// A lower bound on the memory a run will take, known before it starts, so that validate refuses a
// sweep that could only end in std::bad_alloc minutes later (issue 14). Lower bound: only the
// buffers whose size follows from the scenario alone (photon and hit buffers, the scene's
// primitives); anything that depends on the partition comes on top.
#include "run_plan.hpp"

#include <cstdint>
#include <string>

namespace gisim {

struct MemoryEstimate {
  int machines = 0;           // the cell that needs the most
  std::int64_t photons = 0;
  double master_bytes = 0;    // rank 0 holds
  double slave_bytes = 0;     // each slave rank holds
  // Physical traffic: the receive bounds each slave must be able to take (every photon of a frame,
  // one hit per bounce), which a per-rank memory limit is checked against; the bounds are reserved
  // as address space and held only as far as messages fill them (receive_buffer.hpp).
  double slave_bound_bytes = 0;
  double total_bytes() const { return master_bytes + slave_bytes * machines; }
};

// The largest over `plan`'s cells. `triangles` and `spheres` count the scene's primitives
// (physical traffic only).
MemoryEstimate estimate_run_memory(const RunPlan& plan, std::size_t triangles, std::size_t spheres);

// This machine's physical memory in bytes (0 when unknown).
double physical_memory_bytes();

// "1234.5 MiB"

}  // namespace gisim
