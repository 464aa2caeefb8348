#pragma once
// Counts of the work the core did. The frame-cycle simulation turns them into simulated seconds
// through a device model (design principle 2), so every operation that costs time counts here.
#include "hd.hpp"

#include <cstdint>

namespace gisim {

struct WorkCounters {
  std::uint64_t photons_emitted = 0;
  std::uint64_t kd_nodes_visited = 0;   // k-d tree nodes traversed (master binning)
  std::uint64_t bvh_nodes_visited = 0;  // BVH nodes traversed (slave bounce)
  std::uint64_t primitives_tested = 0;  // ray-primitive intersection tests
  std::uint64_t photons_bounced = 0;    // photons processed by a bounce step
  std::uint64_t hits_stored = 0;
  std::uint64_t bytes_packed = 0;          // wire-format bytes written or read
  std::uint64_t bvh_primitives_built = 0;  // primitives put into a BVH build
  std::uint64_t knn_queries = 0;
  std::uint64_t knn_nodes_visited = 0;

  GISIM_HD WorkCounters& operator+=(const WorkCounters& o) {
    photons_emitted += o.photons_emitted;
    kd_nodes_visited += o.kd_nodes_visited;
    bvh_nodes_visited += o.bvh_nodes_visited;
    primitives_tested += o.primitives_tested;
    photons_bounced += o.photons_bounced;
    hits_stored += o.hits_stored;
    bytes_packed += o.bytes_packed;
    bvh_primitives_built += o.bvh_primitives_built;
    knn_queries += o.knn_queries;
    knn_nodes_visited += o.knn_nodes_visited;
    return *this;
  }
};

}  // namespace gisim
