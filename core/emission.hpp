#pragma once
// Photon emission from the scene's lights.
//
// Allocation: a frame emits N photons; light i gets n_i of them in proportion to its power
// (weight = R+G+B watts), by the largest-remainder method: n_i = floor(N w_i / W), then the photons
// left over go one each to the lights with the largest remainders (ties: lower light index). The n_i
// sum to N exactly. Light i owns the contiguous photon ids [first[i], first[i+1]).
//
// Each photon of light i carries power_i / n_i (so the photons of a light sum to its power exactly
// up to float rounding). Shapes:
//   Point: isotropic over the sphere.                   (power = total radiant power)
//   Spot:  uniform over the cone cos(theta) >= cos_cutoff around `direction`. (power = power in the cone)
//   Area:  uniform position on the parallelogram position + s*edge_u + t*edge_v (or the triangle
//          s + t <= 1 when triangle_emitter), cosine-weighted direction about
//          n = normalize(cross(edge_u, edge_v)) — one-sided, Lambertian.
// Random numbers: key (seed, frame, photon id, bounce 0), dims 0,1 position, 2,3 direction.
#include "hd.hpp"
#include "photon.hpp"
#include "rng.hpp"
#include "sampling.hpp"
#include "scene.hpp"
#include "work_counters.hpp"

#include <cstdint>
#include <vector>

namespace gisim {

// Flat view of the lights and their photon ranges, copyable to a device as is.
struct LightTableView {
  const Light* lights = nullptr;
  const std::uint32_t* first = nullptr;  // light_count + 1 entries, first[light_count] = photon count
  std::uint32_t light_count = 0;
};

// Host-side owner of the allocation.
struct LightTable {
  std::vector<Light> lights;
  std::vector<std::uint32_t> first;  // light_count + 1 prefix sums

  std::uint32_t photon_count() const { return first.empty() ? 0u : first.back(); }
  std::uint32_t photons_of(std::size_t light) const { return first[light + 1] - first[light]; }
  LightTableView view() const {
    return LightTableView{lights.data(), first.data(), static_cast<std::uint32_t>(lights.size())};
  }
};

// Largest-remainder allocation of `total` photons over the lights by power (R+G+B). Lights with zero
// power get no photons. Throws std::invalid_argument for negative or non-finite power, or when
// total > 0 and all lights have zero power.
std::vector<std::uint32_t> allocate_photons(const std::vector<Light>& lights, std::uint32_t total);

LightTable build_light_table(const std::vector<Light>& lights, std::uint32_t total);

// Index of the light owning photon_id (binary search in first[]); photon_id < first[light_count].
GISIM_HD inline std::uint32_t light_of_photon(const LightTableView& t, std::uint32_t photon_id) {
  std::uint32_t lo = 0, hi = t.light_count;  // invariant: first[lo] <= id < first[hi]
  while (hi - lo > 1) {
    const std::uint32_t mid = (lo + hi) / 2;
    if (t.first[mid] <= photon_id) lo = mid;
    else hi = mid;
  }
  return lo;
}

// Emits photon `photon_id` of the frame. Per-photon body for the CUDA kernel and its CPU twin.
GISIM_HD inline Photon emit_photon(const LightTableView& table, std::uint32_t seed, std::uint32_t frame,
                                   std::uint32_t photon_id) {
  const std::uint32_t li = light_of_photon(table, photon_id);
  const Light& L = table.lights[li];
  const std::uint32_t n = table.first[li + 1] - table.first[li];
  const RngKey key{seed, frame, photon_id, 0u};
  const Uniform4 u = rng_uniform4(key, 0);

  Photon p;
  p.id = photon_id;
  p.bounce = 0;
  p.flags = 0;
  p.t_min = 0.f;
  p.power = L.power * (1.f / static_cast<float>(n));
  if (L.kind == LightKind::Point) {
    p.origin = L.position;
    p.direction = sample_sphere(u.u[2], u.u[3]);
  } else if (L.kind == LightKind::Spot) {
    p.origin = L.position;
    p.direction = normalize(to_world(sample_cone(u.u[2], u.u[3], L.cos_cutoff), normalize(L.direction)));
  } else {
    float s = u.u[0], t = u.u[1];
    if (L.triangle_emitter && s + t > 1.f) {
      s = 1.f - s;
      t = 1.f - t;
    }
    p.origin = L.position + L.edge_u * s + L.edge_v * t;
    const Vec3 nrm = normalize(cross(L.edge_u, L.edge_v));
    p.direction = normalize(to_world(sample_cosine_hemisphere(u.u[2], u.u[3]), nrm));
  }
  return p;
}

// Host loop: emits photons [first_id, first_id + count) into out (resized), counting photons_emitted.
void emit_photons(const LightTable& table, std::uint32_t seed, std::uint32_t frame, std::uint32_t first_id,
                  std::uint32_t count, std::vector<Photon>& out, WorkCounters& counters);

}  // namespace gisim
