#include "frontend/input/scenario.hpp"

#include "bounce.hpp"
#include "common/design_catalogue.hpp"
#include "common/slave_memory.hpp"
#include "common/worst_case_traffic.hpp"
#include "frontend/input/memory_estimate.hpp"
#include "frontend/input/paper_table_file.hpp"
#include "frontend/input/replication_keys.hpp"
#include "frontend/input/result_folder.hpp"
#include "frontend/input/scenario_keys.hpp"
#include "frontend/input/smpi_options.hpp"
#include "json_reader.hpp"
#include "kdtree.hpp"
#include "scene_loader.hpp"
#include "scene_motion.hpp"
#include "wire_format.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdio>
#include <filesystem>

namespace gisim {

std::string directory_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? "." : path.substr(0, slash);
}

std::string resolve_relative_to(const std::string& file, const std::string& relative) {
  return path_beside(file, relative);
}

namespace {

// cycle.sample_fraction, for traffic "sampled" only.
void read_sampled_traffic(const JsonObjectReader& cycle, CycleParameters& c) {
  if (c.traffic != "sampled") {
    if (cycle.has("sample_fraction")) cycle.fail("sample_fraction", "only for traffic \"sampled\"");
    return;
  }
  c.sample_fraction = read_number_key(cycle, "cycle.sample_fraction");
}

// What the sampled model (sim/rank/traffic/photon_sample.hpp) cannot stand in for: the photon map
// and its error (its map holds the sample's photons only), a memory limit (its ranks hold buffers of
// the sample), moving spheres (their reallocation is charged per sphere, at the costs it scales per
// photon) and the reply deadline (the straggler group's own messages are not scaled).
void check_sampled_scenario(const JsonObjectReader& root, const JsonObjectReader& cycle,
                            const std::string& scene_file) {
  for (const char* key : {"accuracy", "outputs"})
    if (root.has(key))
      root.fail(key, "only for cycle.traffic \"physical\": a sampled run's photon map holds only the sampled photons");
  if (root.has("memory_limit_per_rank_MiB"))
    root.fail(
        "memory_limit_per_rank_MiB",
        "only for cycle.traffic \"physical\": a sampled run's ranks hold buffers of the sample, not of the frame");
  if (!load_sphere_motions(scene_file).empty())
    root.fail("scene", scene_file +
                           " has moving spheres; cycle.traffic \"sampled\" does not model their "
                           "reallocation: use \"physical\"");
  if (cycle.has("replication") && cycle.object("replication").has("reply_deadline_s"))
    cycle.fail("replication",
               "reply_deadline_s is only for cycle.traffic \"physical\" (the sampled model does not "
               "scale the deadline's own messages)");
}

// The design the cycle keys select must run the traffic model they name (common/design_catalogue.hpp).
void check_design_runs_traffic(const JsonObjectReader& cycle, const CycleParameters& c) {
  const std::string variant = c.distribution == "master" ? c.variant : "";
  if (find_design(c.distribution, variant, c.traffic)) return;
  const std::string design = variant.empty() ? c.distribution : c.distribution + " (" + variant + ")";
  const char* key = cycle.has("variant") && !variant.empty() ? "variant"
                    : cycle.has("distribution")              ? "distribution"
                                                             : "traffic";
  cycle.fail(key, "design " + design + " does not run traffic \"" + c.traffic + "\" (it runs " +
                      traffic_models_of(c.distribution, variant) + "); traffic \"" + c.traffic +
                      "\" runs with: " + designs_running(c.traffic));
}

// A cycle key only some designs take (their facts' own_keys) is refused for the others, naming those.
void check_design_keys(const JsonObjectReader& cycle, const CycleParameters& c) {
  const std::string variant = c.distribution == "master" ? c.variant : "";
  const DesignFacts* selected = find_design(c.distribution, variant, c.traffic);
  for (const DesignFacts& owner : design_catalogue())
    for (const std::string& key : owner.own_keys) {
      if (!cycle.has(key) || (selected && design_takes_key(*selected, key))) continue;
      std::string takers;
      for (const DesignFacts& f : design_catalogue())
        if (design_takes_key(f, key))
          takers += (takers.empty() ? "" : " or ") + ("distribution \"" + f.distribution + "\"" +
                                                      (f.variant.empty() ? "" : " + variant \"" + f.variant + "\""));
      cycle.fail(key, "only for " + takers);
    }
}

// cycle.hierarchy.groups: in the key's range, and no more groups than the fewest slaves of the sweep
// (every group has a slave, its group master).
int read_hierarchy_groups(const JsonObjectReader& hierarchy, const std::vector<int>& machines) {
  const auto groups = int(read_integer_key(hierarchy, "cycle.hierarchy.groups"));
  hierarchy.finish();
  const int fewest = machines.empty() ? 1 : *std::min_element(machines.begin(), machines.end());
  if (groups > fewest)
    hierarchy.fail("groups", std::to_string(groups) + " groups, but the sweep has " + std::to_string(fewest) +
                                 " slaves; allowed: at most the fewest slaves in sweep.machines (" +
                                 std::to_string(fewest) + ")");
  return groups;
}

// Bounds on a sweep, so that validate stays fast and a run stays one a person can wait for.
constexpr std::int64_t kMaxSeriesEntries = 1024;
constexpr std::int64_t kMaxCells = 4096;

// A list of integers given either as [a, b, ...] or as {"from": a, "to": b, "step": s}, each in the
// range scenario_keys.cpp gives `path`. The entries are counted before any is made: {"from": 1,
// "to": 1e8} is refused at once, not expanded.
std::vector<std::int64_t> integer_series(const JsonObjectReader& parent, const std::string& path) {
  const ScenarioKey& spec = scenario_key(path);
  const std::string key = spec.name();
  const auto lo = std::int64_t(spec.lo), hi = std::int64_t(spec.hi);
  const std::string limit = "; allowed: at most " + std::to_string(kMaxSeriesEntries) + " entries";
  if (parent.has(key) && parent.raw(key).is_object()) {
    const auto range = parent.object(key);
    const std::int64_t from = range.integer("from", lo, hi);
    const std::int64_t to = range.integer("to", from, hi);
    const std::int64_t step = range.integer_or("step", 1, 1, hi);
    range.finish();
    const std::int64_t count = (to - from) / step + 1;
    if (count > kMaxSeriesEntries) parent.fail(key, "the range has " + std::to_string(count) + " entries" + limit);
    std::vector<std::int64_t> out;
    for (std::int64_t i = 0; i < count; ++i) out.push_back(from + i * step);
    return out;
  }
  if (parent.has(key) && parent.raw(key).is_array() && std::int64_t(parent.raw(key).size()) > kMaxSeriesEntries)
    parent.fail(key, "the list has " + std::to_string(parent.raw(key).size()) + " entries" + limit);
  const std::vector<std::int64_t> values = parent.integer_list(key, lo, hi);
  for (std::size_t i = 0; i < values.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (values[i] == values[j])  // a repeated value would run the same cells twice, in two table columns
        parent.fail(key, std::to_string(values[i]) + " is listed twice (entries " + std::to_string(j + 1) + " and " +
                             std::to_string(i + 1) + "); allowed: each value once");
  return values;
}

// The compared paper table must exist, parse, and lie on the sweep's grid, or the run would fail
// after the whole sweep: read it now.
void check_compare_table(const JsonObjectReader& compare, const std::string& key, const std::string& file,
                         const Scenario& s) {
  const PaperTable t = load_paper_table(file);
  for (int m : t.machines)
    if (std::find(s.machines.begin(), s.machines.end(), m) == s.machines.end())
      compare.fail(key, file + " has a column machines_" + std::to_string(m) +
                            " that sweep.machines does not run; allowed: columns within the sweep");
  for (std::int64_t n : t.photons)
    if (std::find(s.photons.begin(), s.photons.end(), n) == s.photons.end())
      compare.fail(key, file + " has a row for " + std::to_string(n) +
                            " photons that sweep.photons does not run; allowed: rows within the sweep");
}

Partition partition_among(const Scene& scene, int slaves) {
  PartitionOptions options;
  options.leaf_count = std::uint32_t(slaves);
  options.slave_count = options.leaf_count;
  return build_partition(scene, options);
}

// The run's master splits the scene into one k-d leaf per slave; a scene without enough usable
// primitives (zero-area triangles only, or no shapes) cannot be split, so refuse it now. Splitting
// is greedy, so the largest machine count succeeding means every smaller one does.
// The compact format decodes a photon's direction anywhere in its (theta, phi) bin: a spot light
// whose half-angle is below that bound is widened to the bins, not resolved.
void warn_narrow_lights(const Scene& scene, Scenario& s) {
  if (s.physical.wire_format != "compact") return;
  const double bound_deg = double(kPhotonDirectionMaxErrorRad) * 180.0 / M_PI;
  for (std::size_t i = 0; i < scene.lights.size(); ++i) {
    const Light& l = scene.lights[i];
    if (l.kind != LightKind::Spot) continue;
    const double half_deg = std::acos(std::min(1.0, double(l.cos_cutoff))) * 180.0 / M_PI;
    if (half_deg >= bound_deg) continue;
    char text[512];
    std::snprintf(text, sizeof text,
                  "%s: lights[%zu] is a spot light of half-angle %.3g degrees, narrower than cycle.wire_format "
                  "\"compact\" resolves: a photon's direction is decoded up to %.2f degrees off, so its beam "
                  "spreads by up to %.2f cm per metre of flight; use \"float\" for this light",
                  s.physical.scene_file.c_str(), i, half_deg, bound_deg, 100.0 * double(kPhotonSpreadPerLength));
    s.warnings.push_back(text);
  }
}

void check_partition(const Scene& scene, const Scenario& s, const JsonObjectReader& root) {
  const int most = *std::max_element(s.machines.begin(), s.machines.end());
  try {
    partition_among(scene, most);
  } catch (const std::runtime_error& e) {
    root.fail("scene", s.physical.scene_file + " cannot be split among " + std::to_string(most) +
                           " slaves (sweep.machines): " + e.what() +
                           "; allowed: a scene with enough primitives of non-zero size");
  }
}

// A partitioned design's master refuses, before sending anything, a slave whose share and buffers
// outgrow memory_limit_per_rank_MiB (partition_handout.cpp): find it now, on the same partition of
// every machine count, so that the refusal is bad input (exit 2), not a failed run.
void check_share_memory(const Scene& scene, const Scenario& s, const JsonObjectReader& root) {
  if (s.physical.memory_limit_bytes <= 0 || s.cycle.distribution == "image_space") return;
  const RunPlan plan = s.run_plan();
  const std::int64_t photons = *std::max_element(s.photons.begin(), s.photons.end());  // the need grows with them
  const std::size_t materials = flatten_materials(scene.materials).size();
  std::vector<int> counts = s.machines;
  std::sort(counts.begin(), counts.end());
  counts.erase(std::unique(counts.begin(), counts.end()), counts.end());
  for (int machines : counts) {
    const Partition partition = partition_among(scene, machines);
    for (int slave = 0; slave < machines; ++slave) {
      // The primitives extract_slave_scene gives the slave: triangles' ids come before spheres'.
      const std::vector<std::uint32_t> ids = partition.primitives_of_slave(std::uint32_t(slave));
      const auto triangles = std::size_t(
          std::count_if(ids.begin(), ids.end(), [&](std::uint32_t id) { return id < scene.triangles.size(); }));
      const std::string over =
          share_over_memory_limit(plan, slave + 1, triangles, ids.size() - triangles, materials, photons,
                                  group_master_role(plan, machines, slave + 1, partition));
      if (!over.empty())
        root.fail("memory_limit_per_rank_MiB",
                  "on " + std::to_string(machines) + " slaves (sweep.machines), " + over +
                      "; allowed: a limit the largest share fits, more slaves or fewer photons");
    }
  }
}

// Refuses, with the figures, a reference map that cannot fit this machine's memory: it is traced
// in the front end after the sweep, so without this the run would end in std::bad_alloc.
void check_reference_map_memory(const Scenario& s, const Scene& scene, const JsonObjectReader& root) {
  if (!s.accuracy || s.accuracy->reference != ReferenceKind::Map) return;
  const std::string problem =
      whole_scene_map_memory_problem(scene, std::uint64_t(s.accuracy->reference_photons), s.physical.seed,
                                     s.cycle.bounce_limit, kReferenceMapBytesPerHit);
  if (!problem.empty())
    root.object("accuracy").object("reference").fail("photons", problem + "; allowed: fewer photons");
}

// Refuses, with the figures, a sweep whose buffers alone exceed the memory limit per rank or this
// machine's memory (every rank runs on this machine, in one process under SMPI).
void check_memory(const Scenario& s, const Scene& scene, const JsonObjectReader& sweep) {
  const MemoryEstimate e = estimate_run_memory(s.run_plan(), scene.triangles.size(), scene.spheres.size());
  const std::string cell = " at " + std::to_string(e.machines) + " slaves x " + std::to_string(e.photons) + " photons";
  if (s.physical.memory_limit_bytes > 0 && e.slave_bound_bytes > s.physical.memory_limit_bytes)
    sweep.fail("photons", "each slave needs at least " + mib_text(e.slave_bound_bytes) + cell +
                              " (its photon and hit buffers), more than " + s.physical.memory_limit_source + " = " +
                              mib_text(s.physical.memory_limit_bytes) + " per rank");
  const double ram = physical_memory_bytes();
  if (ram > 0 && e.total_bytes() > ram)
    sweep.fail("photons", "the run needs at least " + mib_text(e.total_bytes()) + cell + " (master " +
                              mib_text(e.master_bytes) + ", each slave " + mib_text(e.slave_bytes) +
                              "), more than this machine's memory of " + mib_text(ram) +
                              "; allowed: fewer photons or machines");
}

// MPI counts a message's bytes in an int: a message over INT_MAX bytes fails the run (channel.cpp).
// Where the sweep alone fixes a message's size, refuse it now: the worst case's buffer (the first
// slave's share), and the master design's cell of one slave, which is sent every photon and returns
// room for all their hits. (Elsewhere the size follows from where the photons fall.)
void check_message_sizes(const Scenario& s, const JsonObjectReader& sweep) {
  const RunPlan plan = s.run_plan();
  for (const Cell& c : plan.cells) {
    double bytes = 0;
    if (s.cycle.traffic == "worst_case")
      bytes = double(photons_for_slave(c.photons, c.machines, 1)) *
              double(std::max(s.cycle.photon_bytes, s.cycle.hit_bytes));
    else if (s.cycle.distribution == "master" && c.machines == 1)
      bytes = std::max(double(c.photons) * double(photon_bytes(wire_format_of(plan))),
                       double(hits_capacity_bytes(plan, std::size_t(c.photons))));
    if (bytes > double(INT_MAX))
      sweep.fail("photons", std::to_string(c.photons) + " photons on " + std::to_string(c.machines) +
                                " slaves need a message of " + mib_text(bytes) + ", more than MPI's limit of " +
                                mib_text(double(INT_MAX)) +
                                " (INT_MAX bytes) per message; allowed: fewer photons or more slaves");
  }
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
  s.name = read_string_key(root, "name");
  if (s.name.empty() || s.name.size() > 64 ||
      s.name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_-") != std::string::npos)
    root.fail("name",
              "\"" + s.name.substr(0, 64) + "\" is not allowed; use 1 to 64 lower-case letters, digits, '_' and '-'");
  s.description = read_string_key(root, "description");

  const std::string platform_file = read_path_key(root, "platform");
  s.platform = load_platform_model(platform_file);

  const auto cycle = root.object("cycle");
  s.cycle.traffic = read_choice_key(cycle, "cycle.traffic");
  s.cycle.variant = read_choice_key(cycle, "cycle.variant");
  s.cycle.distribution = read_choice_key(cycle, "cycle.distribution");
  if (s.cycle.distribution != "master" && cycle.has("variant"))
    cycle.fail("variant", "only for distribution \"master\" (blocking or async master); \"" + s.cycle.distribution +
                              "\" has no master between the slaves");
  check_design_runs_traffic(cycle, s.cycle);
  check_design_keys(cycle, s.cycle);
  s.cycle.bounce_limit = int(read_integer_key(cycle, "cycle.bounce_limit"));
  s.cycle.frames = int(read_integer_key(cycle, "cycle.frames"));
  const bool physical = traffic_uses_scene(s.cycle.traffic);  // physical or sampled
  read_sampled_traffic(cycle, s.cycle);
  std::optional<JsonObjectReader> replication;  // checked against the sweep below
  std::optional<JsonObjectReader> hierarchy;    // likewise
  Scene scene;
  bool scene_read = false;
  if (physical) {
    for (const char* key : {"photon_bytes", "hit_bytes"})
      if (cycle.has(key)) cycle.fail(key, "only for traffic \"worst_case\"; physical traffic sizes follow wire_format");
    s.physical.wire_format = read_choice_key(cycle, "cycle.wire_format");
    s.physical.seed = std::uint32_t(read_integer_key(cycle, "cycle.seed"));
    if (cycle.has("gather_map")) s.physical.gather_map = read_boolean_key(cycle, "cycle.gather_map");
    if (cycle.has("peer_counts")) s.physical.peer_counts = read_choice_key(cycle, "cycle.peer_counts");
    replication = cycle.optional_object("replication");
    hierarchy = cycle.optional_object("hierarchy");
    if (const auto device = cycle.optional_object("device")) {
      s.physical.master_kernels = read_choice_key(*device, "cycle.device.master");
      s.physical.slave_kernels = read_choice_key(*device, "cycle.device.slave");
      device->finish();
    }
  } else {
    for (const char* key : {"wire_format", "seed", "device", "gather_map", "peer_counts", "replication", "hierarchy"})
      if (cycle.has(key)) cycle.fail(key, "only for traffic \"physical\"");
    s.cycle.photon_bytes = int(read_integer_key(cycle, "cycle.photon_bytes"));
    s.cycle.hit_bytes = int(read_integer_key(cycle, "cycle.hit_bytes"));
  }
  cycle.finish();
  if (physical) {
    s.physical.scene_file = std::filesystem::absolute(read_path_key(root, "scene")).lexically_normal();
    scene = load_scene(s.physical.scene_file);  // fails here, naming the scene file, before anything runs
    if (scene.lights.empty()) root.fail("scene", s.physical.scene_file + " has no light: nothing would be emitted");
    warn_narrow_lights(scene, s);
    scene_read = true;
    if (s.cycle.traffic == "sampled") check_sampled_scenario(root, cycle, s.physical.scene_file);
    s.accuracy = read_accuracy_spec(root, scene);
    s.outputs = read_output_spec(root, path);
    if (!s.outputs.irradiance_points_file.empty()) s.input_files.push_back(s.outputs.irradiance_points_file);
    const auto devices = root.object("devices");
    const std::string master_file = read_path_key(devices, "devices.master");
    const std::string slave_file = read_path_key(devices, "devices.slave");
    s.physical.master_device = kernels::load_device_model(master_file);
    s.physical.slave_device = kernels::load_device_model(slave_file);
    s.input_files.insert(s.input_files.end(), {s.physical.scene_file, master_file, slave_file});
    devices.finish();
    if (root.has("memory_limit_per_rank_MiB")) {
      s.physical.memory_limit_bytes = read_number_key(root, "memory_limit_per_rank_MiB") * 1024.0 * 1024.0;
      s.physical.memory_limit_source = path + ": memory_limit_per_rank_MiB";
      const double whole = held_geometry_bytes(scene.triangles.size(), scene.spheres.size(), scene.materials.size());
      if (s.cycle.distribution == "image_space" && whole > s.physical.memory_limit_bytes)
        root.fail("memory_limit_per_rank_MiB",
                  "is " + mib_text(s.physical.memory_limit_bytes) +
                      ", but cycle.distribution \"image_space\" gives every slave the whole scene (" +
                      std::to_string(scene.triangles.size()) + " triangles and " +
                      std::to_string(scene.spheres.size()) + " spheres with their BVH: " + mib_text(whole) +
                      "); raise the limit or use a partitioned design");
    }
  } else {
    for (const char* key : {"scene", "devices", "memory_limit_per_rank_MiB", "accuracy", "outputs"})
      if (root.has(key)) root.fail(key, "only for cycle.traffic \"physical\"");
  }

  const auto sweep = root.object("sweep");
  const int max_slaves = s.platform.max_slaves();
  for (std::int64_t m : integer_series(sweep, "sweep.machines")) {
    if (m > max_slaves)
      sweep.fail("machines", std::to_string(m) + " slave machines asked for, but platform " + platform_file +
                                 " holds at most " + std::to_string(max_slaves) + "; allowed [1, " +
                                 std::to_string(max_slaves) + "]");
    s.machines.push_back(int(m));
  }
  s.photons = integer_series(sweep, "sweep.photons");
  if (std::int64_t(s.machines.size()) * std::int64_t(s.photons.size()) > kMaxCells)
    sweep.fail("photons", std::to_string(s.machines.size()) + " machine counts x " + std::to_string(s.photons.size()) +
                              " photon counts make " + std::to_string(s.machines.size() * s.photons.size()) +
                              " cells; allowed: at most " + std::to_string(kMaxCells));
  sweep.finish();
  if (s.cycle.distribution == "replicated")
    s.physical.replication =
        read_replication_keys(cycle, replication, s.cycle.frames, s.machines, s.physical.scene_file);
  if (hierarchy) s.physical.hierarchy_groups = read_hierarchy_groups(*hierarchy, s.machines);
  if (scene_read) check_partition(scene, s, root);
  if (scene_read) check_reference_map_memory(s, scene, root);
  check_memory(s, scene, sweep);  // the lower bound first: it needs no partition
  check_message_sizes(s, sweep);
  if (scene_read) check_share_memory(scene, s, root);

  if (const auto compare = root.optional_object("compare")) {
    if (compare->has("table5_fps")) s.compare_table5 = read_path_key(*compare, "compare.table5_fps");
    if (compare->has("table6_ms")) s.compare_table6 = read_path_key(*compare, "compare.table6_ms");
    compare->finish();
    if (!s.compare_table5.empty()) check_compare_table(*compare, "table5_fps", s.compare_table5, s);
    if (!s.compare_table6.empty()) check_compare_table(*compare, "table6_ms", s.compare_table6, s);
  }
  if (const auto smpi = root.optional_object("smpi")) {
    for (const auto& item : root.raw("smpi").items()) {
      const nlohmann::json& v = smpi->raw(item.key());
      if (!v.is_string() && !v.is_number()) smpi->fail(item.key(), "expected a string or a number");
      const SmpiOption option{item.key(), v.is_string() ? v.get<std::string>() : v.dump()};
      check_smpi_option(option, path + ": " + smpi->path_of(item.key()) + ":");
      s.smpi.push_back(option);
    }
  }
  s.output_directory = root.has("output") ? resolve_relative_to(path, read_string_key(root, "output"))
                                          : "results/runs/" + s.name;  // under the current folder
  s.input_files.insert(s.input_files.end(), {path, platform_file, s.compare_table5, s.compare_table6});
  s.output_directory = check_result_folder(s.output_directory, s.input_files, path + ": output");
  root.finish();
  return s;
}

}  // namespace gisim
