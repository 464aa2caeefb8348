#include "slave_memory.hpp"

#include "bounce.hpp"
#include "lbvh.hpp"

namespace gisim {

double held_geometry_bytes(std::size_t triangles, std::size_t spheres, std::size_t materials) {
  const std::size_t flat = sizeof(AABB) + triangles * sizeof(Triangle) + spheres * sizeof(Sphere) +
                           materials * sizeof(SurfaceMaterial);
  return double(flat) + double(triangles + spheres) * (sizeof(BvhNode) + sizeof(PackedPrim) + sizeof(std::uint32_t));
}

std::string mib_text(double bytes) { return std::to_string(bytes / (1024.0 * 1024.0)) + " MiB"; }

}  // namespace gisim
