#pragma once
// The one message that gives a slave its share of the scene before the first frame: its leaf's
// box, its primitives and the materials, as flat arrays (design principle 5: a slave holds only
// its partition). Lights and camera stay with the master.
#include "bounce.hpp"
#include "geometry.hpp"
#include "scene.hpp"

#include <cstdint>
#include <vector>

namespace gisim {

struct SlavePartition {
  AABB leaf_box;
  std::vector<Triangle> triangles;
  std::vector<Sphere> spheres;
  std::vector<SurfaceMaterial> materials;

  std::size_t bytes() const {
    return sizeof(AABB) + triangles.size() * sizeof(Triangle) + spheres.size() * sizeof(Sphere) +
           materials.size() * sizeof(SurfaceMaterial);
  }
};

std::vector<std::uint8_t> encode_partition(const SlavePartition& p);
SlavePartition decode_partition(const std::vector<std::uint8_t>& bytes);

}  // namespace gisim
