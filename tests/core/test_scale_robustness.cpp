// Issue 14: a closed diffuse box of half-size >= 3e9 once reported every photon "escaped" (the
// normal cross(e1, e2) overflowed in length(), so each hit read as grazing and the photon passed
// through the wall). Closed scenes at every scale the loader accepts keep every photon inside.
#include <catch2/catch.hpp>

#include "bounce.hpp"
#include "scene_loader.hpp"

#include <cmath>
#include <fstream>
#include <string>

using namespace gisim;

namespace {

struct Tally {
  int escaped = 0, numerical = 0, with_hits = 0;
};

// 1000 photons from a point inside, on a spiral of directions, through the whole-scene reference.
Tally trace_closed(const Scene& s, Vec3 light) {
  WorkCounters c;
  const WholeScene w = build_whole_scene(s, c);
  const SceneView sv = w.scene_view(s);
  Tally t;
  for (int i = 0; i < 1000; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / 1000.0, phi = 2.399963 * i;
    Photon p;
    p.origin = light;
    p.direction = normalize(
        Vec3{float(std::sqrt(1 - z * z) * std::cos(phi)), float(z), float(std::sqrt(1 - z * z) * std::sin(phi))});
    p.power = Vec3{1.f, 1.f, 1.f};
    p.id = std::uint32_t(i);
    Hit hits[8];
    BounceParams bp;
    bp.max_bounces = 4;
    const BounceResult r = bounce_whole_scene(p, w.leaf_view(), sv, bp, hits, 8, c);
    t.escaped += r.outcome == BounceOutcome::Escaped;
    t.numerical += (p.flags & kPhotonFlagNumericalError) != 0;
    t.with_hits += r.hits_written > 0;
  }
  return t;
}

void check_every_photon_kept(const Scene& s) {
  const Tally t = trace_closed(s, s.lights[0].position);
  CHECK(t.escaped == 0);
  CHECK(t.numerical == 0);
  CHECK(t.with_hits == 1000);
}

Scene load_text(const std::string& name, const std::string& text) {
  const std::string path = std::string(GISIM_BINARY_DIR) + "/scale_test_" + name + ".json";
  std::ofstream(path) << text;
  return load_scene(path);
}

std::string num(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", x);
  return b;
}

const char* kMaterial = R"("materials": [{"name": "w", "type": "diffuse", "albedo": [0.5, 0.5, 0.5]}])";
const char* kCamera = R"("camera": {"position": [0, 0, 0.1], "look_at": [0, 0, 0], "vertical_fov_deg": 40})";

}  // namespace

TEST_CASE("closed diffuse boxes keep every photon at every accepted scale") {
  for (double h : {1e-3, 1.0, 1e3, 1e6, 1e9, 3e9, 1e10, 1e11, 1e12}) {
    INFO("half-size " << h);
    const Scene s =
        load_text("box", std::string("{") + kMaterial + R"(, "shapes": [{"type": "box", "material": "w", "min": [)" +
                             num(-h) + "," + num(-h) + "," + num(-h) + "], \"max\": [" + num(h) + "," + num(h) + "," +
                             num(h) + "]}], \"lights\": [{\"type\": \"point\", \"position\": [" + num(0.1 * h) + "," +
                             num(0.2 * h) + "," + num(0.05 * h) + "], \"power\": [1, 1, 1]}], " + kCamera + "}");
    check_every_photon_kept(s);
  }
}

TEST_CASE("a diffuse sphere enclosing the light keeps every photon at every accepted scale") {
  for (double r : {1e-3, 1.0, 1e6, 3e9, 1e11, 1e12}) {
    INFO("radius " << r);
    const Scene s =
        load_text("sphere", std::string("{") + kMaterial +
                                R"(, "shapes": [{"type": "sphere", "material": "w", "center": [0, 0, 0], "radius": )" +
                                num(r) + "}], \"lights\": [{\"type\": \"point\", \"position\": [" + num(0.3 * r) +
                                ",0,0], \"power\": [1, 1, 1]}], " + kCamera + "}");
    check_every_photon_kept(s);
  }
}

TEST_CASE("beyond the robust range the loader refuses the scene instead of losing photons") {
  const auto refused = [](const std::string& name, const std::string& shape) {
    try {
      load_text(name, std::string("{") + kMaterial + ", \"shapes\": [" + shape +
                          R"(], "lights": [{"type": "point", "position": [0,0,0], "power": [1,1,1]}], )" + kCamera +
                          "}");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  CHECK(refused("box_1e13", R"({"type": "box", "material": "w", "min": [-1e13,-1,-1], "max": [1,1,1]})")
            .find("shapes[0].min: value [-10000000000000.0,-1,-1] out of range; expected three numbers, each in "
                  "[-1e+12, 1e+12]") != std::string::npos);
  CHECK(refused("sphere_1e30", R"({"type": "sphere", "material": "w", "center": [0,0,0], "radius": 1e30})")
            .find("shapes[0].radius") != std::string::npos);
}
