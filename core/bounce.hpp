#pragma once
// Slave-side photon bounce over one leaf (the paper's Algorithm 1, slave part), per photon, host+device.
//
// bounce_photon() takes a photon the master binned into this slave's leaf and follows it inside the leaf
// until it must go back to the master or it terminates:
//   * flight: ray (origin, direction); the leaf box is clipped by intersect_box from t = 0; the closest
//     primitive hit in (0, t_search) of the leaf's BVH is the interaction, t_search being the exit of
//     the box grown by the hit test's error (leaf_search_margin), so that a surface of this leaf lying on
//     a face of its box is found wherever rounding puts its hit. Primitives are searched from
//     t = 0, not from the photon's t_min: a hit before the leaf's entry can only be a primitive the
//     previous leaf also held and would have found, so both searches give the same answer and the
//     result equals a whole-scene search bit for bit (see photon.hpp, Photon::t_min).
//   * no hit before t_search → LeftLeaf: origin and bounce kept, t_min = exit distance of the leaf box
//     (the exit point origin + t_min*direction is where the master resumes). The master decides
//     Escaped (no further leaf along the ray). A photon whose ray misses the box leaves with t_min kept.
//   * interaction number b = bounce + 1 (photon.bounce is incremented; random key bounce = b):
//       Diffuse: stores a Hit (position, incoming direction, geometric normal facing the incoming
//         side so incoming·normal < 0, the incoming power). Russian roulette survives with
//         p = min(1, max(albedo.r, albedo.g, albedo.b)) (dim 0); a survivor's power per channel is
//         multiplied by albedo_c / p <= 1, so no channel ever grows (grey albedo: power kept exactly).
//         New direction cosine-weighted about the facing normal (dims 1, 2).
//       Mirror: reflect about the facing normal, power *= reflectance. Stores nothing.
//       Glass: exact unpolarised dielectric Fresnel F (average of r_s^2 and r_p^2; total internal
//         reflection gives F = 1); reflect with probability F (dim 0), power kept; else refract with
//         Snell's law, power *= tint. Stores nothing. Entering/leaving is decided by the outward
//         normal: a triangle's cross(v1 - v0, v2 - v0), a sphere's radial normal; ior is the inside's.
//     After the interaction, a photon that survived with bounce == max_bounces is CutAtLimit (it carries
//     the power it would have continued with). A photon arriving with bounce >= max_bounces is cut at once.
//   * the next flight starts at the hit point offset along the facing normal (towards the side the new
//     direction leaves into) by kOffsetScale * FLT_EPSILON * (the primitive's coordinate magnitude):
//     a bound on the error of the hit point (triangle: from barycentrics, sphere: re-projected on the
//     surface) and of the next intersection test, so the same surface is never hit again at t ~ 0.
//     On a triangle the origin is also pulled towards its centroid by that bound, so a hit rounded onto
//     an edge shared with another wall (room corners far from the origin) does not start outside.
//   * a stored hit needs buffer room: with fewer than the free slots needed the call returns
//     HitBufferFull with the photon as it was before that interaction (deterministic: a later call
//     redoes it identically). Capacity >= max_bounces - photon.bounce is always enough.
// Counts photons_bounced (flights traced), bvh_nodes_visited, primitives_tested, hits_stored.
#include "bvh_traversal.hpp"
#include "geometry.hpp"
#include "hd.hpp"
#include "photon.hpp"
#include "rng.hpp"
#include "sampling.hpp"
#include "scene.hpp"
#include "work_counters.hpp"

#include <cfloat>
#include <cstdint>
#include <cstring>
#include <vector>

namespace gisim {

// Material without its name: plain data for devices.
struct SurfaceMaterial {
  MaterialKind kind = MaterialKind::Diffuse;
  Vec3 albedo{0.5f, 0.5f, 0.5f};
  float ior = 1.5f;
};

std::vector<SurfaceMaterial> flatten_materials(const std::vector<Material>& materials);

struct SceneView {
  GeometryView geometry;
  const SurfaceMaterial* materials = nullptr;
  std::uint32_t material_count = 0;
};

struct LeafView {
  AABB box;
  BvhView bvh;
};

struct BounceParams {
  std::uint32_t seed = 0;
  std::uint32_t frame = 0;
  std::uint32_t max_bounces = 8;  // interactions a photon may have
};

enum class BounceOutcome : std::uint8_t {
  LeftLeaf = 0,       // back to the master for re-binning (whole-scene reference: Escaped instead)
  Absorbed = 1,       // Russian roulette ended it (or zero power)
  CutAtLimit = 2,     // survived its max_bounces-th interaction
  Escaped = 3,        // only from bounce_whole_scene: left the scene box
  HitBufferFull = 4,  // needs more hit slots; photon unchanged since its last completed interaction
};

struct BounceResult {
  BounceOutcome outcome = BounceOutcome::LeftLeaf;
  std::uint32_t hits_written = 0;
  std::uint32_t interactions = 0;  // surface interactions done in this call
};

constexpr float kOffsetScale = 16.f;
constexpr std::uint16_t kPhotonFlagNumericalError = 1u;  // set on a photon ended for a non-finite value

GISIM_HD inline float float_as_bits_offset(float x, int ulps) {
  std::int32_t i;
  std::memcpy(&i, &x, sizeof i);
  i += (x < 0.f) ? -ulps : ulps;
  float y;
  std::memcpy(&y, &i, sizeof y);
  return y;
}

// p moved off the surface along unit n by `dist` (>= what rounding could undo: at least one ulp per axis).
GISIM_HD inline Vec3 offset_origin(Vec3 p, Vec3 n, float dist) {
  Vec3 q = p + n * dist;
  // Guarantee movement in each axis where n has a component, even if dist is below an ulp of p.
  for (int a = 0; a < 3; ++a) {
    if (n[a] > 0.f && q[a] <= p[a])
      q[a] = p[a] == 0.f ? FLT_MIN : (p[a] > 0.f ? float_as_bits_offset(p[a], 1) : float_as_bits_offset(p[a], -1));
    if (n[a] < 0.f && q[a] >= p[a])
      q[a] = p[a] == 0.f ? -FLT_MIN : (p[a] > 0.f ? float_as_bits_offset(p[a], -1) : float_as_bits_offset(p[a], 1));
  }
  return q;
}

GISIM_HD inline float max_abs(Vec3 v) { return fmaxf(fabsf(v.x), fmaxf(fabsf(v.y), fabsf(v.z))); }

// Surface point, outward geometric normal and coordinate magnitude of a hit at distance t.
struct SurfacePoint {
  Vec3 position;
  Vec3 outward;  // unit; triangle: cross(e1, e2) direction; sphere: radial
  float scale;   // magnitude of the coordinates involved, for the offset bound
  Vec3 inward;   // unit, in the surface towards a triangle's centroid (zero for spheres)
  std::uint32_t material;
};

GISIM_HD inline SurfacePoint surface_point(const GeometryView& g, std::uint32_t prim, const Ray& ray, float t) {
  SurfacePoint s;
  if (prim < g.triangle_count) {
    const Triangle& tri = g.triangles[prim];
    const Vec3 e1 = tri.v1 - tri.v0, e2 = tri.v2 - tri.v0;
    // Barycentrics exactly as intersect_triangle computes them; the point from them is accurate to a few
    // ulps of the vertex coordinates whatever t's error.
    const Vec3 pv = cross(ray.direction, e2);
    const float inv_det = 1.f / dot(e1, pv);
    const Vec3 sv = ray.origin - tri.v0;
    float u = dot(sv, pv) * inv_det;
    const Vec3 qv = cross(sv, e1);
    float v = dot(ray.direction, qv) * inv_det;
    u = fminf(fmaxf(u, 0.f), 1.f);
    v = fminf(fmaxf(v, 0.f), 1.f - u);
    s.position = tri.v0 + e1 * u + e2 * v;
    s.outward = normalize_any_scale(cross(e1, e2));
    s.scale = fmaxf(max_abs(tri.v0), fmaxf(max_abs(tri.v1), max_abs(tri.v2)));
    const Vec3 to_c = (tri.v0 + tri.v1 + tri.v2) * (1.f / 3.f) - s.position;
    const float lc = length(to_c);
    s.inward = lc > 0.f ? to_c / lc : Vec3{0.f, 0.f, 0.f};
    s.material = tri.material;
  } else {
    const Sphere& sp = g.spheres[prim - g.triangle_count];
    const Vec3 p = ray.origin + ray.direction * t;
    s.outward = normalize_any_scale(p - sp.center);
    s.position = sp.center + s.outward * sp.radius;
    s.scale = max_abs(sp.center) + sp.radius;
    s.inward = Vec3{0.f, 0.f, 0.f};
    s.material = sp.material;
  }
  return s;
}

GISIM_HD inline Vec3 reflect(Vec3 d, Vec3 n) { return d - n * (2.f * dot(d, n)); }

// Exact dielectric Fresnel reflectance, unpolarised. cos_i > 0 is the cosine on the incident side,
// eta = n_incident / n_transmitted. Writes cos_t (0 under total internal reflection).
GISIM_HD inline float fresnel_dielectric(float cos_i, float eta, float* cos_t_out) {
  const float sin2_t = eta * eta * fmaxf(0.f, 1.f - cos_i * cos_i);
  if (sin2_t >= 1.f) {
    *cos_t_out = 0.f;
    return 1.f;
  }
  const float cos_t = sqrtf(1.f - sin2_t);
  const float rs = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
  const float rp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
  *cos_t_out = cos_t;
  return 0.5f * (rs * rs + rp * rp);
}

// bounce_photon's loop, split at its closest-hit query so that a host can keep many photons' queries
// in flight at once (bvh_interleaved.hpp): a flight is the ray a query traces and the leaf box's exit.
struct BounceFlight {
  Ray ray;
  float t_exit = 0.f;    // where the ray leaves the leaf box: the master resumes there
  float t_search = 0.f;  // the closest-hit query's end: the exit of the box grown by the hit test's error
};

// A hit on a primitive of this leaf lying on the leaf box's face (a wall on the scene's bounds, a
// face on a split plane) can be computed a little past the box's exit, since the hit test's error
// grows with the primitives' coordinates and the box's exit is exact to a few ulps of t. A next leaf
// that does not hold the primitive would not find it, and the photon would fly past a surface the
// whole-scene search hits. So the search runs to the exit of the box grown by the bound the hit point
// offset uses (kOffsetScale ulps of the coordinates' magnitude, the leaf's primitives and the ray's
// origin), and the master still resumes at the box's own exit.
GISIM_HD inline float leaf_search_margin(const LeafView& leaf, const Ray& ray) {
  float scale = max_abs(ray.origin);
  if (!leaf.bvh.root_box.empty())
    scale = fmaxf(scale, fmaxf(max_abs(leaf.bvh.root_box.lo), max_abs(leaf.bvh.root_box.hi)));
  return kOffsetScale * FLT_EPSILON * scale;
}

// The checks before a flight. Returns true with the flight to trace (counted in photons_bounced), or
// false with res.outcome set when the photon is done.
GISIM_HD inline bool bounce_begin_flight(const Photon& photon, const LeafView& leaf, const BounceParams& params,
                                         BounceResult& res, BounceFlight& flight, WorkCounters& counters) {
  if (photon.bounce >= params.max_bounces) {
    res.outcome = BounceOutcome::CutAtLimit;
    return false;
  }
  if (!(max_component(photon.power) > 0.f)) {
    res.outcome = BounceOutcome::Absorbed;
    return false;
  }
  flight.ray = Ray{photon.origin, photon.direction};
  float t0;
  if (!intersect_box(leaf.box, flight.ray, 0.f, FLT_MAX, &t0, &flight.t_exit)) {
    res.outcome = BounceOutcome::LeftLeaf;
    return false;
  }
  const float margin = leaf_search_margin(leaf, flight.ray);
  const AABB grown{leaf.box.lo - Vec3{margin, margin, margin}, leaf.box.hi + Vec3{margin, margin, margin}};
  float t_grown_entry;
  flight.t_search = flight.t_exit;
  if (intersect_box(grown, flight.ray, 0.f, FLT_MAX, &t_grown_entry, &flight.t_search))
    flight.t_search = fmaxf(flight.t_search, flight.t_exit);
  counters.photons_bounced += 1;
  return true;
}

// Applies a flight's closest hit h (over (0, flight.t_search) of the leaf's BVH). Returns true when the
// photon flies again (bounce_begin_flight next), false with res.outcome set when it is done.
GISIM_HD inline bool bounce_finish_flight(Photon& photon, const SceneView& scene, const BounceParams& params,
                                          const BounceFlight& flight, const ClosestHit& h, Hit* hits,
                                          std::uint32_t hit_capacity, BounceResult& res, WorkCounters& counters) {
  const Ray& ray = flight.ray;
  if (h.prim == kNoPrimitive) {
    photon.t_min = fmaxf(photon.t_min, flight.t_exit);
    res.outcome = BounceOutcome::LeftLeaf;
    return false;
  }
  const SurfacePoint sp = surface_point(scene.geometry, h.prim, ray, h.t);
  const Vec3 d = photon.direction;
  // A normal lost to overflow would read as grazing (d·0 = 0) and let the photon pass through the
  // surface: end it as a numerical loss instead, counted as such.
  if (!(dot(sp.outward, sp.outward) > 0.5f) || !all_finite(sp.position)) {
    photon.flags |= kPhotonFlagNumericalError;
    res.outcome = BounceOutcome::Absorbed;
    return false;
  }
  const float d_dot_out = dot(d, sp.outward);
  if (d_dot_out == 0.f) {  // exactly grazing: no interaction, pass on just beyond the hit point
    photon.origin = sp.position + d * (kOffsetScale * FLT_EPSILON * sp.scale);
    photon.t_min = 0.f;
    return true;
  }
  const Vec3 facing = d_dot_out < 0.f ? sp.outward : -sp.outward;  // d·facing < 0
  const SurfaceMaterial m = scene.materials[sp.material];
  const std::uint32_t b = static_cast<std::uint32_t>(photon.bounce) + 1u;
  const Uniform4 u = rng_uniform4(RngKey{params.seed, params.frame, photon.id, b}, 0);
  const float offset = kOffsetScale * FLT_EPSILON * sp.scale;
  Vec3 new_dir, side;
  Vec3 new_power = photon.power;
  bool absorbed = false;
  if (m.kind == MaterialKind::Diffuse) {
    if (res.hits_written >= hit_capacity) {
      res.outcome = BounceOutcome::HitBufferFull;
      return false;
    }
    Hit& hit = hits[res.hits_written++];
    hit.position = sp.position;
    hit.incoming = d;
    hit.normal = facing;
    hit.power = photon.power;
    hit.photon_id = photon.id;
    hit.bounce = static_cast<std::uint16_t>(b);
    hit.flags = 0;
    counters.hits_stored += 1;
    const float p = fminf(1.f, max_component(m.albedo));
    if (!(u.u[0] < p)) {
      absorbed = true;
    } else {
      new_power =
          Vec3{photon.power.x * (m.albedo.x / p), photon.power.y * (m.albedo.y / p), photon.power.z * (m.albedo.z / p)};
      new_power = vmin(new_power, photon.power);  // rounding of a/p must not make a channel grow
      new_dir = normalize(to_world(sample_cosine_hemisphere(u.u[1], u.u[2]), facing));
      side = facing;
    }
  } else if (m.kind == MaterialKind::Mirror) {
    new_dir = normalize(reflect(d, facing));
    new_power = vmin(photon.power * m.albedo, photon.power);
    side = facing;
  } else {
    const bool entering = d_dot_out < 0.f;
    const float eta = entering ? 1.f / m.ior : m.ior;
    const float cos_i = -dot(d, facing);
    float cos_t;
    const float F = fresnel_dielectric(cos_i, eta, &cos_t);
    if (u.u[0] < F) {
      new_dir = normalize(reflect(d, facing));
      side = facing;
    } else {
      new_dir = normalize(d * eta + facing * (eta * cos_i - cos_t));
      new_power = vmin(photon.power * m.albedo, photon.power);
      side = -facing;
    }
  }
  photon.bounce = static_cast<std::uint16_t>(b);
  res.interactions += 1;
  if (absorbed) {
    res.outcome = BounceOutcome::Absorbed;
    return false;
  }
  // The sampled direction must leave on `side`; a rounding-degenerate sample is pushed off the plane.
  if (!(dot(new_dir, side) > 0.f)) new_dir = normalize(new_dir + side * 1e-3f);
  // Pulled into the triangle by the same bound too: a hit within an ulp of an edge can round onto the
  // plane of the adjacent wall (a room corner at 1e5: ulp 0.008), and a ray leaving from that plane
  // would pass through that wall. The pull moves the origin by no more than the error bound.
  const Vec3 pulled = sp.position + sp.inward * offset;
  photon.origin = offset_origin(pulled, side, offset);
  photon.direction = new_dir;
  photon.power = new_power;
  photon.t_min = 0.f;
  if (!all_finite(photon.direction) || !all_finite(photon.power) || !all_finite(photon.origin)) {
    photon.flags |= kPhotonFlagNumericalError;  // ended and counted as absorbed, never propagated
    res.outcome = BounceOutcome::Absorbed;
    return false;
  }
  if (photon.bounce >= params.max_bounces) {
    res.outcome = BounceOutcome::CutAtLimit;
    return false;
  }
  return true;
}

GISIM_HD inline BounceResult bounce_photon(Photon& photon, const LeafView& leaf, const SceneView& scene,
                                           const BounceParams& params, Hit* hits, std::uint32_t hit_capacity,
                                           WorkCounters& counters) {
  BounceResult res;
  BounceFlight flight;
  while (bounce_begin_flight(photon, leaf, params, res, flight, counters)) {
    const ClosestHit h = bvh_closest_hit(leaf.bvh, scene.geometry, flight.ray, 0.f, flight.t_search, counters);
    if (!bounce_finish_flight(photon, scene, params, flight, h, hits, hit_capacity, res, counters)) break;
  }
  return res;
}

// Whole-scene reference: one BVH over every primitive, leaf box = scene box. LeftLeaf becomes Escaped.
struct WholeScene {
  Lbvh bvh;
  AABB box;
  std::vector<SurfaceMaterial> materials;
  SceneView scene_view(const Scene& s) const;
  LeafView leaf_view() const { return LeafView{box, bvh.view()}; }
};

// The box of every primitive, padded by 1e-4 * largest extent + 1e-6 * largest |coordinate| + 1e-4 so
// surfaces lying on the bounds are strictly inside.
AABB padded_scene_box(const Scene& scene);
WholeScene build_whole_scene(const Scene& scene, WorkCounters& counters);

GISIM_HD inline BounceResult bounce_whole_scene(Photon& photon, const LeafView& whole, const SceneView& scene,
                                                const BounceParams& params, Hit* hits, std::uint32_t hit_capacity,
                                                WorkCounters& counters) {
  BounceResult r = bounce_photon(photon, whole, scene, params, hits, hit_capacity, counters);
  if (r.outcome == BounceOutcome::LeftLeaf) r.outcome = BounceOutcome::Escaped;
  return r;
}

}  // namespace gisim
