// Deterministic mutation fuzzing of every loader (issue 14): each mutant of a shipped input file
// (scenario, platform, device model, scene, OBJ, compare CSV) goes through the loader `gisim
// validate` uses. A loader may accept it or refuse it with InputError (exit 2 in the CLI); any other
// exception, a crash or a slow load (a hang, an unbounded expansion) is a finding.
//
//   gisim_fuzz_loaders [--mutants N] [--first K] [--seed S] [--verbose] [--replay K] [--run GISIM]
//                      [--scratch DIR]
//
// --run GISIM: every accepted mutant then goes through `GISIM validate` and `GISIM run` on a small
// scenario that uses it (the mutant scenario itself, or a corpus scenario referring to the mutant
// file, cut to one cell of at most 4 slaves x 5,000 photons and 2 frames): validate passing and run
// failing, either crashing, or a run slower than 120 s wall is a finding.
//
// Mutant K is always the same file (seed corpus entry K % corpus size, mutations from S and K), so
// a finding is replayed with --replay K (prints the mutant) or --first K --mutants 1.
#include "device_model.hpp"
#include "frontend/input/paper_table_file.hpp"
#include "frontend/input/platform_model.hpp"
#include "frontend/input/scenario.hpp"
#include "fuzz_support.hpp"
#include "json_reader.hpp"
#include "mutation.hpp"
#include "scene_loader.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using gisim::fuzz::Outcome;
using gisim::fuzz::read_all;
using gisim::fuzz::run_shell;
using gisim::fuzz::write_all;

namespace {

struct Seed {
  std::string kind;      // which loader
  std::string relative;  // path inside the corpus copy
};

// The shipped inputs, plus an OBJ seed (no OBJ ships with the scenes). The 1,000,012-triangle
// scenario is left out: 4 s a load would make the CI run a handful of mutants.
std::vector<Seed> corpus_seeds() {
  std::vector<Seed> seeds;
  for (const char* s : {"paper_vm_sweep", "paper_gigabit_sweep", "physical_cornell_vm", "physical_cornell_gigabit",
                        "physical_cornell_spheres_vm", "physical_specular_room_gigabit"})
    seeds.push_back({"scenario", std::string("scenarios/") + s + ".json"});
  for (const char* p : {"vm_alpha", "vm_alpha_calibrated", "gigabit_beowulf"})
    seeds.push_back({"platform", std::string("platforms/") + p + ".json"});
  for (const char* d : {"cpu_core", "gtx680", "h100"})
    seeds.push_back({"device", std::string("platforms/devices/") + d + ".json"});
  for (const char* s : {"cornell_box", "cornell_mirror_glass", "specular_spheres_room", "big_sphere_room"})
    seeds.push_back({"scene", std::string("scenarios/scenes/") + s + ".json"});
  seeds.push_back({"obj", "fuzz_seeds/cube.obj"});
  seeds.push_back({"scene", "fuzz_seeds/obj_scene.json"});
  for (const char* t : {"table5_fps", "table6_ms"})
    seeds.push_back({"csv", std::string("scenarios/paper/") + t + ".csv"});
  return seeds;
}

// A private copy of the inputs, so mutants keep their relative references and the tree stays clean.
std::string make_corpus(const std::string& scratch) {
  const std::string root = scratch + "/corpus";
  fs::remove_all(root);
  fs::create_directories(root + "/scenarios");
  fs::copy(std::string(GISIM_SOURCE_DIR) + "/platforms", root + "/platforms", fs::copy_options::recursive);
  for (const char* d : {"scenes", "paper"})
    fs::copy(std::string(GISIM_SOURCE_DIR) + "/scenarios/" + d, root + "/scenarios/" + d, fs::copy_options::recursive);
  for (const auto& e : fs::directory_iterator(std::string(GISIM_SOURCE_DIR) + "/scenarios"))
    if (e.path().extension() == ".json") fs::copy_file(e.path(), root + "/scenarios/" + e.path().filename().string());
  fs::copy(std::string(GISIM_SOURCE_DIR) + "/tests/fuzz/seeds", root + "/fuzz_seeds", fs::copy_options::recursive);
  return root;
}

// Runs the loader for `seed` (its mutant already written); throws what the loader throws.
void load(const std::string& root, const Seed& seed) {
  const std::string path = root + "/" + seed.relative;
  if (seed.kind == "scenario") {
    gisim::load_scenario(path);
  } else if (seed.kind == "platform") {
    gisim::load_platform_model(path);
  } else if (seed.kind == "device") {
    gisim::kernels::load_device_model(path);
  } else if (seed.kind == "scene") {
    gisim::load_scene(path);
  } else if (seed.kind == "obj") {
    gisim::load_scene(root + "/fuzz_seeds/obj_scene.json");
  } else {  // a compare table: alone, and through the scenario that compares with it
    gisim::load_paper_table(path);
    gisim::load_scenario(root + "/scenarios/paper_vm_sweep.json");
  }
}

struct Tally {
  std::size_t accepted = 0, refused = 0, failed = 0, slow = 0;
  std::size_t runs = 0, runs_refused_by_validate = 0, run_findings = 0;
  std::map<std::string, std::size_t> by_kind;
};

// The scenario that puts an accepted mutant to work: the mutant itself, or a small shipped physical
// scenario (Cornell box, VM platform) pointed at the mutated platform, slave device or scene.
std::string scenario_using(const std::string& root, const Seed& seed) {
  if (seed.kind == "scenario") return root + "/" + seed.relative;
  const std::string scenarios = root + "/scenarios";
  const std::string mutated = seed.kind == "obj" ? root + "/fuzz_seeds/obj_scene.json" : root + "/" + seed.relative;
  const std::string reference = fs::relative(mutated, scenarios).string();
  nlohmann::json j = nlohmann::json::parse(read_all(scenarios + "/physical_cornell_vm.json"));
  if (seed.kind == "platform") j["platform"] = reference;
  else if (seed.kind == "device") j["devices"]["slave"] = reference;
  else j["scene"] = reference;  // scene, or the scene holding the OBJ
  const std::string path = scenarios + "/fuzz_mutant_user.json";
  write_all(path, j.dump(2));
  return path;
}

// The first value of a sweep axis (a list or a {"from", "to", "step"} range), capped: big values are
// checked by the loaders' ranges, and the run must stay small.
nlohmann::json first_of_axis(const nlohmann::json& axis, double cap) {
  nlohmann::json v = axis.is_array() && !axis.empty()            ? axis[0]
                     : axis.is_object() && axis.contains("from") ? axis["from"]
                                                                 : axis;
  if (v.is_number() && v.get<double>() > cap) v = cap;
  return nlohmann::json::array({v});
}

// `scenario` cut to one small cell and 2 frames, its results in `output`, written beside it (so its
// relative references still hold). Empty when it is not a JSON object with a sweep to cut.
std::string small_run_of(const std::string& scenario, const std::string& output) {
  nlohmann::json j = nlohmann::json::parse(read_all(scenario), nullptr, false);
  if (!j.is_object() || !j.contains("sweep") || !j["sweep"].is_object()) return "";
  auto& sweep = j["sweep"];
  if (sweep.contains("machines")) sweep["machines"] = first_of_axis(sweep["machines"], 4);
  if (sweep.contains("photons")) sweep["photons"] = first_of_axis(sweep["photons"], 5000);
  if (j.contains("cycle") && j["cycle"].is_object() && j["cycle"].contains("frames") &&
      j["cycle"]["frames"].is_number() && j["cycle"]["frames"].get<double>() > 2)
    j["cycle"]["frames"] = 2;
  j.erase("compare");  // the cut sweep no longer holds the paper's grid
  j["output"] = output;
  const std::string path = fs::path(scenario).parent_path().string() + "/fuzz_small_run.json";
  write_all(path, j.dump(2));
  return path;
}

std::string quoted(const std::string& s) { return "'" + s + "'"; }

// validate, then run when validate accepts: anything but (2, not run) or (0, 0) is a finding.
void validate_then_run(const std::string& gisim, const std::string& root, const Seed& seed, std::size_t k,
                       Tally& tally) {
  if (seed.kind == "csv") return;  // a compared table is not run: the small run compares nothing
  const std::string scenario = scenario_using(root, seed);
  if (scenario.empty()) return;
  const std::string small = small_run_of(scenario, root + "/../fuzz_run_out");
  if (small.empty()) return;
  ++tally.runs;
  const Outcome v = run_shell("timeout 60 " + quoted(gisim) + " validate " + quoted(small));
  auto finding = [&](const std::string& what, const Outcome& o) {
    ++tally.run_findings;
    std::fprintf(stderr, "FINDING mutant %zu (%s): %s (exit %d, signal %d): %.600s\n", k, seed.relative.c_str(),
                 what.c_str(), o.exit_code, o.signal, o.output.c_str());
  };
  if (v.exit_code == 2) {
    ++tally.runs_refused_by_validate;
    return;
  }
  if (v.exit_code != 0) return finding("validate neither accepted nor refused it", v);
  const Outcome r = run_shell("timeout 120 " + quoted(gisim) + " run " + quoted(small));
  if (r.exit_code == 124) return finding("run slower than 120 s wall", r);
  if (r.exit_code != 0) return finding("validate accepted it and run failed", r);
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t mutants = 1000, first = 0;
  std::uint64_t seed = 14;
  bool verbose = false;
  long replay = -1;
  std::string gisim_binary;                                               // --run
  std::string scratch = std::string(GISIM_BINARY_DIR) + "/fuzz_scratch";  // --scratch: one per concurrent campaign
  const double slow_s = 10.0;  // wall clock; far above any load of a shipped file (4.5 s for 1M triangles)
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto next = [&] { return i + 1 < argc ? std::strtoull(argv[++i], nullptr, 10) : 0ull; };
    if (a == "--mutants") mutants = next();
    else if (a == "--first") first = next();
    else if (a == "--seed") seed = next();
    else if (a == "--verbose") verbose = true;
    else if (a == "--replay") replay = long(next());
    else if (a == "--run" && i + 1 < argc) gisim_binary = argv[++i];
    else if (a == "--scratch" && i + 1 < argc) scratch = argv[++i];
    else {
      std::fprintf(
          stderr,
          "usage: %s [--mutants N] [--first K] [--seed S] [--verbose] [--replay K] [--run GISIM] [--scratch DIR]\n",
          argv[0]);
      return 2;
    }
  }
  const std::string root = make_corpus(scratch);
  const auto seeds = corpus_seeds();
  std::vector<std::string> originals;
  for (const auto& s : seeds) originals.push_back(read_all(root + "/" + s.relative));

  Tally tally;
  const auto start = std::chrono::steady_clock::now();
  const std::size_t begin = replay >= 0 ? std::size_t(replay) : first, end = replay >= 0 ? begin + 1 : first + mutants;
  for (std::size_t k = begin; k < end; ++k) {
    const std::size_t which = k % seeds.size();
    const Seed& s = seeds[which];
    std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + k);
    const std::string mutant = gisim::fuzz::mutate(originals[which], rng);
    if (replay >= 0) {
      std::fwrite(mutant.data(), 1, mutant.size(), stdout);
      std::fprintf(stderr, "mutant %zu: %s (%s)\n", k, s.relative.c_str(), s.kind.c_str());
    }
    if (verbose) std::fprintf(stderr, "mutant %zu: %s\n", k, s.relative.c_str());
    write_all(root + "/" + s.relative, mutant);
    const auto t0 = std::chrono::steady_clock::now();
    std::string outcome;
    try {
      load(root, s);
      outcome = "accepted";
      ++tally.accepted;
    } catch (const gisim::InputError& e) {
      outcome = "refused";
      ++tally.refused;
      if (verbose || replay >= 0) std::fprintf(stderr, "  refused: %.300s\n", e.what());
    } catch (const std::exception& e) {
      // The CLI would exit 1 ("failed") for bad input instead of 2, without naming file and key.
      outcome = "failed";
      ++tally.failed;
      std::fprintf(stderr, "FINDING mutant %zu (%s): not an InputError: %.400s\n", k, s.relative.c_str(), e.what());
    }
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (wall_s > slow_s) {
      ++tally.slow;
      std::fprintf(stderr, "FINDING mutant %zu (%s): %s after %.1f s wall\n", k, s.relative.c_str(), outcome.c_str(),
                   wall_s);
    }
    ++tally.by_kind[s.kind + " " + outcome];
    if (outcome == "accepted" && !gisim_binary.empty()) validate_then_run(gisim_binary, root, s, k, tally);
    write_all(root + "/" + s.relative, originals[which]);
  }
  const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "fuzz: mutants %zu..%zu (seed %llu): %zu accepted, %zu refused with InputError, %zu failed otherwise, "
      "%zu slower than %.0f s; %.1f s wall\n",
      begin, end - 1, static_cast<unsigned long long>(seed), tally.accepted, tally.refused, tally.failed, tally.slow,
      slow_s, total_s);
  for (const auto& [k, n] : tally.by_kind) std::printf("  %-22s %zu\n", k.c_str(), n);
  if (!gisim_binary.empty())
    std::printf(
        "  through gisim: %zu small runs of accepted mutants, %zu refused by validate once cut small, "
        "%zu findings (validate passes and run fails, a crash, or a run over 120 s wall)\n",
        tally.runs, tally.runs_refused_by_validate, tally.run_findings);
  return tally.failed + tally.slow + tally.run_findings == 0 ? 0 : 1;
}
