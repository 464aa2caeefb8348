#pragma once
// Scenes built in code for the photon-core tests and benchmarks (the JSON loader is another module).
#include "bounce.hpp"
#include "rng.hpp"
#include "scene.hpp"

#include <cmath>
#include <cstdint>
#include <vector>

namespace gisim::testing {

// `count` triangles of material 0 with corners up to 2 units from random centres in the cube
// [-10, 10]^3, from Philox keyed by `seed` (triangle i uses counter i, dimensions 0-11).
inline void add_random_triangles(Scene& s, int count, std::uint32_t seed) {
  auto uni = [seed](int i, std::uint32_t d) { return rng_uniform(RngKey{seed, 0, std::uint32_t(i), 0}, d); };
  for (int i = 0; i < count; ++i) {
    const Vec3 c{uni(i, 0) * 20 - 10, uni(i, 1) * 20 - 10, uni(i, 2) * 20 - 10};
    Triangle t;
    t.v0 = c + Vec3{uni(i, 3), uni(i, 4), uni(i, 5)} * 2.f;
    t.v1 = c + Vec3{uni(i, 6), uni(i, 7), uni(i, 8)} * 2.f;
    t.v2 = c + Vec3{uni(i, 9), uni(i, 10), uni(i, 11)} * 2.f;
    s.triangles.push_back(t);
  }
}

inline std::uint32_t add_material(Scene& s, MaterialKind kind, Vec3 albedo, float ior = 1.5f) {
  Material m;
  m.kind = kind;
  m.albedo = albedo;
  m.ior = ior;
  s.materials.push_back(m);
  return static_cast<std::uint32_t>(s.materials.size() - 1);
}

// Quad a, b, c, d (counter-clockwise seen from the side its normal points to) as two triangles.
inline void add_quad(Scene& s, Vec3 a, Vec3 b, Vec3 c, Vec3 d, std::uint32_t mat) {
  s.triangles.push_back(Triangle{a, b, c, mat});
  s.triangles.push_back(Triangle{a, c, d, mat});
}

// Closed axis-aligned box with inward-facing walls.
inline void add_room(Scene& s, Vec3 lo, Vec3 hi, std::uint32_t mat) {
  const Vec3 p000{lo.x, lo.y, lo.z}, p100{hi.x, lo.y, lo.z}, p010{lo.x, hi.y, lo.z}, p110{hi.x, hi.y, lo.z};
  const Vec3 p001{lo.x, lo.y, hi.z}, p101{hi.x, lo.y, hi.z}, p011{lo.x, hi.y, hi.z}, p111{hi.x, hi.y, hi.z};
  add_quad(s, p000, p100, p110, p010, mat);  // z = lo, normal +z
  add_quad(s, p001, p011, p111, p101, mat);  // z = hi, normal -z
  add_quad(s, p000, p010, p011, p001, mat);  // x = lo, normal +x
  add_quad(s, p100, p101, p111, p110, mat);  // x = hi, normal -x
  add_quad(s, p000, p001, p101, p100, mat);  // y = lo, normal +y
  add_quad(s, p010, p110, p111, p011, mat);  // y = hi, normal -y
}

// Cornell-box-like room (units of the official data, mm) with a mirror sphere, a glass sphere, a
// diffuse box-ish block, coloured walls and an area light just under the ceiling.
inline Scene cornell_with_spheres() {
  Scene s;
  const std::uint32_t white = add_material(s, MaterialKind::Diffuse, {0.73f, 0.73f, 0.73f});
  const std::uint32_t red = add_material(s, MaterialKind::Diffuse, {0.63f, 0.065f, 0.05f});
  const std::uint32_t green = add_material(s, MaterialKind::Diffuse, {0.14f, 0.45f, 0.091f});
  const std::uint32_t mirror = add_material(s, MaterialKind::Mirror, {0.95f, 0.95f, 0.95f});
  const std::uint32_t glass = add_material(s, MaterialKind::Glass, {1.f, 1.f, 1.f}, 1.5f);
  const float W = 556.f, H = 548.8f, D = 559.2f;
  add_quad(s, {0, 0, 0}, {0, 0, D}, {W, 0, D}, {W, 0, 0}, white);  // floor, normal +y
  add_quad(s, {0, H, 0}, {W, H, 0}, {W, H, D}, {0, H, D}, white);  // ceiling, normal -y
  add_quad(s, {0, 0, D}, {0, H, D}, {W, H, D}, {W, 0, D}, white);  // back, normal -z
  add_quad(s, {W, 0, 0}, {W, 0, D}, {W, H, D}, {W, H, 0}, red);    // x = W, normal -x
  add_quad(s, {0, 0, 0}, {0, H, 0}, {0, H, D}, {0, 0, D}, green);  // x = 0, normal +x
  // open front (z = 0): photons may escape
  // a block 160 x 160 x 330
  {
    const Vec3 lo{290, 0, 250}, hi{450, 330, 410};
    Scene tmp;
    add_room(tmp, lo, hi, white);
    for (Triangle t : tmp.triangles) {  // flip to face outwards
      std::swap(t.v1, t.v2);
      s.triangles.push_back(t);
    }
  }
  s.spheres.push_back(Sphere{{150, 90, 200}, 90.f, mirror});
  s.spheres.push_back(Sphere{{380, 420, 150}, 80.f, glass});
  Light L;
  L.kind = LightKind::Area;
  L.power = {40.f, 30.f, 20.f};
  L.position = {213.f, H - 1e-3f * H, 227.f};
  L.edge_u = {130.f, 0.f, 0.f};
  L.edge_v = {0.f, 0.f, 105.f};  // cross(u, v) = (0, -13650, 0): emits downwards
  s.lights.push_back(L);
  s.camera.position = {278.f, 273.f, -800.f};
  s.camera.look_at = {278.f, 273.f, 0.f};
  s.camera.up = {0.f, 1.f, 0.f};
  s.camera.vertical_fov_deg = 39.3f;
  return s;
}

// Tessellated sphere of about 2 * stacks * slices triangles (outward winding).
inline void add_tessellated_sphere(Scene& s, Vec3 c, float r, int stacks, int slices, std::uint32_t mat) {
  auto P = [&](int i, int j) {
    const float th = 3.14159265358979f * static_cast<float>(i) / static_cast<float>(stacks);
    const float ph = 2.f * 3.14159265358979f * static_cast<float>(j) / static_cast<float>(slices);
    return c + Vec3{std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)} * r;
  };
  for (int i = 0; i < stacks; ++i)
    for (int j = 0; j < slices; ++j) {
      const Vec3 a = P(i, j), b = P(i + 1, j), cc = P(i + 1, j + 1), d = P(i, j + 1);
      if (i != 0) s.triangles.push_back(Triangle{a, b, d, mat});
      if (i != stacks - 1) s.triangles.push_back(Triangle{b, cc, d, mat});
    }
}

// An isotropic point light.
inline Light point_at(Vec3 p, Vec3 power = {1, 1, 1}) {
  Light L;
  L.kind = LightKind::Point;
  L.position = p;
  L.power = power;
  return L;
}

}  // namespace gisim::testing
