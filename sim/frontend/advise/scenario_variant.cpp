#include "frontend/advise/scenario_variant.hpp"

#include "frontend/input/scenario.hpp"
#include "json_reader.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

namespace gisim {

namespace {

std::string absolute_beside(const std::string& file, const std::string& relative) {
  return std::filesystem::absolute(resolve_relative_to(file, relative)).lexically_normal().string();
}

}  // namespace

BaseScenario read_base_scenario(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot read the scenario");
  BaseScenario b;
  b.file = path;
  try {
    b.doc = nlohmann::ordered_json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(path + ": not JSON (" + e.what() + ")");
  }
  if (!b.doc.is_object()) throw InputError(path + ": a scenario is a JSON object");
  const auto& cycle = b.doc.value("cycle", nlohmann::ordered_json::object());
  const std::string traffic = cycle.value("traffic", std::string("worst_case"));
  if (traffic != "physical" && traffic != "sampled")
    throw InputError(path + ": cycle.traffic: \"" + traffic +
                     "\"; gisim advise needs a scene: allowed \"physical\" or \"sampled\"");
  if (!b.doc.contains("scene") || !b.doc["scene"].is_string())
    throw InputError(path + ": scene: gisim advise needs the scenario's scene file");
  b.name = b.doc.value("name", std::filesystem::path(path).stem().string());
  b.scene_file = absolute_beside(path, b.doc["scene"].get<std::string>());
  b.doc["scene"] = b.scene_file;
  if (b.doc.contains("platform") && b.doc["platform"].is_string())
    b.doc["platform"] = absolute_beside(path, b.doc["platform"].get<std::string>());
  if (b.doc.contains("devices") && b.doc["devices"].is_object())
    for (auto& [role, file] : b.doc["devices"].items())
      if (file.is_string()) file = absolute_beside(path, file.get<std::string>());
  b.bounce_limit = cycle.value("bounce_limit", 5);
  return b;
}

nlohmann::ordered_json scenario_variant(const BaseScenario& base, const Variant& v) {
  nlohmann::ordered_json s = nlohmann::ordered_json::object();
  // A scenario's name is at most 64 characters: the user's, shortened, then what the variant is.
  constexpr std::size_t kMaxName = 64;
  const std::string base_part = base.name.substr(0, kMaxName - std::min(kMaxName - 1, v.name.size() + 1));
  s["name"] = (base_part + "_" + v.name).substr(0, kMaxName);
  s["description"] = v.description;
  s["platform"] = v.platform_file;
  s["scene"] = base.scene_file;
  if (base.doc.contains("devices")) s["devices"] = base.doc["devices"];
  nlohmann::ordered_json cycle = base.doc.value("cycle", nlohmann::ordered_json::object());
  for (const char* key : {"distribution", "variant", "sample_fraction", "gather_map"}) cycle.erase(key);
  // The user's keys of other designs do not apply to this one.
  for (auto it = cycle.begin(); it != cycle.end();)
    if (is_design_key(it.key()) && !design_takes_key(*v.design, it.key())) it = cycle.erase(it);
    else ++it;
  cycle["traffic"] = v.traffic;
  cycle["distribution"] = v.design->distribution;
  if (!v.design->variant.empty()) cycle["variant"] = v.design->variant;
  cycle["wire_format"] = v.wire_format;
  if (v.traffic == "sampled") cycle["sample_fraction"] = v.sample_fraction;
  if (v.gather_map && design_takes_key(*v.design, "gather_map")) cycle["gather_map"] = true;
  s["cycle"] = cycle;
  s["sweep"] = {{"machines", nlohmann::ordered_json::array({v.slaves})},
                {"photons", nlohmann::ordered_json::array({v.photons})}};
  if (v.traffic == "physical") {
    if (v.memory_limit_MiB > 0) s["memory_limit_per_rank_MiB"] = v.memory_limit_MiB;
    else if (base.doc.contains("memory_limit_per_rank_MiB"))
      s["memory_limit_per_rank_MiB"] = base.doc["memory_limit_per_rank_MiB"];
    if (v.accuracy) s["accuracy"] = *v.accuracy;
  }
  if (base.doc.contains("smpi")) s["smpi"] = base.doc["smpi"];
  s["output"] = v.output;
  return s;
}

nlohmann::json accuracy_object(const BaseScenario& base, const Scene& scene, std::int64_t reference_photons,
                               const nlohmann::json& density) {
  nlohmann::json a;
  if (base.doc.contains("accuracy") && base.doc["accuracy"].is_object()) {
    a = nlohmann::json::parse(base.doc["accuracy"].dump());
    a["density"] = density;
    return a;
  }
  constexpr float kInf = std::numeric_limits<float>::infinity();
  Vec3 lo{kInf, kInf, kInf}, hi{-kInf, -kInf, -kInf};
  auto grow = [&](const Vec3& p, float r) {
    for (int i = 0; i < 3; ++i) {
      lo[i] = std::min(lo[i], p[i] - r);
      hi[i] = std::max(hi[i], p[i] + r);
    }
  };
  for (const auto& t : scene.triangles)
    for (const Vec3& p : {t.v0, t.v1, t.v2}) grow(p, 0);
  for (const auto& sp : scene.spheres) grow(sp.center, sp.radius);
  const Vec3 view = scene.camera.look_at - scene.camera.position;
  int axis = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(view[i]) > std::abs(view[axis])) axis = i;
  const bool far_high = view[axis] >= 0;
  const int u = (axis + 1) % 3, w = (axis + 2) % 3;
  std::vector<double> corner(3), edge_u(3, 0.0), edge_v(3, 0.0), normal(3, 0.0);
  corner[axis] = far_high ? hi[axis] : lo[axis];
  corner[u] = lo[u] + 0.1 * (hi[u] - lo[u]);
  corner[w] = lo[w] + 0.1 * (hi[w] - lo[w]);
  edge_u[u] = 0.8 * (hi[u] - lo[u]);
  edge_v[w] = 0.8 * (hi[w] - lo[w]);
  normal[axis] = far_high ? -1.0 : 1.0;
  for (auto* v : {&corner, &edge_u, &edge_v})  // as a person would write them: to a thousandth of a unit
    for (double& x : *v) x = std::round(x * 1000) / 1000;
  a["reference"] = {{"photons", reference_photons}};
  a["points"] = {{"corner", corner}, {"edge_u", edge_u}, {"edge_v", edge_v}, {"count", {6, 6}}, {"normal", normal}};
  a["density"] = density;
  return a;
}

}  // namespace gisim
