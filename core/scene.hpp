#pragma once
// The scene data model shared by the loader, the partition, the bounce and the kernels.
// Flat arrays of plain structs so that partitions can be shipped to ranks and devices as they are.
//
// Primitive ids: triangles are [0, triangles.size()), spheres follow at
// [triangles.size(), triangles.size() + spheres.size()).
#include "vec3.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace gisim {

enum class MaterialKind : std::uint8_t { Diffuse = 0, Mirror = 1, Glass = 2 };

struct Material {
  MaterialKind kind = MaterialKind::Diffuse;
  Vec3 albedo{0.5f, 0.5f, 0.5f};  // diffuse: RGB albedo; mirror: RGB reflectance; glass: RGB tint (1 = clear)
  float ior = 1.5f;               // glass only: index of refraction (>= 1)
  std::string name;
};

struct Triangle {
  Vec3 v0, v1, v2;
  std::uint32_t material = 0;
};

struct Sphere {
  Vec3 center;
  float radius = 1.f;
  std::uint32_t material = 0;
};

enum class LightKind : std::uint8_t { Point = 0, Spot = 1, Area = 2 };

struct Light {
  LightKind kind = LightKind::Point;
  Vec3 power{1.f, 1.f, 1.f};       // RGB radiant power, watts
  Vec3 position;                   // point/spot position; area: corner of the emitter
  Vec3 direction{0.f, -1.f, 0.f};  // spot axis (unit); area: unused (normal = normalize(cross(edge_u, edge_v)))
  float cos_cutoff = 0.f;          // spot: cosine of the half-angle of the cone
  Vec3 edge_u, edge_v;             // area: emitter spans position + s*edge_u + t*edge_v
  bool triangle_emitter = false;   // area: triangle (s + t <= 1) instead of parallelogram
};

struct Camera {
  Vec3 position{0.f, 0.f, 0.f};
  Vec3 look_at{0.f, 0.f, 1.f};
  Vec3 up{0.f, 1.f, 0.f};
  float vertical_fov_deg = 40.f;
  int width = 256;
  int height = 256;
};

struct Scene {
  std::vector<Material> materials;
  std::vector<Triangle> triangles;
  std::vector<Sphere> spheres;
  std::vector<Light> lights;
  Camera camera;
  std::string source;  // file it was loaded from, for messages

  std::size_t primitive_count() const { return triangles.size() + spheres.size(); }
};

}  // namespace gisim
