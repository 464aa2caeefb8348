#include "sim_test_support.hpp"

#include "common/photon_map_file.hpp"

#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <tuple>

namespace gisim::test {

std::string scratch_directory(const std::string& name) {
  const std::string dir = std::string(GISIM_BINARY_DIR) + "/test_scratch/" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

PlatformModel vm_platform(double bridge_bandwidth, double bridge_latency, int max_vms) {
  PlatformModel m;
  m.file = "(test platform)";
  m.kind = "vm_host";
  auto set = [&](const char* name, double v) { m.parameters[name] = PlatformParameter{v, "", "test"}; };
  set("physical_cores", 16);
  set("core_speed", 1.0);
  set("max_vms", max_vms);
  set("bridge_bandwidth", bridge_bandwidth);
  set("bridge_latency", bridge_latency);
  set("eager_threshold", 65536);
  set("master_message_overhead", 0.0);
  set("slave_message_overhead", 0.0);
  set("master_element_cost", 0.0);
  set("slave_element_cost", 0.0);
  return m;
}

CommandResult run_command(const std::string& command) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) throw std::runtime_error("cannot run " + command);
  std::string output;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, pipe)) output += buf;
  const int status = pclose(pipe);
  return CommandResult{WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

std::string gisim_binary() { return std::string(GISIM_BINARY_DIR) + "/sim/gisim"; }
std::string source_path(const std::string& relative) { return std::string(GISIM_SOURCE_DIR) + "/" + relative; }

void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::map<std::string, std::string>> csv_table(const std::string& text) {
  std::vector<std::map<std::string, std::string>> rows;
  std::istringstream in(text);
  std::string line;
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::istringstream l(line);
    std::string f;
    while (std::getline(l, f, ',')) fields.push_back(f);
    if (header.empty()) {
      header = fields;
      continue;
    }
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < fields.size() && i < header.size(); ++i) row[header[i]] = fields[i];
    rows.push_back(row);
  }
  return rows;
}

std::string worst_case_scenario(const std::string& name, const std::string& platform, const std::string& machines,
                                const std::string& photons, int frames, int bounce_limit, const std::string& output,
                                const std::string& extra) {
  return "{\"name\": \"" + name + "\", \"platform\": \"" + platform +
         "\", \"cycle\": {\"traffic\": \"worst_case\", \"bounce_limit\": " + std::to_string(bounce_limit) +
         ", \"frames\": " + std::to_string(frames) + "}, \"sweep\": {\"machines\": " + machines +
         ", \"photons\": " + photons + "}, \"output\": \"" + output + "\"" + extra + "}";
}

std::map<std::string, std::string> beowulf_worst_case_cell(const std::string& name, const std::string& key,
                                                           const std::string& block_json, int slaves) {
  const std::string dir = scratch_directory(name);
  nlohmann::json p = nlohmann::json::parse(read_file(source_path("platforms/gigabit_beowulf.json")));
  if (!block_json.empty()) p[key] = nlohmann::json::parse(block_json);
  write_file(dir + "/p.json", p.dump());
  write_file(dir + "/s.json", worst_case_scenario(name, dir + "/p.json", "[" + std::to_string(slaves) + "]", "[1000]",
                                                  2, 3, dir + "/out"));
  const CommandResult r = run_command(gisim_binary() + " run " + dir + "/s.json");
  if (r.exit_code != 0) throw std::runtime_error("gisim run " + dir + "/s.json failed:\n" + r.output);
  const auto cells = csv_table(read_file(dir + "/out/cells.csv"));
  if (cells.size() != 1) throw std::runtime_error(dir + "/out/cells.csv: expected one cell");
  return cells[0];
}

Scenario physical_scenario(const std::string& name, const std::string& scene, const std::string& extra_cycle,
                           const std::string& platform) {
  const std::string dir = scratch_directory(name);
  const std::string file = dir + "/scenario.json";
  write_file(file, R"({"name": ")" + name + R"(", "platform": ")" + source_path(platform) + R"(", "scene": ")" +
                       (scene.rfind('/', 0) == 0 ? scene : source_path("scenarios/" + scene)) +
                       R"(", "devices": {"master": ")" + source_path("platforms/devices/cpu_core.json") +
                       R"(", "slave": ")" + source_path("platforms/devices/gtx680.json") +
                       R"("}, "cycle": {"traffic": "physical", "bounce_limit": 4, "frames": 2)" + extra_cycle +
                       R"(}, "sweep": {"machines": [1], "photons": [1000]}})");
  return load_scenario(file);
}

std::string write_sphere_mesh_scene(const std::string& dir, int rings, int segments) {
  const std::string file = dir + "/sphere.json";
  write_file(file, R"({"materials": [{"name": "w", "type": "diffuse", "albedo": [0.5, 0.5, 0.5]}],
  "shapes": [{"type": "sphere_mesh", "material": "w", "center": [0, 0, 0], "radius": 1, "rings": )" +
                       std::to_string(rings) + R"(, "segments": )" + std::to_string(segments) + R"(}],
  "lights": [{"type": "point", "position": [0, 3, 0], "power": [1, 1, 1]}],
  "camera": {"position": [0, 0, -5], "look_at": [0, 0, 0], "vertical_fov_deg": 40}})");
  return file;
}

std::vector<Hit> sorted_photon_map(const std::string& file) {
  std::vector<Hit> hits = read_photon_map(file);
  std::stable_sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) {
    return std::tie(a.photon_id, a.bounce) < std::tie(b.photon_id, b.bounce);
  });
  return hits;
}

bool same_hits(const std::vector<Hit>& a, const std::vector<Hit>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::memcmp(&a[i].position, &b[i].position, sizeof(Vec3)) != 0 ||
        std::memcmp(&a[i].power, &b[i].power, sizeof(Vec3)) != 0 ||
        std::memcmp(&a[i].incoming, &b[i].incoming, sizeof(Vec3)) != 0 || a[i].photon_id != b[i].photon_id ||
        a[i].bounce != b[i].bounce)
      return false;
  return true;
}

}  // namespace gisim::test
