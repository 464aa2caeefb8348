// Every gisim command under mutation: each mutant is one command line on a private corpus of the
// inputs the commands read (scenarios, scene, platform, photon map, points, ping-pong measurement,
// kernel figures, shard folders), either with one input mutated, or with one output aimed at one
// input (the same file, a folder holding it, a path inside it), or sized past this machine's memory,
// or as a second run into a folder a first run is writing. A finding is:
//   - an exit status other than 0, 2 or 64 (bad input is 2; a run whose validate passed must not fail),
//     a crash, or a command over its wall-clock limit;
//   - any input whose bytes changed (other than the one mutated, which must keep the mutant's bytes);
//   - an output aimed at an input, an oversized map or a second run that is not refused with exit 2.
//
//   gisim_fuzz_commands --gisim GISIM [--mutants N] [--first K] [--seed S] [--scratch DIR] [--verbose]
//
// Mutant K is always the same command line and the same mutant, so a finding replays with
// --first K --mutants 1 --verbose.
#include "common/photon_map_file.hpp"
#include "common/whole_scene_map.hpp"
#include "fuzz_support.hpp"
#include "mutation.hpp"
#include "scene_loader.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using gisim::fuzz::Outcome;
using gisim::fuzz::read_all;
using gisim::fuzz::run_shell;
using gisim::fuzz::write_all;

namespace {

// One command line: `arguments` with OUT standing for its output path; the inputs it reads (files,
// or shard folders), relative to the corpus; whether OUT is a folder.
struct Command {
  std::string name, arguments;
  std::vector<std::string> inputs;
  bool output_is_folder = false;
  int timeout_s = 60;
};

std::vector<Command> commands() {
  const std::vector<std::string> physical = {"s.json",        "scene.json",  "platform.json",
                                             "cpu_core.json", "gtx680.json", "points.csv"};
  return {
      {"validate", "validate s.json", physical},
      {"run", "run s.json --output OUT", physical, true, 120},
      {"render map", "render map.hits --scene scene.json --out OUT", {"map.hits", "scene.json"}},
      {"render scenario", "render s.json --photons 1000 --out OUT", physical},
      {"query", "query map.hits --points points.csv --k 10", {"map.hits", "points.csv"}},
      {"query scene",
       "query map.hits --points points.csv --scene scene.json --radius 0.2",
       {"map.hits", "points.csv", "scene.json"}},
      {"calibrate-network", "calibrate-network --from-measurement m.json --out OUT", {"m.json"}, false, 120},
      {"calibrate-device", "calibrate-device figures.json --source cpu_twin --out OUT", {"figures.json"}},
      {"platform", "platform cluster.json --slaves 3 --out OUT", {"cluster.json"}, true},
      {"merge",
       "merge w.json w.shard-1-of-2 w.shard-2-of-2 --output OUT",
       {"w.json", "cluster.json", "w.shard-1-of-2", "w.shard-2-of-2"},
       true},
      {"run shard", "run w.json --shard 2/2 --output OUT", {"w.json", "cluster.json"}, true, 120},
      {"validate sweep", "validate w.json", {"w.json", "cluster.json"}},
  };
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  for (auto at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
  return text;
}

std::string source(const std::string& relative) { return std::string(GISIM_SOURCE_DIR) + "/" + relative; }

// The corpus every command reads, made once: copies of shipped inputs, a traced photon map and two
// shard folders of a small worst-case sweep.
void make_corpus(const std::string& gisim, const std::string& root) {
  fs::remove_all(root);
  fs::create_directories(root);
  const std::pair<const char*, const char*> copies[] = {{"scenarios/scenes/analytic_point_plane.json", "scene.json"},
                                                        {"platforms/gigabit_beowulf.json", "platform.json"},
                                                        {"platforms/gigabit_cluster.json", "cluster.json"},
                                                        {"platforms/devices/cpu_core.json", "cpu_core.json"},
                                                        {"platforms/devices/gtx680.json", "gtx680.json"},
                                                        {"results/fidelity/pingpong_localhost.json", "m.json"},
                                                        {"results/kernels/cpu_twin_figures.json", "figures.json"}};
  for (const auto& [from, to] : copies) fs::copy_file(source(from), root + "/" + to);
  write_all(root + "/points.csv", "x,y,z,nx,ny,nz\n0,0,0,0,1,0\n0.5,0,0.5,0,1,0\n");
  write_all(root + "/s.json", R"({"name": "fuzz_commands", "platform": "platform.json", "scene": "scene.json",
  "devices": {"master": "cpu_core.json", "slave": "gtx680.json"},
  "cycle": {"traffic": "physical", "bounce_limit": 2, "frames": 1},
  "sweep": {"machines": [1, 2], "photons": [1000]},
  "accuracy": {"reference": "point_light_plane", "points": {"corner": [-0.5, 0, -0.5], "edge_u": [1, 0, 0],
               "edge_v": [0, 0, 1], "count": [2, 2], "normal": [0, 1, 0]}},
  "outputs": {"photon_maps": true, "irradiance_points": "points.csv"}, "output": "out"}
)");
  write_all(root + "/w.json", R"({"name": "fuzz_sweep", "platform": "cluster.json",
  "cycle": {"traffic": "worst_case", "bounce_limit": 3, "frames": 1},
  "sweep": {"machines": [1, 2, 3], "photons": [1000]}, "output": "w"}
)");
  gisim::write_photon_map(gisim::trace_whole_scene_map(gisim::load_scene(root + "/scene.json"), 2000, 1, 0, 2),
                          root + "/map.hits", 2000);
  const std::string s = read_all(root + "/s.json");
  write_all(root + "/big.json", replaced(replaced(s, "\"point_light_plane\"", "{\"photons\": 2147483648}"),
                                         "\"output\": \"out\"", "\"output\": \"big_out\""));
  // A map file of 64 GiB that takes no disk: its size alone must be refused before it is read.
  write_all(root + "/huge.hits", read_all(root + "/map.hits"));
  fs::resize_file(root + "/huge.hits", std::uintmax_t(64) << 30);
  for (int i = 1; i <= 2; ++i) {
    const Outcome o = run_shell("cd '" + root + "' && '" + gisim + "' run w.json --shard " + std::to_string(i) + "/2");
    if (o.exit_code != 0) {
      std::fprintf(stderr, "fuzz_commands: making the corpus's shard %d failed: %s\n", i, o.output.c_str());
      std::exit(2);
    }
  }
}

// Every file under `path` (or the file itself) with its bytes, keyed by path.
void snapshot(const fs::path& path, std::map<std::string, std::string>& out) {
  if (fs::is_directory(path)) {
    for (const auto& e : fs::recursive_directory_iterator(path))
      if (e.is_regular_file()) out[e.path().string()] = read_all(e.path().string());
  } else if (fs::exists(path)) {
    out[path.string()] = read_all(path.string());
  }
}

std::map<std::string, std::string> inputs_snapshot(const std::string& root, const Command& c) {
  std::map<std::string, std::string> s;
  for (const auto& input : c.inputs) snapshot(root + "/" + input, s);
  return s;
}

enum class Mode { MutateInput, OutputOverInput, Oversized, TwoRuns, Plain };

struct Tally {
  std::map<std::string, std::size_t> by_mode_exit;
  std::size_t findings = 0;
};

struct Mutant {
  Mode mode;
  const Command* command;
  std::string arguments;    // OUT resolved
  std::string mutated;      // MutateInput: the input mutated, relative
  std::string mutant_text;  // its new bytes
};

// Mutant k: the command k cycles through, the mode from the rest, details from the rng.
Mutant draw(std::size_t k, const std::vector<Command>& all, std::mt19937_64& rng, const std::string& fresh_out) {
  Mutant m;
  m.command = &all[k % all.size()];
  // Each command meets every mode: the slot turns once more each time the commands come round.
  const std::size_t round = k / all.size(), slot = (k + round) % 10;
  m.mode = slot < 4         ? Mode::MutateInput
           : slot < 7       ? Mode::OutputOverInput
           : slot == 7      ? Mode::Oversized
           : slot == 8      ? Mode::Plain
           : round % 4 == 0 ? Mode::TwoRuns
                            : Mode::MutateInput;
  const Command& c = *m.command;
  m.arguments = replaced(c.arguments, "OUT", fresh_out);
  if (m.mode == Mode::OutputOverInput) {
    if (c.arguments.find("OUT") == std::string::npos) {
      m.mode = Mode::MutateInput;  // a command that writes nothing: mutate its input instead
    } else {
      const std::string& input = c.inputs[rng() % c.inputs.size()];
      const bool folder_input = input.find("shard") != std::string::npos;
      const int relation = int(rng() % 3);
      const std::string aimed = relation == 0                   ? input
                                : relation == 1 && folder_input ? input + "/inside"
                                : relation == 1                 ? "./" + input
                                                                : "sub/../" + input;
      m.arguments = replaced(c.arguments, "OUT", aimed);
    }
  }
  if (m.mode == Mode::Oversized) {  // big.json: s.json with a reference map of 2^31 photons; huge.hits: sparse
    const char* oversized[] = {"render s.json --photons 2147483648 --out OUT", "validate big.json",
                               "run big.json --output OUT", "query huge.hits --points points.csv",
                               "render huge.hits --scene scene.json --out OUT"};
    m.arguments = replaced(oversized[rng() % 5], "OUT", fresh_out);
  }
  if (m.mode == Mode::MutateInput) {
    std::vector<std::string> files;
    for (const auto& input : c.inputs)
      if (input.find("shard") == std::string::npos) files.push_back(input);
    m.mutated = files[rng() % files.size()];
  }
  return m;
}

const char* mode_name(Mode m) {
  switch (m) {
    case Mode::MutateInput:
      return "mutated input";
    case Mode::OutputOverInput:
      return "output over input";
    case Mode::Oversized:
      return "oversized map";
    case Mode::TwoRuns:
      return "two runs, one folder";
    case Mode::Plain:
      return "unmutated";
  }
  return "";
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t mutants = 200, first = 0;
  std::uint64_t seed = 25;
  bool verbose = false;
  std::string gisim, scratch = std::string(GISIM_BINARY_DIR) + "/fuzz_commands_scratch";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto next = [&] { return i + 1 < argc ? std::strtoull(argv[++i], nullptr, 10) : 0ull; };
    if (a == "--mutants") mutants = next();
    else if (a == "--first") first = next();
    else if (a == "--seed") seed = next();
    else if (a == "--verbose") verbose = true;
    else if (a == "--gisim" && i + 1 < argc) gisim = argv[++i];
    else if (a == "--scratch" && i + 1 < argc) scratch = argv[++i];
    else gisim.clear(), i = argc;
  }
  if (gisim.empty()) {
    std::fprintf(stderr, "usage: %s --gisim GISIM [--mutants N] [--first K] [--seed S] [--scratch DIR] [--verbose]\n",
                 argv[0]);
    return 64;
  }
  const std::string root = scratch + "/corpus";
  make_corpus(gisim, root);
  const auto all = commands();
  std::map<std::string, std::string> originals;
  for (const auto& c : all) {
    const auto s = inputs_snapshot(root, c);
    originals.insert(s.begin(), s.end());
  }
  Tally tally;
  const auto start = std::chrono::steady_clock::now();
  for (std::size_t k = first; k < first + mutants; ++k) {
    std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + k);
    const std::string out = "results_" + std::to_string(k);
    Mutant m = draw(k, all, rng, out);
    if (m.mode == Mode::MutateInput) {
      m.mutant_text = gisim::fuzz::mutate(read_all(root + "/" + m.mutated), rng);
      write_all(root + "/" + m.mutated, m.mutant_text);
    }
    const std::string prefix =
        "cd '" + root + "' && timeout " + std::to_string(m.command->timeout_s) + " '" + gisim + "' ";
    Outcome o;
    std::string second_output;
    if (m.mode == Mode::TwoRuns) {
      // A sweep of 8 x 20 cells x 20 frames, long enough for a second run to start while it writes.
      write_all(root + "/long.json", R"({"name": "fuzz_long", "platform": "cluster.json", "cycle": {"traffic":
        "worst_case", "bounce_limit": 3, "frames": 20}, "sweep": {"machines": {"from": 1, "to": 8}, "photons":
        {"from": 1000, "to": 20000, "step": 1000}}, "output": "long_out"})");
      m.arguments = "run long.json";
      o = run_shell("cd '" + root + "' && { '" + gisim +
                    "' run long.json >/dev/null 2>&1 & p=$!; for i in $(seq 1 600); do "
                    "[ -e long_out.work ] && break; sleep 0.05; done; timeout 60 '" +
                    gisim +
                    "' run long.json; s=$?; "
                    "kill -INT $p; wait $p; exit $s; }");
    } else {
      o = run_shell(prefix + m.arguments);
    }
    std::string finding;
    const bool refused = o.exit_code == 2;
    if (o.signal != 0 || o.exit_code == 124 || o.exit_code < 0) finding = "a crash, a signal or over its time limit";
    else if (m.mode == Mode::OutputOverInput && !refused) finding = "an output aimed at an input was not refused";
    else if (m.mode == Mode::Oversized && !refused) finding = "a map past this machine's memory was not refused";
    else if (m.mode == Mode::TwoRuns && (!refused || o.output.find("another gisim (pid") == std::string::npos))
      finding = "a second run into a folder being written was not refused";
    else if (m.mode == Mode::Plain && o.exit_code != 0) finding = "the unmutated command failed";
    else if (o.exit_code != 0 && o.exit_code != 2 && o.exit_code != 64) finding = "exit status outside 0, 2, 64";
    // Every input keeps its bytes; the mutated one keeps the mutant's.
    for (const auto& [path, bytes] : inputs_snapshot(root, *m.command)) {
      const std::string expected = path == root + "/" + m.mutated ? m.mutant_text : originals[path];
      if (bytes != expected && finding.empty()) finding = "an input changed: " + path;
    }
    ++tally.by_mode_exit[std::string(mode_name(m.mode)) + ", exit " + std::to_string(o.exit_code)];
    if (!finding.empty()) {
      ++tally.findings;
      std::fprintf(stderr, "FINDING mutant %zu (%s, %s): %s: gisim %s (exit %d, signal %d): %.600s\n", k,
                   m.command->name.c_str(), mode_name(m.mode), finding.c_str(), m.arguments.c_str(), o.exit_code,
                   o.signal, o.output.c_str());
    } else if (verbose) {
      std::fprintf(stderr, "mutant %zu (%s, %s%s%s): exit %d\n", k, m.command->name.c_str(), mode_name(m.mode),
                   m.mutated.empty() ? "" : " ", m.mutated.c_str(), o.exit_code);
    }
    // Back to the corpus as made: the inputs' bytes, and nothing the command wrote.
    for (const auto& [path, bytes] : originals) write_all(path, bytes);
    for (const auto& e : fs::directory_iterator(root)) {
      const std::string name = e.path().filename().string();
      if (name.rfind("results_", 0) == 0 || name.rfind("long_out", 0) == 0 || name.rfind("out", 0) == 0 ||
          name.rfind("big_out", 0) == 0 || name == "sub" || name == "long.json")
        fs::remove_all(e.path());
    }
  }
  const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("fuzz_commands: mutants %zu..%zu (seed %llu), %zu commands: %zu findings; %.1f s wall\n", first,
              first + mutants - 1, static_cast<unsigned long long>(seed), all.size(), tally.findings, total_s);
  for (const auto& [what, n] : tally.by_mode_exit) std::printf("  %-34s %zu\n", what.c_str(), n);
  return tally.findings == 0 ? 0 : 1;
}
