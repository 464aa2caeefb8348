#include "scenario.hpp"

#include "json_reader.hpp"
#include "result_folder.hpp"
#include "scene_loader.hpp"
#include "slave_memory.hpp"

#include <filesystem>

namespace gisim {

std::string directory_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? "." : path.substr(0, slash);
}

std::string resolve_relative_to(const std::string& file, const std::string& relative) {
  if (!relative.empty() && relative[0] == '/') return relative;
  // "scenarios/../platforms/x.json" reads better as "platforms/x.json" in every message.
  return std::filesystem::path(directory_of(file) + "/" + relative).lexically_normal().string();
}

namespace {

// A list of integers given either as [a, b, ...] or as {"from": a, "to": b, "step": s}.
std::vector<std::int64_t> integer_series(const JsonObjectReader& parent, const std::string& key, std::int64_t lo,
                                         std::int64_t hi) {
  if (parent.has(key) && parent.raw(key).is_object()) {
    const auto range = parent.object(key);
    const std::int64_t from = range.integer("from", lo, hi);
    const std::int64_t to = range.integer("to", from, hi);
    const std::int64_t step = range.integer_or("step", 1, 1, hi);
    range.finish();
    std::vector<std::int64_t> out;
    for (std::int64_t v = from; v <= to; v += step) out.push_back(v);
    return out;
  }
  return parent.integer_list(key, lo, hi);
}

}  // namespace

RunPlan Scenario::run_plan() const {
  RunPlan plan;
  plan.cycle = cycle;
  plan.costs = platform.host_costs();
  plan.physical = physical;
  for (int m : machines)
    for (std::int64_t n : photons) plan.cells.push_back(Cell{m, n});
  return plan;
}

Scenario load_scenario(const std::string& path) {
  const nlohmann::json doc = load_json_file(path);
  JsonObjectReader root(doc, path, "");
  Scenario s;
  s.file = path;
  s.name = root.string("name");
  if (s.name.empty() || s.name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_-") != std::string::npos)
    root.fail("name", "\"" + s.name + "\" is not allowed; use lower-case letters, digits, '_' and '-'");
  s.description = root.string_or("description", "");

  const std::string platform_file = resolve_relative_to(path, root.string("platform"));
  s.platform = load_platform_model(platform_file);

  const auto cycle = root.object("cycle");
  s.cycle.traffic = cycle.choice_or("traffic", "worst_case", {"worst_case", "physical"});
  s.cycle.variant = cycle.choice_or("variant", "blocking", {"blocking", "async"});
  s.cycle.distribution = cycle.choice_or("distribution", "master", kDistributions);
  if (s.cycle.distribution != "master" && cycle.has("variant"))
    cycle.fail("variant", "only for distribution \"master\" (blocking or async master); \"" + s.cycle.distribution +
                              "\" has no master between the slaves");  s.cycle.bounce_limit = int(cycle.integer("bounce_limit", 1, 64));
  s.cycle.frames = int(cycle.integer_or("frames", 10, 1, 100000));
  const bool physical = s.cycle.traffic == "physical";
  if (physical) {
    for (const char* key : {"photon_bytes", "hit_bytes"})
      if (cycle.has(key)) cycle.fail(key, "only for traffic \"worst_case\"; physical traffic sizes follow wire_format");
    s.physical.wire_format = cycle.choice_or("wire_format", "float", {"float", "compact"});
    s.physical.seed = std::uint32_t(cycle.integer_or("seed", 1, 0, 0xffffffffLL));
    if (cycle.has("gather_map")) {
      if (s.cycle.distribution != "peer_to_peer")
        cycle.fail("gather_map", "only for distribution \"peer_to_peer\" (the other designs bring every hit to the master)");
      s.physical.gather_map = cycle.boolean_or("gather_map", false);
    }
    if (const auto device = cycle.optional_object("device")) {
      s.physical.master_kernels = device->choice_or("master", "auto", {"cpu", "cuda", "auto"});
      s.physical.slave_kernels = device->choice_or("slave", "auto", {"cpu", "cuda", "auto"});
      device->finish();
    }
  } else {
    for (const char* key : {"wire_format", "seed", "device", "gather_map"})
      if (cycle.has(key)) cycle.fail(key, "only for traffic \"physical\"");
    if (s.cycle.variant != "blocking") cycle.fail("variant", "the worst-case traffic runs \"blocking\" only");
    if (s.cycle.distribution != "master")
      cycle.fail("distribution", "the worst-case traffic runs the paper's \"master\" design only");
    s.cycle.photon_bytes = int(cycle.integer_or("photon_bytes", 36, 1, 4096));
    s.cycle.hit_bytes = int(cycle.integer_or("hit_bytes", 36, 1, 4096));
  }
  cycle.finish();
  if (physical) {
    s.physical.scene_file = std::filesystem::absolute(resolve_relative_to(path, root.string("scene"))).lexically_normal();
    const Scene scene = load_scene(s.physical.scene_file);  // fails here, naming the scene file, before anything runs
    if (scene.lights.empty()) root.fail("scene", s.physical.scene_file + " has no light: nothing would be emitted");
    const auto devices = root.object("devices");
    const std::string master_file = resolve_relative_to(path, devices.string("master"));
    const std::string slave_file = resolve_relative_to(path, devices.string("slave"));
    s.physical.master_device = kernels::load_device_model(master_file);
    s.physical.slave_device = kernels::load_device_model(slave_file);
    s.input_files.insert(s.input_files.end(), {s.physical.scene_file, master_file, slave_file});
    devices.finish();
    if (root.has("memory_limit_per_rank_MiB")) {
      s.physical.memory_limit_bytes = root.number("memory_limit_per_rank_MiB", 1, 1e9) * 1024.0 * 1024.0;
      s.physical.memory_limit_source = path + ": memory_limit_per_rank_MiB";
      const double whole = held_geometry_bytes(scene.triangles.size(), scene.spheres.size(), scene.materials.size());
      if (s.cycle.distribution == "image_space" && whole > s.physical.memory_limit_bytes)
        root.fail("memory_limit_per_rank_MiB",
                  "is " + mib_text(s.physical.memory_limit_bytes) + ", but cycle.distribution \"image_space\" gives every slave the whole scene (" +
                      std::to_string(scene.triangles.size()) + " triangles and " + std::to_string(scene.spheres.size()) +
                      " spheres with their BVH: " + mib_text(whole) + "); raise the limit or use a partitioned design");
    }
  } else {
    for (const char* key : {"scene", "devices", "memory_limit_per_rank_MiB"})
      if (root.has(key)) root.fail(key, "only for cycle.traffic \"physical\"");
  }

  const auto sweep = root.object("sweep");
  const int max_slaves = s.platform.max_slaves();
  for (std::int64_t m : integer_series(sweep, "machines", 1, 1 << 20)) {
    if (m > max_slaves)
      sweep.fail("machines", std::to_string(m) + " slave machines asked for, but platform " + platform_file +
                                 " holds at most " + std::to_string(max_slaves) + "; allowed [1, " +
                                 std::to_string(max_slaves) + "]");
    s.machines.push_back(int(m));
  }
  s.photons = integer_series(sweep, "photons", 1, std::int64_t(1) << 31);
  sweep.finish();

  if (const auto compare = root.optional_object("compare")) {
    if (compare->has("table5_fps")) s.compare_table5 = resolve_relative_to(path, compare->string("table5_fps"));
    if (compare->has("table6_ms")) s.compare_table6 = resolve_relative_to(path, compare->string("table6_ms"));
    compare->finish();
  }
  s.output_directory = root.has("output") ? resolve_relative_to(path, root.string("output"))
                                          : resolve_relative_to(path, "../results/runs/" + s.name);
  s.input_files.insert(s.input_files.end(), {path, platform_file, s.compare_table5, s.compare_table6});
  check_result_folder(s.output_directory, s.input_files, path + ": output");
  root.finish();
  return s;
}

}  // namespace gisim
