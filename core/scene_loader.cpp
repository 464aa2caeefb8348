// Scene file reference. All lengths in scene units (the Cornell box uses millimetres), all colours RGB.
//
// | key path                      | type                 | allowed / default                    | meaning |
// |-------------------------------|----------------------|--------------------------------------|---------|
// | materials                     | list of objects      | required, >= 1 entry                 | referenced by name from shapes |
// | materials[].name              | string               | required, unique, non-empty          | |
// | materials[].type              | string               | "diffuse", "mirror", "glass"         | |
// | materials[].albedo            | [r,g,b]              | diffuse only, required, each [0, 1]  | Lambertian reflectance |
// | materials[].reflectance       | [r,g,b]              | mirror only, default [1,1,1], [0, 1] | perfect specular reflection |
// | materials[].ior               | number               | glass only, required, [1, 4]         | index of refraction |
// | materials[].tint              | [r,g,b]              | glass only, default [1,1,1], [0, 1]  | transmission colour |
// | shapes                        | list of objects      | required (may be empty)              | geometry; ids: triangles in file order, then spheres |
// | shapes[].type                 | string               | "mesh", "sphere", "quad", "box", "sphere_mesh" | |
// | shapes[].name                 | string               | optional                             | for people and messages only |
// | shapes[].material             | string               | required, a materials[].name         | |
// | shapes[].vertices             | list of [x,y,z]      | mesh: inline (with indices), each abs(coord) <= 1e12 | |
// | shapes[].indices              | list of integers     | mesh: inline, 3 per triangle, each in [0, vertices-1] | |
// | shapes[].file                 | string               | mesh: instead of vertices/indices; Wavefront OBJ, relative to the scene file | polygons triangulated; `v` lines must hold three finite numbers; `f` corners integer indices in range (negative: relative), 3 or more; line ends \n, \r\n or \r; .mtl ignored |
// | shapes[].transform            | object               | mesh only, optional                  | p' = p * scale + translate |
// | shapes[].transform.scale      | number or [x,y,z]    | default 1, each in [1e-9, 1e9]       | |
// | shapes[].transform.translate  | [x,y,z]              | default [0,0,0], each abs <= 1e12    | |
// | shapes[].center               | [x,y,z]              | sphere, required                     | |
// | shapes[].radius               | number               | sphere, required, [1e-9, 1e12]       | |
// | shapes[].motion.velocity      | [x,y,z]              | sphere only, optional, each abs <= 1e12 | linear path: displacement per frame, scene units (scene_motion.hpp) |
// | shapes[].corner               | [x,y,z]              | quad, required                       | parallelogram corner + s*edge_u + t*edge_v, 2 triangles |
// | shapes[].edge_u, edge_v       | [x,y,z]              | quad, required, not parallel         | normal = cross(edge_u, edge_v) |
// | shapes[].min, max             | [x,y,z]              | box, required, min < max on each axis | axis-aligned box, 12 triangles, normals outward |
// | shapes[].center, radius       | as for sphere        | sphere_mesh, required                | a tessellated sphere (large generated scenes) |
// | shapes[].rings, segments      | integer              | sphere_mesh, required, [3, 4096] each | latitude bands x longitude slices: 2*segments*(rings-1) triangles (pole bands are fans); winding unspecified, so use diffuse or mirror, not glass |
// | lights                        | list of objects      | required, >= 1 entry                 | |
// | lights[].type                 | string               | "point", "spot", "area"              | |
// | lights[].power                | [r,g,b]              | required, each 0 or in [1e-6, 1e12], sum > 0 | radiant power, watts |
// | lights[].position             | [x,y,z]              | point, spot: required                | |
// | lights[].direction            | [x,y,z]              | spot: required, non-zero (normalised) | cone axis |
// | lights[].half_angle_deg       | number               | spot: required, (0, 180]             | cone half-angle |
// | lights[].shape                | string               | area: "quad" (default) or "triangle" | |
// | lights[].corner, edge_u, edge_v | [x,y,z]            | area: required, not parallel         | emitter spans corner + s*edge_u + t*edge_v (triangle: s+t <= 1); emits on the side of cross(edge_u, edge_v) |
// | camera                        | object               | required                             | |
// | camera.position, look_at      | [x,y,z]              | required, distinct                   | |
// | camera.up                     | [x,y,z]              | default [0,1,0], not parallel to the view direction | |
// | camera.vertical_fov_deg       | number               | (0, 180); or give focal_length + film_height | |
// | camera.focal_length, film_height | number            | both (0, 1e6]; fov = 2 atan(film_height / (2 focal_length)) | |
// | camera.width, camera.height   | integer              | default 256, [1, 16384]              | image size in pixels |
//
// A scene holds at most 16,777,216 triangles (2^24) and 65,536 lights.
// Unknown keys anywhere are errors. Every coordinate (also [x,y,z] keys above) must be finite with
// abs(value) <= 1e12 (see kCoord). Zero-area mesh triangles are kept here; the k-d partition drops and reports them.
#include "scene_loader.hpp"

#include "scene_motion.hpp"

#include <tiny_obj_loader.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

namespace gisim {

namespace {

// Largest |coordinate| and radius. Intersection runs in float: Moller-Trumbore's t is a triple
// product of coordinate differences, (2 sqrt(3) 1e12)^3 = 4e37 < FLT_MAX, and at 1e13 it overflows
// and photons pass through walls (issue 14: closed boxes tested to 3e12, lost from 1e13 up).
constexpr double kCoord = 1e12;
// Beyond this the run's k-d build and copies need tens of GiB (a 33.5M-triangle sphere_mesh ended
// in std::bad_alloc after minutes): refuse at load instead.
constexpr std::size_t kMaxTriangles = std::size_t(1) << 24;
constexpr std::size_t kMaxLights = 65536;
constexpr double kMinLightPower = 1e-6;  // watts per channel, when not 0

Vec3 to_vec(const std::vector<double>& v) { return Vec3{float(v[0]), float(v[1]), float(v[2])}; }

Vec3 read_point(const JsonObjectReader& r, const std::string& key) { return to_vec(r.triple(key, -kCoord, kCoord)); }

Vec3 read_colour(const JsonObjectReader& r, const std::string& key, const char* what) {
  const auto& v = r.raw(key);
  if (!v.is_array() || v.size() != 3)
    r.fail(key, std::string("expected ") + what + " as three numbers [r, g, b], each in [0, 1], got " + excerpt(v));
  for (std::size_t i = 0; i < 3; ++i) {
    if (!v[i].is_number())
      r.fail(key, std::string("expected ") + what + " as three numbers [r, g, b], each in [0, 1], got " + excerpt(v));
    const double x = v[i].get<double>();
    if (!std::isfinite(x) || x < 0.0)
      r.fail(key, std::string("negative ") + what + " " + excerpt(v) + "; allowed: each channel in [0, 1]");
    if (x > 1.0)
      r.fail(key,
             std::string(what) + " " + excerpt(v) + " above 1 (would create energy); allowed: each channel in [0, 1]");
  }
  return to_vec(r.triple(key, 0.0, 1.0));
}

Vec3 colour_or(const JsonObjectReader& r, const std::string& key, Vec3 fallback, const char* what) {
  return r.has(key) ? read_colour(r, key, what) : fallback;
}

bool parallel(Vec3 a, Vec3 b) {
  const Vec3 c = cross(a, b);
  return !(dot(c, c) > 0.f) || !is_finite(dot(c, c));
}

struct Ctx {
  std::string file;
  std::string dir;
  std::map<std::string, std::uint32_t> materials;
  std::string material_names;
};

std::uint32_t material_of(const JsonObjectReader& r, const Ctx& ctx) {
  const std::string name = r.string("material");
  auto it = ctx.materials.find(name);
  if (it == ctx.materials.end())
    r.fail("material", "unknown material \"" + name + "\"; defined: " + ctx.material_names);
  return it->second;
}

void add_quad(Scene& s, Vec3 c, Vec3 u, Vec3 v, std::uint32_t m) {
  s.triangles.push_back(Triangle{c, c + u, c + u + v, m});
  s.triangles.push_back(Triangle{c, c + u + v, c + v, m});
}

// UV sphere: rings latitude bands, segments longitude slices; the pole bands are triangle fans.
void add_sphere_mesh(Scene& s, Vec3 c, float r, int rings, int segments, std::uint32_t m) {
  const double pi = 3.14159265358979323846;
  auto point = [&](int ring, int seg) {
    const double theta = pi * ring / rings, phi = 2 * pi * (seg % segments) / segments;
    return c + Vec3{float(std::sin(theta) * std::cos(phi)), float(std::cos(theta)),
                    float(std::sin(theta) * std::sin(phi))} *
                   r;
  };
  s.triangles.reserve(s.triangles.size() + 2 * std::size_t(segments) * std::size_t(rings - 1));  // a million, once
  for (int ring = 0; ring < rings; ++ring)
    for (int seg = 0; seg < segments; ++seg) {
      const Vec3 a = point(ring, seg), b = point(ring, seg + 1), cc = point(ring + 1, seg),
                 d = point(ring + 1, seg + 1);
      if (ring > 0) s.triangles.push_back(Triangle{a, b, cc, m});
      if (ring < rings - 1) s.triangles.push_back(Triangle{b, d, cc, m});
    }
}

void check_vertex(const JsonObjectReader& r, const std::string& key, const std::string& where, Vec3 p) {
  // float(1e12) is a little off 1e12: compare in float, so that a vertex given as exactly the limit passes.
  const float limit = float(kCoord);
  if (!all_finite(p) || std::fabs(p.x) > limit || std::fabs(p.y) > limit || std::fabs(p.z) > limit)
    r.fail(key, where + ": non-finite or huge vertex; allowed: finite coordinates with |value| <= 1e+12");
}

bool is_integer_token(const std::string& t) {
  const std::size_t digits = (!t.empty() && t[0] == '-') ? 1 : 0;
  return t.size() > digits && t.find_first_not_of("0123456789", digits) == std::string::npos;
}

// The OBJ text with every line ending made "\n", after checking what tinyobjloader would take
// silently: "nan", "inf" or "1,5" read as 0, and face indices that are out of range, not integers
// ("1.5" read as 1) or too large for an int (wrapped round). `f` needs at least three corners.
std::string checked_obj_text(const JsonObjectReader& r, const std::string& path) {
  std::string text = read_text_file(path, r.file() + ": " + r.path_of("file"));
  std::string unified;
  unified.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '\r') {
      unified += '\n';
      if (i + 1 < text.size() && text[i + 1] == '\n') ++i;
    } else {
      unified += text[i];
    }
  }
  const auto line_error = [&](std::size_t line_no, const std::string& line, const std::string& what) {
    r.fail("file", "\"" + path + "\" line " + std::to_string(line_no) + ": \"" + line.substr(0, 120) + "\" " + what);
  };
  std::size_t vertex_total = 0;
  {
    std::istringstream in(unified);
    std::string line, tag;
    while (std::getline(in, line)) {
      std::istringstream ls(line);
      if ((ls >> tag) && tag == "v") ++vertex_total;
    }
  }
  std::istringstream in(unified);
  std::string line;
  std::size_t vertices_so_far = 0;
  for (std::size_t line_no = 1; std::getline(in, line); ++line_no) {
    std::istringstream ls(line);
    std::string tag;
    if (!(ls >> tag)) continue;
    if (tag == "v") {
      ++vertices_so_far;
      for (int k = 0; k < 3; ++k) {
        std::string tok;
        char* end = nullptr;
        const double x = (ls >> tok) ? std::strtod(tok.c_str(), &end) : NAN;
        if (tok.empty() || end == nullptr || *end != '\0' || !std::isfinite(x) || std::fabs(x) > kCoord)
          line_error(line_no, line, "is not a vertex of three finite numbers; allowed: |value| <= 1e+12");
      }
    } else if (tag == "f") {
      int corners = 0;
      std::string tok;
      while (ls >> tok) {
        ++corners;
        const std::string index = tok.substr(0, tok.find('/'));
        for (std::size_t from = index.size(); from < tok.size();) {  // texture and normal indices: integers or empty
          const std::size_t to = std::min(tok.find('/', from + 1), tok.size());
          const std::string part = tok.substr(from + 1, to - from - 1);
          if (!part.empty() && !is_integer_token(part))
            line_error(line_no, line, "has corner \"" + tok + "\", which is not v, v/vt, v//vn or v/vt/vn in integers");
          from = to;
        }
        // Positive indices count from the file's first vertex; negative ones back from the last read.
        const bool ok_syntax = is_integer_token(index) && index.size() <= 19;
        const long long i = ok_syntax ? std::strtoll(index.c_str(), nullptr, 10) : 0;
        const bool in_range =
            ok_syntax && ((i > 0 && std::size_t(i) <= vertex_total) || (i < 0 && std::size_t(-i) <= vertices_so_far));
        if (!in_range)
          line_error(line_no, line,
                     "has vertex index \"" + index + "\"; allowed: an integer in [1, " + std::to_string(vertex_total) +
                         "] or in [-" + std::to_string(vertices_so_far) + ", -1] (relative)");
      }
      if (corners < 3) line_error(line_no, line, "has fewer than 3 corners; allowed: a polygon of 3 or more");
    }
  }
  return unified;
}

void read_mesh(const JsonObjectReader& r, const Ctx& ctx, std::uint32_t mat, Scene& scene) {
  Vec3 scale{1.f, 1.f, 1.f}, translate{};
  if (auto t = r.optional_object("transform")) {
    if (t->has("scale")) {
      const auto& sv = t->raw("scale");
      if (sv.is_number()) {
        const double k = t->number("scale", 1e-9, 1e9);
        scale = Vec3{float(k), float(k), float(k)};
      } else {
        scale = to_vec(t->triple("scale", 1e-9, 1e9));
      }
    }
    if (t->has("translate")) translate = read_point(*t, "translate");
    t->finish();
  }
  std::vector<Vec3> verts;
  std::vector<std::int64_t> idx;
  const bool inline_mesh = r.has("vertices") || r.has("indices");
  if (inline_mesh && r.has("file")) r.fail("file", "give either \"file\" or \"vertices\" + \"indices\", not both");
  if (inline_mesh) {
    const auto& v = r.raw("vertices");
    if (!v.is_array() || v.empty()) r.fail("vertices", "expected a non-empty list of [x, y, z], got " + excerpt(v));
    for (std::size_t i = 0; i < v.size(); ++i) {
      const std::string key = "vertices[" + std::to_string(i) + "]";
      const auto& e = v[i];
      if (!e.is_array() || e.size() != 3 || !e[0].is_number() || !e[1].is_number() || !e[2].is_number())
        r.fail(key, "expected three numbers [x, y, z], got " + excerpt(e));
      for (std::size_t k = 0; k < 3; ++k)
        if (!(std::fabs(e[k].get<double>()) <= kCoord)) check_vertex(r, key, excerpt(e), Vec3{NAN, NAN, NAN});
      const Vec3 p{float(e[0].get<double>()), float(e[1].get<double>()), float(e[2].get<double>())};
      check_vertex(r, key, excerpt(e), p);
      verts.push_back(p);
    }
    idx = r.integer_list("indices", 0, std::int64_t(verts.size()) - 1);
    if (idx.size() % 3 != 0)
      r.fail("indices",
             "has " + std::to_string(idx.size()) + " entries; allowed: a multiple of 3 (one triple per triangle)");
  } else {
    const std::string path = r.input_file("file");
    const std::string text = checked_obj_text(r, path);
    tinyobj::ObjReaderConfig cfg;
    cfg.triangulate = true;
    cfg.mtl_search_path = ctx.dir;
    tinyobj::ObjReader obj;
    if (!obj.ParseFromString(text, "", cfg)) r.fail("file", "cannot parse OBJ file \"" + path + "\": " + obj.Error());
    const auto& a = obj.GetAttrib();
    for (std::size_t i = 0; i + 2 < a.vertices.size(); i += 3) {
      const Vec3 p{a.vertices[i], a.vertices[i + 1], a.vertices[i + 2]};
      check_vertex(r, "file", "\"" + path + "\" vertex " + std::to_string(i / 3 + 1), p);
      verts.push_back(p);
    }
    for (const auto& shape : obj.GetShapes()) {
      for (const auto& ix : shape.mesh.indices) {
        if (ix.vertex_index < 0 || std::size_t(ix.vertex_index) >= verts.size())
          r.fail("file", "\"" + path + "\": vertex index " + std::to_string(ix.vertex_index + 1) +
                             " out of range; allowed [1, " + std::to_string(verts.size()) + "]");
        idx.push_back(ix.vertex_index);
      }
    }
    if (idx.empty() || idx.size() % 3 != 0) r.fail("file", "\"" + path + "\": no triangles");
  }
  for (Vec3& p : verts) {
    p = p * scale + translate;
    check_vertex(r, inline_mesh ? "vertices" : "file", "after transform", p);
  }
  for (std::size_t i = 0; i < idx.size(); i += 3)
    scene.triangles.push_back(
        Triangle{verts[std::size_t(idx[i])], verts[std::size_t(idx[i + 1])], verts[std::size_t(idx[i + 2])], mat});
}

void read_shape(const JsonObjectReader& r, const Ctx& ctx, Scene& scene, std::vector<Sphere>& spheres) {
  const std::string type = r.choice("type", {"mesh", "sphere", "quad", "box", "sphere_mesh"});
  const std::uint32_t mat = material_of(r, ctx);
  r.string_or("name", "");
  read_shape_motion(r, type);  // validated here; the frame cycle reads it (scene_motion.hpp)
  if (type == "mesh") {
    read_mesh(r, ctx, mat, scene);
  } else if (type == "sphere") {
    Sphere s;
    s.center = read_point(r, "center");
    s.radius = float(r.number("radius", 1e-9, kCoord));
    s.material = mat;
    spheres.push_back(s);
  } else if (type == "sphere_mesh") {
    const Vec3 centre = read_point(r, "center");
    const float radius = float(r.number("radius", 1e-9, kCoord));
    const int rings = int(r.integer("rings", 3, 4096)), segments = int(r.integer("segments", 3, 4096));
    const std::size_t made = 2 * std::size_t(segments) * std::size_t(rings - 1);
    if (scene.triangles.size() + made > kMaxTriangles)
      r.fail("rings", "rings x segments make " + std::to_string(made) + " triangles, " +
                          std::to_string(scene.triangles.size() + made) + " in the scene so far; allowed: at most " +
                          std::to_string(kMaxTriangles) + " triangles in a scene");
    add_sphere_mesh(scene, centre, radius, rings, segments, mat);
  } else if (type == "quad") {
    const Vec3 c = read_point(r, "corner"), u = read_point(r, "edge_u"), v = read_point(r, "edge_v");
    if (parallel(u, v)) r.fail("edge_v", "parallel to edge_u (zero area); allowed: two non-parallel edges");
    add_quad(scene, c, u, v, mat);
  } else {
    const Vec3 lo = read_point(r, "min"), hi = read_point(r, "max");
    if (!(lo.x < hi.x && lo.y < hi.y && lo.z < hi.z)) r.fail("max", "must exceed min on every axis");
    const Vec3 e = hi - lo;
    const Vec3 ex{e.x, 0, 0}, ey{0, e.y, 0}, ez{0, 0, e.z};
    add_quad(scene, lo, ez, ey, mat);                      // x = lo, normal -x
    add_quad(scene, Vec3{hi.x, lo.y, lo.z}, ey, ez, mat);  // x = hi, normal +x
    add_quad(scene, lo, ex, ez, mat);                      // y = lo, normal -y
    add_quad(scene, Vec3{lo.x, hi.y, lo.z}, ez, ex, mat);  // y = hi, normal +y
    add_quad(scene, lo, ey, ex, mat);                      // z = lo, normal -z
    add_quad(scene, Vec3{lo.x, lo.y, hi.z}, ex, ey, mat);  // z = hi, normal +z
  }
  if (scene.triangles.size() > kMaxTriangles)
    r.fail("type", "the scene has " + std::to_string(scene.triangles.size()) +
                       " triangles after this shape; allowed: at most " + std::to_string(kMaxTriangles));
  r.finish();
}

Material read_material(const JsonObjectReader& r) {
  Material m;
  m.name = r.string("name");
  if (m.name.empty()) r.fail("name", "empty name; allowed: a non-empty string");
  const std::string type = r.choice("type", {"diffuse", "mirror", "glass"});
  if (type == "diffuse") {
    m.kind = MaterialKind::Diffuse;
    m.albedo = read_colour(r, "albedo", "albedo");
  } else if (type == "mirror") {
    m.kind = MaterialKind::Mirror;
    m.albedo = colour_or(r, "reflectance", Vec3{1.f, 1.f, 1.f}, "reflectance");
  } else {
    m.kind = MaterialKind::Glass;
    if (r.has("ior")) {
      const auto& v = r.raw("ior");
      if (v.is_number() && v.get<double>() < 1.0)
        r.fail("ior", "index of refraction " + excerpt(v) + " below 1; allowed: [1, 4]");
    }
    m.ior = float(r.number("ior", 1.0, 4.0));
    m.albedo = colour_or(r, "tint", Vec3{1.f, 1.f, 1.f}, "tint");
  }
  r.finish();
  return m;
}

Light read_light(const JsonObjectReader& r) {
  Light l;
  const std::string type = r.choice("type", {"point", "spot", "area"});
  const std::vector<double> power = r.triple("power", 0.0, 1e12);
  // A photon carries power / photons (up to 2^31) through many bounces in float: a channel below
  // kMinLightPower would underflow to nothing and every photon would look "absorbed".
  for (double channel : power)
    if (channel > 0.0 && channel < kMinLightPower)
      r.fail("power", "channel " + excerpt(channel) + " W is tiny; allowed: each channel 0 or in [1e-06, 1e+12] W");
  l.power = to_vec(power);
  if (!(l.power.x + l.power.y + l.power.z > 0.f)) r.fail("power", "all channels zero; allowed: a positive total");
  if (type == "point" || type == "spot") {
    l.kind = type == "point" ? LightKind::Point : LightKind::Spot;
    l.position = read_point(r, "position");
    if (type == "spot") {
      const Vec3 d = read_point(r, "direction");
      if (!(length(d) > 0.f) || !is_finite(length(d))) r.fail("direction", "must be a non-zero finite vector");
      l.direction = normalize(d);
      const double half = r.number("half_angle_deg", 0.0, 180.0);
      if (!(half > 0.0)) r.fail("half_angle_deg", "must be above 0; allowed (0, 180]");
      l.cos_cutoff = float(std::cos(half * M_PI / 180.0));
    }
  } else {
    l.kind = LightKind::Area;
    l.triangle_emitter = r.choice_or("shape", "quad", {"quad", "triangle"}) == "triangle";
    l.position = read_point(r, "corner");
    l.edge_u = read_point(r, "edge_u");
    l.edge_v = read_point(r, "edge_v");
    if (parallel(l.edge_u, l.edge_v))
      r.fail("edge_v", "parallel to edge_u (zero area); allowed: two non-parallel edges");
    l.direction = normalize(cross(l.edge_u, l.edge_v));
  }
  r.finish();
  return l;
}

Camera read_camera(const JsonObjectReader& r) {
  Camera c;
  c.position = read_point(r, "position");
  c.look_at = read_point(r, "look_at");
  if (c.position == c.look_at) r.fail("look_at", "equals position; allowed: a distinct point");
  if (r.has("up")) c.up = read_point(r, "up");
  if (parallel(c.up, c.look_at - c.position)) r.fail("up", "zero or parallel to the view direction");
  if (r.has("vertical_fov_deg")) {
    if (r.has("focal_length") || r.has("film_height"))
      r.fail("vertical_fov_deg", "give either vertical_fov_deg or focal_length + film_height, not both");
    const double fov = r.number("vertical_fov_deg", 0.0, 180.0);
    if (!(fov > 0.0 && fov < 180.0)) r.fail("vertical_fov_deg", "allowed (0, 180)");
    c.vertical_fov_deg = float(fov);
  } else if (r.has("focal_length") || r.has("film_height")) {
    const double f = r.number("focal_length", 0.0, 1e6), h = r.number("film_height", 0.0, 1e6);
    if (!(f > 0.0)) r.fail("focal_length", "allowed (0, 1e6]");
    if (!(h > 0.0)) r.fail("film_height", "allowed (0, 1e6]");
    c.vertical_fov_deg = float(2.0 * std::atan(h / (2.0 * f)) * 180.0 / M_PI);
  } else {
    r.fail("vertical_fov_deg", "required key is missing (or give focal_length + film_height)");
  }
  c.width = int(r.integer_or("width", 256, 1, 16384));
  c.height = int(r.integer_or("height", 256, 1, 16384));
  r.finish();
  return c;
}

}  // namespace

Scene scene_from_json(const nlohmann::json& doc, const std::string& file) {
  Scene scene;
  scene.source = file;
  Ctx ctx;
  ctx.file = file;
  const auto slash = file.find_last_of('/');
  ctx.dir = slash == std::string::npos ? std::string() : file.substr(0, slash + 1);

  JsonObjectReader root(doc, file, "");
  const auto mats = root.object_list("materials");
  if (mats.empty()) root.fail("materials", "empty list; allowed: at least one material");
  for (const auto& m : mats) {
    Material mat = read_material(m);
    if (ctx.materials.count(mat.name)) m.fail("name", "duplicate material name \"" + mat.name + "\"");
    ctx.materials[mat.name] = std::uint32_t(scene.materials.size());
    ctx.material_names += (ctx.material_names.empty() ? "\"" : ", \"") + mat.name + "\"";
    scene.materials.push_back(std::move(mat));
  }
  std::vector<Sphere> spheres;
  for (const auto& s : root.object_list("shapes")) read_shape(s, ctx, scene, spheres);
  scene.spheres = std::move(spheres);
  if (root.has("lights") && root.raw("lights").is_array() && root.raw("lights").size() > kMaxLights)
    root.fail("lights",
              std::to_string(root.raw("lights").size()) + " lights; allowed: at most " + std::to_string(kMaxLights));
  const auto lights = root.object_list("lights");
  if (lights.empty()) root.fail("lights", "empty list; allowed: at least one light");
  for (const auto& l : lights) scene.lights.push_back(read_light(l));
  scene.camera = read_camera(root.object("camera"));
  root.finish();
  return scene;
}

Scene load_scene(const std::string& path) { return scene_from_json(load_json_file(path), path); }

}  // namespace gisim
