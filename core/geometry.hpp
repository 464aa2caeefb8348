#pragma once
// Rays, boxes and ray-primitive intersection: the per-photon geometry shared by the k-d tree walk
// (master binning), the BVH traversal (slave bounce) and the CUDA kernels.
#include "hd.hpp"
#include "scene.hpp"
#include "vec3.hpp"

#include <cfloat>
#include <cstdint>

namespace gisim {

struct Ray {
  Vec3 origin;
  Vec3 direction;  // need not be unit for the box test; unit for the primitive tests' t to be a distance
};

struct AABB {
  Vec3 lo{FLT_MAX, FLT_MAX, FLT_MAX};
  Vec3 hi{-FLT_MAX, -FLT_MAX, -FLT_MAX};

  GISIM_HD void expand(Vec3 p) {
    lo = vmin(lo, p);
    hi = vmax(hi, p);
  }
  GISIM_HD void expand(const AABB& b) {
    lo = vmin(lo, b.lo);
    hi = vmax(hi, b.hi);
  }
  GISIM_HD bool empty() const { return lo.x > hi.x || lo.y > hi.y || lo.z > hi.z; }
  GISIM_HD Vec3 extent() const { return hi - lo; }
  GISIM_HD Vec3 centre() const { return (lo + hi) * 0.5f; }
  GISIM_HD float surface_area() const {
    if (empty()) return 0.f;
    const Vec3 e = extent();
    return 2.f * (e.x * e.y + e.y * e.z + e.z * e.x);
  }
  GISIM_HD bool contains(Vec3 p) const {
    return p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y && p.z >= lo.z && p.z <= hi.z;
  }
};

// gamma(n) of Pharr et al.: bound on the relative rounding error of n float operations.
GISIM_HD inline float rounding_gamma(int n) {
  const float eps = FLT_EPSILON * 0.5f;
  return (n * eps) / (1.f - n * eps);
}

// Slab test. Returns true and the parametric interval [t0, t1] clipped to [t_min, t_max].
// Robust to zero direction components of either sign (a parallel axis only tests the origin against
// the closed slab) and to rays grazing shared faces (t_far scaled by 1+2*gamma(3)).
GISIM_HD inline bool intersect_box(const AABB& box, const Ray& ray, float t_min, float t_max, float* t0_out,
                                   float* t1_out) {
  float t0 = t_min, t1 = t_max;
  for (int axis = 0; axis < 3; ++axis) {
    const float inv = 1.f / ray.direction[axis];
    if (!is_finite(inv)) {
      // Parallel to the slab (direction +0, -0 or denormal): inside the closed slab or a miss. The
      // products below would give 0*(-inf) = NaN next to a wrongly signed inf for -0 on a face.
      if (ray.origin[axis] < box.lo[axis] || ray.origin[axis] > box.hi[axis]) return false;
      continue;
    }
    float t_near = (box.lo[axis] - ray.origin[axis]) * inv;
    float t_far = (box.hi[axis] - ray.origin[axis]) * inv;
    if (t_near > t_far) {
      const float s = t_near;
      t_near = t_far;
      t_far = s;
    }
    t_far *= 1.f + 2.f * rounding_gamma(3);
    // A NaN (origin on the slab plane with a zero direction component) must not shrink the interval.
    t0 = t_near > t0 ? t_near : t0;
    t1 = t_far < t1 ? t_far : t1;
    if (t0 > t1) return false;
  }
  *t0_out = t0;
  *t1_out = t1;
  return true;
}

GISIM_HD inline AABB bounds_of(const Triangle& t) {
  AABB b;
  b.expand(t.v0);
  b.expand(t.v1);
  b.expand(t.v2);
  return b;
}

GISIM_HD inline AABB bounds_of(const Sphere& s) {
  AABB b;
  const Vec3 r{s.radius, s.radius, s.radius};
  b.lo = s.center - r;
  b.hi = s.center + r;
  return b;
}

// Möller–Trumbore, double-sided, given v0 and the edges e1 = v1 - v0, e2 = v2 - v0 (as the BVH stores
// its triangles). Returns the distance along a unit-direction ray in (t_min, t_max), or a negative
// value for a miss.
GISIM_HD inline float intersect_triangle_edges(Vec3 v0, Vec3 e1, Vec3 e2, const Ray& ray, float t_min, float t_max) {
  const Vec3 p = cross(ray.direction, e2);
  const float det = dot(e1, p);
  if (det == 0.f || !is_finite(det)) return -1.f;
  const float inv_det = 1.f / det;
  const Vec3 s = ray.origin - v0;
  const float u = dot(s, p) * inv_det;
  if (u < 0.f || u > 1.f) return -1.f;
  const Vec3 q = cross(s, e1);
  const float v = dot(ray.direction, q) * inv_det;
  if (v < 0.f || u + v > 1.f) return -1.f;
  const float t = dot(e2, q) * inv_det;
  return (t > t_min && t < t_max) ? t : -1.f;
}

// The same for a triangle given by its vertices.
GISIM_HD inline float intersect_triangle(const Triangle& tri, const Ray& ray, float t_min, float t_max) {
  return intersect_triangle_edges(tri.v0, tri.v1 - tri.v0, tri.v2 - tri.v0, ray, t_min, t_max);
}

// Nearest root of |o + t d - c| = r in (t_min, t_max) for a unit direction, or negative for a miss.
GISIM_HD inline float intersect_sphere(const Sphere& sph, const Ray& ray, float t_min, float t_max) {
  const Vec3 oc = ray.origin - sph.center;
  const float b = dot(oc, ray.direction);
  // c computed as (|oc|-r)(|oc|+r) keeps precision for origins near the surface.
  const float len_oc = length(oc);
  const float c = (len_oc - sph.radius) * (len_oc + sph.radius);
  const float disc = b * b - c;
  if (disc < 0.f) return -1.f;
  const float sq = sqrtf(disc);
  const float t_near = -b - sq;
  if (t_near > t_min && t_near < t_max) return t_near;
  const float t_far = -b + sq;
  if (t_far > t_min && t_far < t_max) return t_far;
  return -1.f;
}

GISIM_HD inline Vec3 triangle_normal(const Triangle& t) { return normalize(cross(t.v1 - t.v0, t.v2 - t.v0)); }

}  // namespace gisim
