#include "scene_motion.hpp"

namespace gisim {

Vec3 read_shape_motion(const JsonObjectReader& shape, const std::string& type) {
  const auto motion = shape.optional_object("motion");
  if (!motion) return Vec3{0.f, 0.f, 0.f};
  if (type != "sphere") shape.fail("motion", "on a \"" + type + "\" shape; allowed: only \"sphere\" shapes move");
  const std::vector<double> v = motion->triple("velocity", -kMaxVelocity, kMaxVelocity);
  motion->finish();
  return Vec3{float(v[0]), float(v[1]), float(v[2])};
}

std::vector<SphereMotion> load_sphere_motions(const std::string& scene_file) {
  const nlohmann::json doc = load_json_file(scene_file);
  JsonObjectReader root(doc, scene_file, "");
  std::vector<SphereMotion> motions;
  std::uint32_t sphere = 0;
  for (const auto& shape : root.object_list("shapes")) {
    const std::string type = shape.string("type");
    const Vec3 v = read_shape_motion(shape, type);
    if (type != "sphere") continue;
    if (v.x != 0.f || v.y != 0.f || v.z != 0.f) motions.push_back(SphereMotion{sphere, v});
    ++sphere;
  }
  return motions;
}

}  // namespace gisim
