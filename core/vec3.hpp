#pragma once
// Minimal 3-vector for per-photon code. GLM 0.9.9 (Debian 12) refuses to compile under
// CUDA 13's nvcc, so kernel bodies use this struct; host-only code may still use GLM.
#include <cmath>
#include "hd.hpp"

namespace gisim {

struct Vec3 {
  float x = 0.f, y = 0.f, z = 0.f;
  constexpr Vec3() = default;
  GISIM_HD constexpr Vec3(float x_, float y_, float z_) : x(x_), y(y_), z(z_) {}
  GISIM_HD float operator[](int axis) const { return axis == 0 ? x : (axis == 1 ? y : z); }
  GISIM_HD float& operator[](int axis) { return axis == 0 ? x : (axis == 1 ? y : z); }
};

GISIM_HD inline Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
GISIM_HD inline Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
GISIM_HD inline Vec3 operator-(Vec3 a) { return {-a.x, -a.y, -a.z}; }
GISIM_HD inline Vec3 operator*(Vec3 a, float s) { return {a.x * s, a.y * s, a.z * s}; }
GISIM_HD inline Vec3 operator*(float s, Vec3 a) { return a * s; }
GISIM_HD inline Vec3 operator*(Vec3 a, Vec3 b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
GISIM_HD inline Vec3 operator/(Vec3 a, float s) { return {a.x / s, a.y / s, a.z / s}; }
GISIM_HD inline Vec3& operator+=(Vec3& a, Vec3 b) {
  a = a + b;
  return a;
}
GISIM_HD inline Vec3& operator*=(Vec3& a, float s) {
  a = a * s;
  return a;
}
GISIM_HD inline bool operator==(Vec3 a, Vec3 b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

GISIM_HD inline float dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
GISIM_HD inline Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
GISIM_HD inline float length(Vec3 a) { return sqrtf(dot(a, a)); }
GISIM_HD inline Vec3 normalize(Vec3 a) { return a / length(a); }
// normalize() for any finite magnitude: where dot(a, a) overflows (components beyond ~1.8e19, e.g. the
// cross product of two 3e9-long edges) it first scales by the largest component. Below that it is
// normalize() exactly, so results at ordinary scales do not change by a bit.
GISIM_HD inline Vec3 normalize_any_scale(Vec3 a) {
  const float d = dot(a, a);
  if (d <= 3.0e38f) return normalize(a);
  const float m = fmaxf(fabsf(a.x), fmaxf(fabsf(a.y), fabsf(a.z)));
  return normalize(a / m);
}
GISIM_HD inline Vec3 vmin(Vec3 a, Vec3 b) { return {fminf(a.x, b.x), fminf(a.y, b.y), fminf(a.z, b.z)}; }
GISIM_HD inline Vec3 vmax(Vec3 a, Vec3 b) { return {fmaxf(a.x, b.x), fmaxf(a.y, b.y), fmaxf(a.z, b.z)}; }
GISIM_HD inline float max_component(Vec3 a) { return fmaxf(a.x, fmaxf(a.y, a.z)); }
GISIM_HD inline bool all_finite(Vec3 a) { return is_finite(a.x) && is_finite(a.y) && is_finite(a.z); }

}  // namespace gisim
