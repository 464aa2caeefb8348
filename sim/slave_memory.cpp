#include "slave_memory.hpp"

#include <cstdio>

#include "bounce.hpp"
#include "lbvh.hpp"

namespace gisim {

double held_geometry_bytes(std::size_t triangles, std::size_t spheres, std::size_t materials) {
  const std::size_t flat = sizeof(AABB) + triangles * sizeof(Triangle) + spheres * sizeof(Sphere) +
                           materials * sizeof(SurfaceMaterial);
  return double(flat) + double(triangles + spheres) * (sizeof(BvhNode) + sizeof(PackedPrim) + sizeof(std::uint32_t));
}

std::string mib_text(double bytes) {
  char text[64];
  std::snprintf(text, sizeof text, "%.1f MiB", bytes / (1024.0 * 1024.0));
  return text;
}

}  // namespace gisim
