// Scene loader: shipped scenes load with the documented content; every bad-file case fails with a
// message naming the file, the key path and what is allowed. Bad files are written into the build dir.
#include <catch2/catch.hpp>

#include "scene_loader.hpp"

#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

using namespace gisim;

namespace {

const std::string kScenes = std::string(GISIM_SOURCE_DIR) + "/scenarios/scenes/";
const std::string kTmp = std::string(GISIM_BINARY_DIR) + "/scene_loader_test_";

std::string write(const std::string& name, const std::string& text) {
  const std::string path = kTmp + name;
  std::ofstream(path) << text;
  return path;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// A valid minimal scene with one piece replaced.
std::string scene_with(const std::string& materials, const std::string& shapes, const std::string& lights = "",
                       const std::string& camera = "") {
  return R"({"materials": [)" + materials + R"(], "shapes": [)" + shapes + R"(], "lights": [)" +
         (lights.empty() ? R"({"type": "point", "position": [0, 1, 0], "power": [1, 1, 1]})" : lights) +
         R"(], "camera": )" +
         (camera.empty() ? R"({"position": [0, 0, -5], "look_at": [0, 0, 0], "vertical_fov_deg": 40})" : camera) + "}";
}
const std::string kWhite = R"({"name": "white", "type": "diffuse", "albedo": [0.5, 0.5, 0.5]})";
const std::string kTri =
    R"({"type": "mesh", "material": "white", "vertices": [[0,0,0],[1,0,0],[0,1,0]], "indices": [0,1,2]})";

std::string load_error(const std::string& name, const std::string& text) {
  const std::string path = write(name, text);
  return error_of([&] { load_scene(path); });
}

bool has(const std::string& haystack, const std::string& needle) { return haystack.find(needle) != std::string::npos; }

}  // namespace

TEST_CASE("Cornell box loads with the official geometry, light and camera") {
  const Scene s = load_scene(kScenes + "cornell_box.json");
  REQUIRE(s.materials.size() == 3);
  // 5 walls + 2 blocks of 5 faces, 2 triangles per quad.
  REQUIRE(s.triangles.size() == 2 * (5 + 5 + 5));
  REQUIRE(s.spheres.empty());
  REQUIRE(s.lights.size() == 1);
  const Light& l = s.lights[0];
  CHECK(l.kind == LightKind::Area);
  CHECK(l.position.y == Approx(548.8 - 1e-3));
  const float x0 = std::fmin(l.position.x, l.position.x + l.edge_v.x),
              x1 = std::fmax(l.position.x, l.position.x + l.edge_v.x);
  CHECK(x0 == 213.f);
  CHECK(x1 == 343.f);
  CHECK(l.position.z == 227.f);
  CHECK(l.position.z + l.edge_u.z == 332.f);
  CHECK(l.direction.y == Approx(-1.f));  // emits downwards
  CHECK(s.camera.position == Vec3(278, 273, -800));
  CHECK(s.camera.vertical_fov_deg == Approx(39.3077).epsilon(1e-4));  // 2 atan(0.0125 / 0.035)
  // Bounds of the official data: x in [0, 556], y in [0, 548.8], z in [0, 559.2].
  float hi_x = 0, hi_y = 0, hi_z = 0;
  for (const auto& t : s.triangles)
    for (Vec3 v : {t.v0, t.v1, t.v2}) {
      hi_x = std::fmax(hi_x, v.x);
      hi_y = std::fmax(hi_y, v.y);
      hi_z = std::fmax(hi_z, v.z);
    }
  CHECK(hi_x == 556.f);
  CHECK(hi_y == 548.8f);
  CHECK(hi_z == 559.2f);
  CHECK(s.materials[1].albedo.x == Approx(0.63f));
}

TEST_CASE("shipped mirror/glass scenes load") {
  const Scene a = load_scene(kScenes + "cornell_mirror_glass.json");
  CHECK(a.triangles.size() == 10);
  REQUIRE(a.spheres.size() == 2);
  CHECK(a.materials[a.spheres[0].material].kind == MaterialKind::Mirror);
  CHECK(a.materials[a.spheres[1].material].kind == MaterialKind::Glass);
  CHECK(a.materials[a.spheres[1].material].ior == 1.5f);
  const Scene b = load_scene(kScenes + "specular_spheres_room.json");
  CHECK(b.spheres.size() == 75);
  CHECK(b.triangles.size() == 12);
  CHECK(b.lights.size() == 3);
  CHECK(b.lights[2].kind == LightKind::Spot);
  CHECK(b.lights[2].cos_cutoff == Approx(std::cos(30.0 * M_PI / 180.0)));
}

TEST_CASE("conveniences, OBJ meshes and transforms") {
  std::ofstream(kTmp + "quad.obj") << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
  const std::string path = write(
      "ok.json",
      scene_with(
          kWhite, R"(
      {"type": "mesh", "material": "white", "file": "scene_loader_test_quad.obj",
       "transform": {"scale": 2, "translate": [10, 0, 0]}},
      {"type": "box", "material": "white", "min": [0, 0, 0], "max": [1, 2, 3]},
      {"type": "quad", "material": "white", "corner": [0, 0, 0], "edge_u": [1, 0, 0], "edge_v": [0, 0, 1]},
      {"type": "sphere", "material": "white", "center": [0, 0, 0], "radius": 0.5})",
          R"({"type": "spot", "position": [0, 1, 0], "direction": [0, -2, 0], "half_angle_deg": 60, "power": [1, 0, 0]},
      {"type": "area", "shape": "triangle", "corner": [0, 1, 0], "edge_u": [1, 0, 0], "edge_v": [0, 0, 1], "power": [1, 1, 1]})"));
  const Scene s = load_scene(path);
  REQUIRE(s.triangles.size() == 2 + 12 + 2);
  CHECK(s.triangles[0].v0 == Vec3(10, 0, 0));
  CHECK(s.triangles[0].v1 == Vec3(12, 0, 0));  // (tinyobjloader picks the diagonal of the quad)
  bool corner = false;
  for (int i = 0; i < 2; ++i)
    for (Vec3 v : {s.triangles[i].v0, s.triangles[i].v1, s.triangles[i].v2}) corner = corner || v == Vec3(12, 2, 0);
  CHECK(corner);
  CHECK(s.spheres.size() == 1);
  CHECK(s.lights[0].direction == Vec3(0, -1, 0));
  CHECK(s.lights[0].cos_cutoff == Approx(0.5));
  CHECK(s.lights[1].triangle_emitter);
  // Box triangles face outward.
  Vec3 c{0.5f, 1.f, 1.5f};
  for (std::size_t i = 2; i < 14; ++i) {
    const Triangle& t = s.triangles[i];
    const Vec3 n = cross(t.v1 - t.v0, t.v2 - t.v0);
    CHECK(dot(n, (t.v0 + t.v1 + t.v2) * (1.f / 3.f) - c) > 0.f);
  }
}

TEST_CASE("bad scene files fail with file, key path and what is allowed") {
  std::string e;
  e = load_error("malformed.json", R"({"materials": [)");
  CHECK(has(e, "scene_loader_test_malformed.json: malformed JSON"));

  e = load_error("unknown_key.json",
                 scene_with(R"({"name": "w", "type": "diffuse", "albedo": [0.5, 0.5, 0.5], "colour": 1})", ""));
  CHECK(has(e, "scene_loader_test_unknown_key.json: materials[0].colour: unknown key"));

  e = load_error(
      "unknown_top.json",
      R"({"materials": [{"name": "w", "type": "diffuse", "albedo": [0.5,0.5,0.5]}], "shapes": [], "lights": [{"type": "point", "position": [0,0,0], "power": [1,1,1]}], "camera": {"position": [0,0,-1], "look_at": [0,0,0], "vertical_fov_deg": 40}, "fog": true})");
  CHECK(has(e, "fog: unknown key"));

  e = load_error("wrong_type.json",
                 scene_with(kWhite, R"({"type": "sphere", "material": "white", "center": [0,0,0], "radius": "big"})"));
  CHECK(has(e, "shapes[0].radius: expected a number"));

  e = load_error("negative_albedo.json",
                 scene_with(R"({"name": "w", "type": "diffuse", "albedo": [0.5, -0.1, 0.5]})", ""));
  CHECK(has(e, "materials[0].albedo: negative albedo"));
  CHECK(has(e, "each channel in [0, 1]"));

  e = load_error("albedo_above_one.json",
                 scene_with(R"({"name": "w", "type": "diffuse", "albedo": [1.2, 0.5, 0.5]})", ""));
  CHECK(has(e, "materials[0].albedo: albedo [1.2,0.5,0.5] above 1"));

  e = load_error("ior_below_one.json", scene_with(R"({"name": "g", "type": "glass", "ior": 0.9})", ""));
  CHECK(has(e, "materials[0].ior: index of refraction 0.9 below 1; allowed: [1, 4]"));

  e = load_error("missing_obj.json",
                 scene_with(kWhite, R"({"type": "mesh", "material": "white", "file": "no_such.obj"})"));
  CHECK(has(e, "shapes[0].file: \""));
  CHECK(has(e, "cannot open file"));
  CHECK(has(e, "no_such.obj"));

  e = load_error(
      "index_range.json",
      scene_with(
          kWhite,
          R"({"type": "mesh", "material": "white", "vertices": [[0,0,0],[1,0,0],[0,1,0]], "indices": [0,1,3]})"));
  CHECK(has(e, "shapes[0].indices[2]: value 3 not allowed"));
  CHECK(has(e, "[0, 2]"));

  e = load_error(
      "index_count.json",
      scene_with(kWhite,
                 R"({"type": "mesh", "material": "white", "vertices": [[0,0,0],[1,0,0],[0,1,0]], "indices": [0,1]})"));
  CHECK(has(e, "shapes[0].indices: has 2 entries; allowed: a multiple of 3"));

  e = load_error(
      "nonfinite_vertex.json",
      scene_with(
          kWhite,
          R"({"type": "mesh", "material": "white", "vertices": [[0,0,0],[1e39,0,0],[0,1,0]], "indices": [0,1,2]})"));
  CHECK(has(e,
            "shapes[0].vertices[1]: [1e+39,0,0]: non-finite or huge vertex; allowed: finite coordinates with |value| "
            "<= 1e+12"));

  e = load_error(
      "overflow_vertex.json",
      scene_with(
          kWhite,
          R"({"type": "mesh", "material": "white", "vertices": [[0,0,0],[1e400,0,0],[0,1,0]], "indices": [0,1,2]})"));
  CHECK(
      has(e, "scene_loader_test_overflow_vertex.json: malformed JSON (number out of range; allowed: finite numbers)"));

  std::ofstream(kTmp + "huge.obj") << "v 0 0 0\nv 1e40 0 0\nv 0 1 0\nf 1 2 3\n";
  e = load_error("nonfinite_obj.json",
                 scene_with(kWhite, R"({"type": "mesh", "material": "white", "file": "scene_loader_test_huge.obj"})"));
  CHECK(has(e, "shapes[0].file:"));
  CHECK(has(e, "line 2: \"v 1e40 0 0\" is not a vertex of three finite numbers"));

  std::ofstream(kTmp + "nan.obj") << "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n";
  e = load_error("nan_obj.json",
                 scene_with(kWhite, R"({"type": "mesh", "material": "white", "file": "scene_loader_test_nan.obj"})"));
  CHECK(has(e, "scene_loader_test_nan.obj\" line 2: \"v nan 0 0\" is not a vertex of three finite numbers"));

  std::ofstream(kTmp + "bad_face.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n";
  e = load_error(
      "bad_face.json",
      scene_with(kWhite, R"({"type": "mesh", "material": "white", "file": "scene_loader_test_bad_face.obj"})"));
  CHECK(has(e, "shapes[0].file: \""));
  CHECK(has(e, "line 4: \"f 1 2 9\" has vertex index \"9\"; allowed: an integer in [1, 3]"));

  e = load_error("unknown_material.json",
                 scene_with(kWhite, R"({"type": "sphere", "material": "gold", "center": [0,0,0], "radius": 1})"));
  CHECK(has(e, "shapes[0].material: unknown material \"gold\"; defined: \"white\""));

  e = load_error("bad_type.json", scene_with(kWhite, R"({"type": "torus", "material": "white"})"));
  CHECK(has(e, "shapes[0].type: value \"torus\" is not allowed; allowed: \"mesh\", \"sphere\", \"quad\", \"box\""));

  e = load_error(
      "both_mesh.json",
      scene_with(
          kWhite,
          R"({"type": "mesh", "material": "white", "file": "x.obj", "vertices": [[0,0,0]], "indices": [0,0,0]})"));
  CHECK(has(e, "shapes[0].file: give either"));

  e = load_error(
      "flat_quad.json",
      scene_with(kWhite,
                 R"({"type": "quad", "material": "white", "corner": [0,0,0], "edge_u": [1,0,0], "edge_v": [2,0,0]})"));
  CHECK(has(e, "shapes[0].edge_v: parallel to edge_u"));

  e = load_error(
      "spot_angle.json",
      scene_with(
          kWhite, kTri,
          R"({"type": "spot", "position": [0,1,0], "direction": [0,-1,0], "half_angle_deg": 200, "power": [1,1,1]})"));
  CHECK(has(e, "lights[0].half_angle_deg: value 200 is out of range; allowed [0, 180]"));

  e = load_error("dark_light.json",
                 scene_with(kWhite, kTri, R"({"type": "point", "position": [0,1,0], "power": [0,0,0]})"));
  CHECK(has(e, "lights[0].power: all channels zero"));

  e = load_error("camera_missing_fov.json",
                 scene_with(kWhite, kTri, "", R"({"position": [0,0,-5], "look_at": [0,0,0]})"));
  CHECK(has(e, "camera.vertical_fov_deg: required key is missing"));

  e = load_error(
      "no_lights.json",
      R"({"materials": [{"name": "w", "type": "diffuse", "albedo": [0.5,0.5,0.5]}], "shapes": [], "lights": [], "camera": {"position": [0,0,-1], "look_at": [0,0,0], "vertical_fov_deg": 40}})");
  CHECK(has(e, "lights: empty list"));

  e = load_error("dup_material.json", scene_with(kWhite + "," + kWhite, ""));
  CHECK(has(e, "materials[1].name: duplicate material name \"white\""));

  CHECK(has(error_of([] { load_scene(kTmp + "does_not_exist.json"); }), "cannot open file"));
}

TEST_CASE("OBJ faces that tinyobjloader would take silently are refused with the line") {
  const std::string head = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  const std::string mesh = R"({"type": "mesh", "material": "white", "file": "scene_loader_test_face.obj"})";
  const auto face_error = [&](const std::string& obj) {
    std::ofstream(kTmp + "face.obj", std::ios::binary) << obj;
    return load_error("face.json", scene_with(kWhite, mesh));
  };
  // Each of these was read as something else: a quad, "f 1 2 3", index -2147483643, a dropped face.
  CHECK(has(face_error(head + "f 1 2 3 99999999999999999999\n"), "vertex index \"99999999999999999999\""));
  CHECK(has(face_error(head + "f 1.5 2 3\n"), "line 4: \"f 1.5 2 3\" has vertex index \"1.5\""));
  CHECK(has(face_error(head + "f 2147483648 2 3\n"), "vertex index \"2147483648\"; allowed: an integer in [1, 3]"));
  CHECK(has(face_error(head + "f 1 2 0\n"), "vertex index \"0\""));
  CHECK(has(face_error(head + "f 1 2 -4\n"), "or in [-3, -1] (relative)"));
  CHECK(has(face_error(head + "f 1 2\n"), "fewer than 3 corners"));
  CHECK(has(face_error(head + "f 1/x 2 3\n"), "which is not v, v/vt, v//vn or v/vt/vn"));
  // CR-only line ends: the finite check sees every line, as tinyobjloader does.
  CHECK(has(face_error("v 0 0 0\rv nan nan nan\rv 0 1 0\rf 1 2 3\r"), "line 2: \"v nan nan nan\" is not a vertex"));
  // Valid forms still load: relative indices, v/vt/vn corners, CRLF, a quad triangulated.
  std::ofstream(kTmp + "face.obj", std::ios::binary)
      << "v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nv 1 1 0\r\nvn 0 0 1\r\nf -4//1 -3//1 -1//1 -2//1\r\n";
  const std::string path = write("face.json", scene_with(kWhite, mesh));
  const Scene s = load_scene(path);
  CHECK(s.triangles.size() == 2);
}

TEST_CASE("a vertex of exactly 1e12, the documented limit, is accepted inline and in OBJ") {
  CHECK_NOTHROW(load_scene(write(
      "limit.json",
      scene_with(
          kWhite,
          R"({"type": "mesh", "material": "white", "vertices": [[0,0,0],[1e12,0,0],[0,-1e12,0]], "indices": [0,1,2]})"))));
  std::ofstream(kTmp + "limit.obj") << "v 0 0 0\nv 1e12 0 0\nv 0 -1e12 0\nf 1 2 3\n";
  CHECK_NOTHROW(load_scene(
      write("limit_obj.json",
            scene_with(kWhite, R"({"type": "mesh", "material": "white", "file": "scene_loader_test_limit.obj"})"))));
  CHECK(has(
      load_error(
          "above_limit.json",
          scene_with(
              kWhite,
              R"({"type": "mesh", "material": "white", "vertices": [[0,0,0],[1.0001e12,0,0],[0,1,0]], "indices": [0,1,2]})")),
      "shapes[0].vertices[1]: [1000100000000.0,0,0]: non-finite or huge vertex"));
}

TEST_CASE("a light too weak for float photons, too many lights or triangles are refused") {
  CHECK(has(load_error("tiny_light.json",
                       scene_with(kWhite, kTri, R"({"type": "point", "position": [0,1,0], "power": [1e-45, 0, 0]})")),
            "lights[0].power: channel 1e-45 W is tiny; allowed: each channel 0 or in [1e-06, 1e+12] W"));
  CHECK_NOTHROW(
      load_scene(write("weak_light.json",
                       scene_with(kWhite, kTri, R"({"type": "point", "position": [0,1,0], "power": [1e-6, 0, 0]})"))));
  std::string many;
  for (int i = 0; i < 65537; ++i)
    many += std::string(i ? "," : "") + R"({"type": "point", "position": [0,1,0], "power": [1,1,1]})";
  CHECK(has(load_error("many_lights.json", scene_with(kWhite, kTri, many)),
            "lights: 65537 lights; allowed: at most 65536"));
  CHECK(has(
      load_error(
          "huge_sphere_mesh.json",
          scene_with(
              kWhite,
              R"({"type": "sphere_mesh", "material": "white", "center": [0,0,0], "radius": 1, "rings": 4096, "segments": 4096})")),
      "shapes[0].rings: rings x segments make 33546240 triangles"));
}

TEST_CASE("an OBJ path that is a directory or a FIFO is refused naming scene file and key") {
  std::filesystem::create_directories(kTmp + "obj_dir");
  const std::string e =
      load_error("obj_dir.json",
                 scene_with(kWhite, R"({"type": "mesh", "material": "white", "file": "scene_loader_test_obj_dir"})"));
  CHECK(has(e, "scene_loader_test_obj_dir.json: shapes[0].file: \""));
  CHECK(has(e, "is a directory"));
  std::filesystem::remove(kTmp + "obj_fifo");
  REQUIRE(mkfifo((kTmp + "obj_fifo").c_str(), 0600) == 0);
  CHECK(has(
      load_error("obj_fifo.json",
                 scene_with(kWhite, R"({"type": "mesh", "material": "white", "file": "scene_loader_test_obj_fifo"})")),
      "is a FIFO"));
  std::filesystem::remove(kTmp + "obj_fifo");
}
