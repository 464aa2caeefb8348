#include "frontend/launch/sweep_shard.hpp"

#include "frontend/input/result_folder.hpp"
#include "frontend/launch/grouped_launch.hpp"
#include "json_reader.hpp"

#include <algorithm>
#include <fstream>
#include <map>

namespace gisim {

namespace {

const char* backend_name(Backend b) { return b == Backend::Smpi ? "smpi" : "mpich"; }

}  // namespace

ShardSpec parse_shard(const std::string& text, const std::string& where) {
  ShardSpec s;
  char rest = 0;
  if (std::sscanf(text.c_str(), "%d/%d%c", &s.index, &s.count, &rest) != 2 || s.count < 1 || s.count > 100000 ||
      s.index < 1 || s.index > s.count)
    throw InputError(where + " \"" + text + "\": expected I/N with 1 <= I <= N <= 100000, e.g. 2/8");
  return s;
}

std::vector<std::size_t> shard_cells(std::size_t cells, const ShardSpec& spec) {
  std::vector<std::size_t> out;
  for (std::size_t k = std::size_t(spec.index - 1); k < cells; k += std::size_t(spec.count)) out.push_back(k);
  return out;
}

LaunchResult run_shard(const Scenario& scenario, const ShardSpec& spec, Backend backend,
                       const std::string& scratch_directory, const ProgressCallback& progress,
                       const LaunchOptions& options) {
  const RunPlan whole = scenario.run_plan();
  const auto cells = shard_cells(whole.cells.size(), spec);
  if (cells.empty()) return {};  // more shards than cells: this one has nothing to run
  RunPlan plan = whole;
  plan.cells.clear();
  for (std::size_t k : cells) plan.cells.push_back(whole.cells[k]);
  LaunchOptions launch_options = options;
  launch_options.smpi = merge_smpi_options(scenario.smpi, options.smpi);
  return launch_per_slave_count(plan, cells, scenario.platform, scratch_directory, backend, progress, launch_options);
}

void write_shard_folder(const Scenario& scenario, const ShardSpec& spec, Backend backend, const LaunchResult& launch,
                        const std::string& directory) {
  const std::string partial = directory + ".partial";
  make_gisim_folder(partial);
  {
    std::ofstream frames(partial + "/frames.jsonl");
    for (const auto& f : launch.frames) frames << to_json(f, true).dump() << "\n";
    if (!frames) throw InputError(partial + "/frames.jsonl: cannot write");
  }
  nlohmann::ordered_json j;
  j["scenario"] = scenario.name;
  j["scenario_file"] = scenario.file;
  j["backend"] = backend_name(backend);
  j["shard"] = spec.index;
  j["shards"] = spec.count;
  j["cells_in_sweep"] = scenario.run_plan().cells.size();
  j["cells"] = shard_cells(scenario.run_plan().cells.size(), spec);
  j["launch_wall_s"] = launch.wall_s;
  j["smpirun_cfg"] = nlohmann::ordered_json::array();  // a list: the order is smpirun's
  for (const auto& o : launch.smpirun_cfg) j["smpirun_cfg"].push_back(o.key + ":" + o.value);
  {
    std::ofstream out(partial + "/shard.json");
    out << j.dump(2) << "\n";
    if (!out) throw InputError(partial + "/shard.json: cannot write");
  }
  publish_gisim_folder(partial, directory);
}

MergedShards merge_shard_folders(const Scenario& scenario, const std::vector<std::string>& directories) {
  const std::size_t cells = scenario.run_plan().cells.size();
  MergedShards m;
  std::map<std::size_t, std::string> owner;  // cell -> the shard folder that ran it
  std::vector<FrameRecord> frames;
  int shards = 0;
  for (const auto& dir : directories) {
    const std::string file = dir + "/shard.json";
    const nlohmann::json doc = load_json_file(file);
    const JsonObjectReader r(doc, file, "");
    if (r.string("scenario") != scenario.name)
      r.fail("scenario", "this shard ran scenario \"" + r.string("scenario") + "\", not \"" + scenario.name + "\"");
    const int count = int(r.integer("shards", 1, 100000));
    if (shards == 0) shards = count;
    if (count != shards) r.fail("shards", "the shard folders come from different shard counts");
    if (std::size_t(r.integer("cells_in_sweep", 0, 1LL << 40)) != cells)
      r.fail("cells_in_sweep",
             "the scenario now has " + std::to_string(cells) + " cells: it changed since the shard ran");
    const std::string backend = r.choice("backend", {"smpi", "mpich"});
    if (dir == directories.front()) m.backend = backend == "smpi" ? Backend::Smpi : Backend::Mpich;
    if (backend != backend_name(m.backend)) r.fail("backend", "the shard folders ran on different backends");
    const bool none = r.raw("cells").is_array() && r.raw("cells").empty();  // more shards than cells
    for (std::int64_t k : none ? std::vector<std::int64_t>{} : r.integer_list("cells", 0, std::int64_t(cells) - 1)) {
      const auto [it, fresh] = owner.emplace(std::size_t(k), dir);
      if (!fresh) r.fail("cells", "cell " + std::to_string(k) + " was also run by " + it->second);
    }
    m.launch_wall_s += r.number("launch_wall_s", 0, 1e12);
    m.smpirun_cfg.clear();
    for (const auto& cfg : r.raw("smpirun_cfg")) {
      const std::string text = cfg.is_string() ? cfg.get<std::string>() : "";
      const auto colon = text.find(':');
      if (colon == std::string::npos) r.fail("smpirun_cfg", "expected a list of \"KEY:VALUE\" strings");
      m.smpirun_cfg.push_back({text.substr(0, colon), text.substr(colon + 1)});
    }
    r.integer("shard", 1, count);
    r.string("scenario_file");
    r.finish();
    std::ifstream in(dir + "/frames.jsonl");
    std::string line;
    while (std::getline(in, line))
      if (!line.empty()) frames.push_back(frame_record_from_json(nlohmann::json::parse(line)));
  }
  if (std::size_t(shards) != directories.size())
    throw InputError("gisim merge: " + std::to_string(directories.size()) + " shard folders given, but they are " +
                     std::to_string(shards) + " shards of one run; give all of them");
  std::map<int, int> frames_of;
  for (const auto& f : frames) ++frames_of[f.cell];
  for (std::size_t k = 0; k < cells; ++k) {
    if (!owner.count(k)) throw InputError("gisim merge: no shard folder ran cell " + std::to_string(k));
    if (frames_of[int(k)] != scenario.cycle.frames)
      throw InputError(owner[k] + "/frames.jsonl: cell " + std::to_string(k) + " has " +
                       std::to_string(frames_of[int(k)]) + " frame records, the scenario runs " +
                       std::to_string(scenario.cycle.frames));
  }
  std::stable_sort(frames.begin(), frames.end(), [](const FrameRecord& a, const FrameRecord& b) {
    return a.cell != b.cell ? a.cell < b.cell : a.frame < b.frame;
  });
  m.frames = std::move(frames);
  return m;
}

std::string default_shard_directory(const Scenario& scenario, const ShardSpec& spec) {
  return scenario.output_directory + ".shard-" + std::to_string(spec.index) + "-of-" + std::to_string(spec.count);
}

}  // namespace gisim
