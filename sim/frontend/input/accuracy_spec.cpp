#include "frontend/input/accuracy_spec.hpp"

#include "frontend/input/scenario.hpp"
#include "frontend/input/scenario_keys.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

namespace gisim {

namespace {
constexpr double kCoord = 1e30;
Vec3 vec(const std::vector<double>& v) { return Vec3{float(v[0]), float(v[1]), float(v[2])}; }

Vec3 unit_normal(const JsonObjectReader& r, const std::string& key) {
  const Vec3 n = vec(r.triple(key, -1e6, 1e6));
  if (!(length(n) > 0.f)) r.fail(key, "a zero vector is not a normal; give any non-zero [x, y, z]");
  return normalize(n);
}

std::vector<QueryPoint> read_points(const JsonObjectReader& points, const Scene& scene) {
  std::vector<QueryPoint> out;
  if (points.has("on_sphere")) {
    const auto n = points.integer("on_sphere", 1, 100000);
    if (scene.spheres.empty()) points.fail("on_sphere", scene.source + " has no sphere to put points on");
    const Sphere& s = scene.spheres.front();
    for (std::int64_t i = 0; i < n; ++i) {  // a Fibonacci spiral: even, deterministic
      const double z = 1 - (2 * i + 1.0) / double(n), r = std::sqrt(std::max(0.0, 1 - z * z));
      const double phi = i * M_PI * (3 - std::sqrt(5.0));
      const Vec3 d{float(r * std::cos(phi)), float(r * std::sin(phi)), float(z)};
      out.push_back(QueryPoint{s.center + d * s.radius, -d});
    }
    points.finish();  // the sphere form has no other key: a grid key beside it is a mistake too
    return out;
  }
  const Vec3 corner = vec(points.triple("corner", -kCoord, kCoord));
  const Vec3 eu = vec(points.triple("edge_u", -kCoord, kCoord)), ev = vec(points.triple("edge_v", -kCoord, kCoord));
  const auto count = points.integer_list("count", 1, 1000);
  if (count.size() != 2) points.fail("count", "expected [nu, nv], two integers in [1, 1000]");
  const Vec3 n = unit_normal(points, "normal");
  points.finish();
  for (std::int64_t i = 0; i < count[0]; ++i)
    for (std::int64_t j = 0; j < count[1]; ++j) {
      const float s = count[0] == 1 ? 0.5f : float(i) / float(count[0] - 1);
      const float t = count[1] == 1 ? 0.5f : float(j) / float(count[1] - 1);
      out.push_back(QueryPoint{corner + eu * s + ev * t, n});
    }
  return out;
}

const Light& first_light(const JsonObjectReader& acc, const Scene& scene, LightKind kind, const char* what) {
  if (scene.lights.size() != 1 || scene.lights[0].kind != kind)
    acc.fail("reference", std::string("needs exactly one ") + what + " light; " + scene.source + " has " +
                              std::to_string(scene.lights.size()) + " light(s) of another kind");
  return scene.lights[0];
}
}  // namespace

DensityRule read_density_rule(const JsonObjectReader& d) {
  DensityRule r;
  const std::string rule = read_choice_key(d, "accuracy.density.rule");
  r.kind = rule == "fixed_k"        ? DensityRuleKind::FixedK
           : rule == "growing_k"    ? DensityRuleKind::GrowingK
           : rule == "fixed_radius" ? DensityRuleKind::FixedRadius
                                    : DensityRuleKind::ShrinkingRadius;
  if (r.kind == DensityRuleKind::FixedRadius || r.kind == DensityRuleKind::ShrinkingRadius) {
    r.radius = float(read_number_key(d, "accuracy.density.radius"));
  } else {
    if (d.has("k") && d.raw("k").is_number_integer() && d.raw("k").get<std::int64_t>() < 3)
      d.fail("k", std::to_string(d.raw("k").get<std::int64_t>()) +
                      " neighbours: the k-NN estimate's variance is infinite below 3; allowed [3, 1000000]");
    r.k = std::uint32_t(read_integer_key(d, "accuracy.density.k"));
  }
  if (r.kind == DensityRuleKind::GrowingK || r.kind == DensityRuleKind::ShrinkingRadius)
    r.reference_photons = read_number_key(d, "accuracy.density.reference_photons");
  if (r.kind == DensityRuleKind::GrowingK) r.exponent = read_number_key(d, "accuracy.density.exponent");
  if (r.kind == DensityRuleKind::ShrinkingRadius) r.alpha = read_number_key(d, "accuracy.density.alpha");
  r.boundary_correction = read_boolean_key(d, "accuracy.density.boundary_correction");
  d.finish();
  return r;
}

std::optional<AccuracySpec> read_accuracy_spec(const JsonObjectReader& root, const Scene& scene) {
  const auto acc = root.optional_object("accuracy");
  if (!acc) return std::nullopt;
  AccuracySpec s;
  if (acc->has("reference") && acc->raw("reference").is_object()) {
    const auto ref = acc->object("reference");
    if (ref.has("photons") == ref.has("seeds"))
      acc->fail("reference",
                "an object names either \"photons\" (a reference map of that many photons) or "
                "\"seeds\" (the spread across that many maps), not both or neither");
    if (ref.has("photons")) {
      s.reference = ReferenceKind::Map;
      s.reference_photons = read_integer_key(ref, "accuracy.reference.photons");
      s.reference_name = "reference_map_" + std::to_string(s.reference_photons);
    } else {
      s.reference = ReferenceKind::Seeds;
      s.seeds = int(read_integer_key(ref, "accuracy.reference.seeds"));
      s.reference_name = "seeds_" + std::to_string(s.seeds);
    }
    ref.finish();
    s.points = read_points(acc->object("points"), scene);
    if (const auto d = acc->optional_object("density")) s.rule = read_density_rule(*d);
    acc->finish();
    return s;
  }
  s.reference_name = read_choice_key(*acc, "accuracy.reference");
  const std::string& n = s.reference_name;
  s.reference = n == "point_light_plane" ? ReferenceKind::PointLightPlane
                : n == "area_light"      ? ReferenceKind::AreaLight
                : n == "sphere_furnace"  ? ReferenceKind::SphereFurnace
                : n == "mirror_ceiling"  ? ReferenceKind::MirrorCeiling
                : n == "glass_slab"      ? ReferenceKind::GlassSlab
                                         : ReferenceKind::None;
  switch (s.reference) {
    case ReferenceKind::PointLightPlane:
    case ReferenceKind::MirrorCeiling:
    case ReferenceKind::GlassSlab:
    case ReferenceKind::SphereFurnace:
      first_light(*acc, scene, LightKind::Point, "point");
      break;
    case ReferenceKind::AreaLight:
      first_light(*acc, scene, LightKind::Area, "area");
      break;
    case ReferenceKind::None:
    case ReferenceKind::Map:
    case ReferenceKind::Seeds:
      break;
  }
  if (s.reference == ReferenceKind::SphereFurnace && scene.spheres.size() != 1)
    acc->fail("reference", "sphere_furnace needs exactly one sphere; " + scene.source + " has " +
                               std::to_string(scene.spheres.size()));
  s.points = read_points(acc->object("points"), scene);
  if (const auto d = acc->optional_object("density")) s.rule = read_density_rule(*d);
  acc->finish();
  return s;
}

OutputSpec read_output_spec(const JsonObjectReader& root, const std::string& scenario_file) {
  OutputSpec o;
  const auto out = root.optional_object("outputs");
  if (!out) return o;
  o.photon_maps = read_boolean_key(*out, "outputs.photon_maps");
  o.render = read_boolean_key(*out, "outputs.render");
  o.render_irradiance = read_choice_key(*out, "outputs.render_view") == "irradiance";
  if (out->has("irradiance_points")) {
    o.irradiance_points_file = resolve_relative_to(scenario_file, read_string_key(*out, "outputs.irradiance_points"));
    try {
      o.irradiance_points = read_query_points(o.irradiance_points_file);
    } catch (const InputError& e) {
      out->fail("irradiance_points", e.what());
    }
  }
  out->finish();
  return o;
}

std::vector<QueryPoint> read_query_points(const std::string& path) {
  require_regular_file(path);  // a FIFO would block the open, a folder fail mid-read
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot read the points file");
  std::string line;
  std::getline(in, line);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != "x,y,z,nx,ny,nz")
    throw InputError(path + ": line 1: expected the header x,y,z,nx,ny,nz, got \"" + line + "\"");
  std::vector<QueryPoint> pts;
  for (int no = 2; std::getline(in, line); ++no) {
    if (line.empty()) continue;
    std::istringstream s(line);
    double v[6] = {0, 0, 0, 0, 0, 0};
    char comma;
    bool ok = true;
    for (int i = 0; i < 6 && ok; ++i) ok = bool(s >> v[i]) && (i == 5 || (s >> comma && comma == ','));
    ok = ok && (s >> std::ws).eof();  // a seventh column, or anything after the sixth, is not a point
    for (double x : v) ok = ok && std::isfinite(x) && std::fabs(x) <= kCoord;
    const Vec3 n{float(v[3]), float(v[4]), float(v[5])};
    if (!ok || !(length(n) > 0.f))
      throw InputError(path + ": line " + std::to_string(no) +
                       ": expected six finite numbers x,y,z,nx,ny,nz with a "
                       "non-zero normal, got \"" +
                       line + "\"");
    pts.push_back(QueryPoint{Vec3{float(v[0]), float(v[1]), float(v[2])}, normalize(n)});
  }
  if (pts.empty()) throw InputError(path + ": no points (one line x,y,z,nx,ny,nz per point after the header)");
  return pts;
}

}  // namespace gisim
