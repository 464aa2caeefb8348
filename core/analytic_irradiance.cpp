#include "analytic_irradiance.hpp"

#include <cmath>

namespace gisim {

namespace {
struct D3 {
  double x, y, z;
};
D3 d3(Vec3 v) { return D3{v.x, v.y, v.z}; }
D3 sub(D3 a, D3 b) { return D3{a.x - b.x, a.y - b.y, a.z - b.z}; }
D3 add(D3 a, D3 b) { return D3{a.x + b.x, a.y + b.y, a.z + b.z}; }
D3 mul(D3 a, double s) { return D3{a.x * s, a.y * s, a.z * s}; }
double dt(D3 a, D3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
D3 cr(D3 a, D3 b) { return D3{a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double len(D3 a) { return std::sqrt(dt(a, a)); }

// Möller–Trumbore in double: does the segment from o along d (t in (0, 1)) cross triangle (a, b, c)?
bool segment_hits(D3 o, D3 d, D3 a, D3 b, D3 c) {
  const D3 e1 = sub(b, a), e2 = sub(c, a), p = cr(d, e2);
  const double det = dt(e1, p);
  if (std::fabs(det) < 1e-300) return false;
  const D3 s = sub(o, a);
  const double u = dt(s, p) / det;
  if (u < 0 || u > 1) return false;
  const D3 qv = cr(s, e1);
  const double v = dt(d, qv) / det;
  if (v < 0 || u + v > 1) return false;
  const double t = dt(e2, qv) / det;
  return t > 0 && t < 1;
}
}  // namespace

double point_light_irradiance(Vec3 light, double power, Vec3 q, Vec3 n) {
  const D3 to = sub(d3(light), d3(q));
  const double r = len(to);
  const double c = dt(to, d3(n)) / r;
  return c > 0 ? power / (4 * M_PI) * c / (r * r) : 0.0;
}

double area_light_irradiance(Vec3 corner, Vec3 edge_u, Vec3 edge_v, bool triangle, double power, Vec3 q, Vec3 n) {
  const D3 c = d3(corner), u = d3(edge_u), v = d3(edge_v);
  const D3 emit_n = cr(u, v);
  const double area = len(emit_n) * (triangle ? 0.5 : 1.0);
  if (dt(sub(d3(q), c), emit_n) <= 0) return 0.0;  // behind the emitter
  const double radiance = power / (M_PI * area);
  std::vector<D3> poly = {c, add(c, u)};
  if (!triangle) poly.push_back(add(add(c, u), v));
  poly.push_back(add(c, v));
  double sum = 0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const D3 a = sub(poly[i], d3(q)), b = sub(poly[(i + 1) % poly.size()], d3(q));
    const D3 g = cr(a, b);
    const double gl = len(g);
    if (gl == 0) continue;
    const double theta = std::atan2(gl, dt(a, b));
    sum += theta * dt(mul(g, 1 / gl), d3(n));
  }
  return radiance / 2 * std::fabs(sum);
}

double sphere_furnace_irradiance(double power, double radius, double albedo, int bounce_limit) {
  const double series = albedo == 1 ? double(bounce_limit) : (1 - std::pow(albedo, bounce_limit)) / (1 - albedo);
  return power / (4 * M_PI * radius * radius) * series;
}

double mirror_point_light_irradiance(Vec3 light, double power, const PlanarMirror& mirror, int bounce_limit, Vec3 q,
                                     Vec3 n) {
  double e = point_light_irradiance(light, power, q, n);
  (void)bounce_limit;  // the physical answer: a run at bounce limit 1 shows the light it drops as bias
  if (mirror.triangles.size() < 3) return e;
  const D3 a = d3(mirror.triangles[0]), b = d3(mirror.triangles[1]), c = d3(mirror.triangles[2]);
  const D3 mn = mul(cr(sub(b, a), sub(c, a)), 1 / len(cr(sub(b, a), sub(c, a))));
  const D3 l = d3(light);
  const D3 image = sub(l, mul(mn, 2 * dt(sub(l, a), mn)));
  // the path q -> image crosses the mirror plane at the reflection point: on the mirror?
  const D3 o = d3(q), d = sub(image, o);
  bool on_mirror = false;
  for (std::size_t i = 0; i + 2 < mirror.triangles.size(); i += 3)
    on_mirror = on_mirror ||
                segment_hits(o, d, d3(mirror.triangles[i]), d3(mirror.triangles[i + 1]), d3(mirror.triangles[i + 2]));
  if (on_mirror)
    e += mirror.reflectance * point_light_irradiance(Vec3{float(image.x), float(image.y), float(image.z)}, power, q, n);
  return e;
}

double fresnel_unpolarised(double cos_i, double eta) {
  const double sin2_t = eta * eta * std::max(0.0, 1 - cos_i * cos_i);
  if (sin2_t >= 1) return 1;
  const double cos_t = std::sqrt(1 - sin2_t);
  const double rs = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
  const double rp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
  return 0.5 * (rs * rs + rp * rp);
}

double glass_slab_floor_irradiance(double h, double power, const GlassSlab& slab, int bounce_limit, Vec3 q) {
  const double t = slab.y1 - slab.y0, air = h - t, n = slab.ior;
  const double rho = std::hypot(double(q.x), double(q.z));
  const double intensity = power / (4 * M_PI);
  auto offset = [&](double theta, int k) {
    const double st = std::sin(theta) / n;
    return air * std::tan(theta) + (2 * k + 1) * t * st / std::sqrt(1 - st * st);
  };
  double e = 0;
  (void)bounce_limit;  // the physical answer, every internal reflection pair (F^(2k) falls below 1e-30 by k = 32)
  for (int k = 0; k < 32; ++k) {
    double theta, slope;
    if (rho < 1e-9 * h) {  // on the axis: sin θ / ρ → 1 / (dρ/dθ at 0)
      slope = air + (2 * k + 1) * t / n;
      theta = 0;
      const double w = std::pow(1 - fresnel_unpolarised(1, 1 / n), 2) * std::pow(fresnel_unpolarised(1, 1 / n), 2 * k);
      e += intensity * w / (slope * slope);
      continue;
    }
    double lo = 0, hi = M_PI / 2 - 1e-12;
    for (int it = 0; it < 200; ++it) {
      const double mid = 0.5 * (lo + hi);
      (offset(mid, k) < rho ? lo : hi) = mid;
    }
    theta = 0.5 * (lo + hi);
    const double dth = 1e-6 * std::max(theta, 1e-3);
    slope = (offset(theta + dth, k) - offset(theta - dth, k)) / (2 * dth);
    const double F = fresnel_unpolarised(std::cos(theta), 1 / n);
    const double w = (1 - F) * (1 - F) * std::pow(F, 2 * k);
    e += intensity * w * std::sin(theta) / (rho * slope);
  }
  return e;
}

}  // namespace gisim
