#include "frontend/analysis/accuracy.hpp"

#include "analytic_irradiance.hpp"
#include "frontend/analysis/csv_table.hpp"
#include "surface_disc.hpp"

#include <algorithm>
#include <cmath>

namespace gisim {

namespace {
PlanarMirror scene_mirror(const Scene& scene) {
  PlanarMirror m;
  for (const Triangle& t : scene.triangles) {
    const Material& mat = scene.materials[t.material];
    if (mat.kind != MaterialKind::Mirror) continue;
    m.triangles.insert(m.triangles.end(), {t.v0, t.v1, t.v2});
    m.reflectance = mat.albedo.x;
  }
  return m;
}

GlassSlab scene_slab(const Scene& scene) {
  GlassSlab s;
  s.y0 = INFINITY;
  s.y1 = -INFINITY;
  for (const Triangle& t : scene.triangles) {
    const Material& mat = scene.materials[t.material];
    if (mat.kind != MaterialKind::Glass) continue;
    s.ior = mat.ior;
    for (const Vec3& p : {t.v0, t.v1, t.v2}) {
      s.y0 = std::min(s.y0, double(p.y));
      s.y1 = std::max(s.y1, double(p.y));
    }
  }
  return s;
}
}  // namespace

double reference_irradiance(const AccuracySpec& spec, const Scene& scene, int bounce_limit, const QueryPoint& p) {
  if (scene.lights.empty()) return 0;
  const Light& L = scene.lights[0];
  const double power = L.power.x;
  switch (spec.reference) {
    case ReferenceKind::PointLightPlane:
      return point_light_irradiance(L.position, power, p.position, p.normal);
    case ReferenceKind::AreaLight:
      return area_light_irradiance(L.position, L.edge_u, L.edge_v, L.triangle_emitter, power, p.position, p.normal);
    case ReferenceKind::SphereFurnace: {
      const Sphere& s = scene.spheres.front();
      return sphere_furnace_irradiance(power, s.radius, scene.materials[s.material].albedo.x, bounce_limit);
    }
    case ReferenceKind::MirrorCeiling:
      return mirror_point_light_irradiance(L.position, power, scene_mirror(scene), bounce_limit, p.position, p.normal);
    case ReferenceKind::GlassSlab: {
      // the closed form puts the light on the y axis: shift the point instead
      const Vec3 q{p.position.x - L.position.x, p.position.y, p.position.z - L.position.z};
      return glass_slab_floor_irradiance(L.position.y, power, scene_slab(scene), bounce_limit, q);
    }
    case ReferenceKind::None:
    case ReferenceKind::Map:
    case ReferenceKind::Seeds:
      return 0;  // not closed forms: accuracy_reference.hpp
  }
  return 0;
}

IrradianceEstimate estimate_at(const PhotonMap& map, const Scene& scene, const DensityRule& rule, double emitted,
                               const QueryPoint& p, std::vector<Neighbour>& scratch, WorkCounters& counters) {
  IrradianceEstimate e = estimate_irradiance(map, p.position, p.normal, rule, emitted, scratch, counters);
  if (rule.boundary_correction && e.radius > 0.f) {
    const double area = disc_area_on_surface(scene, p.position, p.normal, e.radius);
    if (area > 0) e.irradiance = e.power_sum * float(1.0 / area);
  }
  return e;
}

CellAccuracy measure_accuracy(const AccuracySpec& spec, const Scene& scene, int bounce_limit, const PhotonMap& map,
                              double emitted, const std::vector<double>* reference) {
  CellAccuracy a;
  a.reference = spec.reference_name;
  a.density_rule = density_rule_label(spec.rule);
  a.k = neighbours_for(spec.rule, emitted);
  std::vector<Neighbour> scratch;
  WorkCounters counters;
  double s1 = 0, s2 = 0, radius = 0, edge = 0;
  for (std::size_t i = 0; i < spec.points.size(); ++i) {
    const QueryPoint& p = spec.points[i];
    const IrradianceEstimate e = estimate_at(map, scene, spec.rule, emitted, p, scratch, counters);
    radius += e.radius;
    a.coincident_estimates += e.coincident;
    const double exact = reference                               ? (*reference)[i]
                         : spec.reference == ReferenceKind::None ? 0
                                                                 : reference_irradiance(spec, scene, bounce_limit, p);
    const bool open_edge = e.radius > 0.f && disc_area_on_surface(scene, p.position, p.normal, e.radius) <
                                                 0.95 * M_PI * double(e.radius) * e.radius;
    if (!(exact > 0)) continue;
    const double rel = e.irradiance.x / exact - 1;
    s1 += rel;
    s2 += rel * rel;
    ++a.points;
    if (open_edge) {
      ++a.edge_points;
      edge += rel;
    }
  }
  if (a.points > 0) {
    a.rms_rel_error = std::sqrt(s2 / double(a.points));
    a.bias = s1 / double(a.points);
  }
  if (a.edge_points > 0) a.edge_bias = edge / double(a.edge_points);
  if (!spec.points.empty()) a.mean_radius = radius / double(spec.points.size());
  return a;
}

std::string irradiance_table_csv(const PhotonMap& map, const Scene* scene, const DensityRule& rule, double emitted,
                                 const std::vector<QueryPoint>& points, std::size_t* unbounded_points) {
  CsvTable t({"x", "y", "z", "nx", "ny", "nz", "irradiance_r", "irradiance_g", "irradiance_b", "radius", "found"});
  std::vector<Neighbour> scratch;
  WorkCounters counters;
  const Scene empty;
  for (const QueryPoint& p : points) {
    const IrradianceEstimate e = estimate_at(map, scene ? *scene : empty, rule, emitted, p, scratch, counters);
    if (unbounded_points && std::isinf(e.irradiance.x + e.irradiance.y + e.irradiance.z)) ++*unbounded_points;
    t.add(p.position.x).add(p.position.y).add(p.position.z).add(p.normal.x).add(p.normal.y).add(p.normal.z);
    t.add(e.irradiance.x).add(e.irradiance.y).add(e.irradiance.z).add(e.radius).add(e.found).end_row();
  }
  return t.str();
}

}  // namespace gisim
