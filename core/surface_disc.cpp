#include "surface_disc.hpp"

#include <algorithm>
#include <cmath>

namespace gisim {

namespace {

double cross2(const double p[2], const double q[2]) { return p[0] * q[1] - p[1] * q[0]; }

// Signed area of disc (0, r) ∩ triangle (0, p, q): split p→q where it crosses the circle; a piece
// inside the circle adds its triangle with the centre, a piece outside adds the circular sector.
double edge_piece(double r, const double p[2], const double q[2]) {
  const double d[2] = {q[0] - p[0], q[1] - p[1]};
  const double A = d[0] * d[0] + d[1] * d[1];
  if (A == 0) return 0;
  const double B = 2 * (p[0] * d[0] + p[1] * d[1]);
  const double C = p[0] * p[0] + p[1] * p[1] - r * r;
  double ts[4] = {0, 0, 0, 1};
  int n = 1;
  const double disc = B * B - 4 * A * C;
  if (disc > 0) {
    const double s = std::sqrt(disc);
    for (double t : {(-B - s) / (2 * A), (-B + s) / (2 * A)})
      if (t > 0 && t < 1) ts[n++] = t;
  }
  ts[n++] = 1;
  double area = 0;
  for (int i = 0; i + 1 < n; ++i) {
    const double a[2] = {p[0] + d[0] * ts[i], p[1] + d[1] * ts[i]};
    const double b[2] = {p[0] + d[0] * ts[i + 1], p[1] + d[1] * ts[i + 1]};
    const double tm = 0.5 * (ts[i] + ts[i + 1]);
    const double m[2] = {p[0] + d[0] * tm, p[1] + d[1] * tm};
    if (m[0] * m[0] + m[1] * m[1] <= r * r) area += 0.5 * cross2(a, b);
    else area += 0.5 * r * r * std::atan2(cross2(a, b), a[0] * b[0] + a[1] * b[1]);
  }
  return area;
}

}  // namespace

double disc_triangle_area(double r, const double a[2], const double b[2], const double c[2]) {
  return std::fabs(edge_piece(r, a, b) + edge_piece(r, b, c) + edge_piece(r, c, a));
}

double disc_area_on_surface(const Scene& scene, Vec3 q, Vec3 n, double r) {
  const double full = M_PI * r * r;
  if (scene.triangles.empty() || !(r > 0)) return full;
  // tangent basis of the plane
  const Vec3 helper = std::fabs(n.x) < 0.9f ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  const Vec3 u = normalize(cross(n, helper));
  const Vec3 v = cross(n, u);
  float extent = 0;
  for (const Triangle& t : scene.triangles)
    for (const Vec3& p : {t.v0, t.v1, t.v2})
      extent = std::max({extent, std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)});
  const double plane_tol = 1e-5 * std::max(1.0f, extent);
  double area = 0;
  bool on_surface = false;
  for (const Triangle& t : scene.triangles) {
    const Vec3 tn = cross(t.v1 - t.v0, t.v2 - t.v0);
    const float len = length(tn);
    if (!(len > 0.f) || std::fabs(dot(tn, n)) / len < 1.f - 1e-4f) continue;
    if (std::fabs(dot(t.v0 - q, n)) > plane_tol) continue;
    double pts[3][2];
    int i = 0;
    for (const Vec3& p : {t.v0, t.v1, t.v2}) {
      pts[i][0] = dot(p - q, u);
      pts[i][1] = dot(p - q, v);
      ++i;
    }
    on_surface = true;
    area += disc_triangle_area(r, pts[0], pts[1], pts[2]);
  }
  return on_surface ? std::min(area, full) : full;
}

}  // namespace gisim
