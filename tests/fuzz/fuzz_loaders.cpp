// Deterministic mutation fuzzing of every loader (issue 14): each mutant of a shipped input file
// (scenario, platform, device model, scene, OBJ, compare CSV) goes through the loader `gisim
// validate` uses. A loader may accept it or refuse it with InputError (exit 2 in the CLI); any other
// exception, a crash or a slow load (a hang, an unbounded expansion) is a finding.
//
//   gisim_fuzz_loaders [--mutants N] [--first K] [--seed S] [--verbose] [--replay K]
//
// Mutant K is always the same file (seed corpus entry K % corpus size, mutations from S and K), so
// a finding is replayed with --replay K (prints the mutant) or --first K --mutants 1.
#include "device_model.hpp"
#include "json_reader.hpp"
#include "mutation.hpp"
#include "paper_table.hpp"
#include "platform_model.hpp"
#include "scenario.hpp"
#include "scene_loader.hpp"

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
  for (const char* d : {"cpu_core", "gtx680", "h100"}) seeds.push_back({"device", std::string("platforms/devices/") + d + ".json"});
  for (const char* s : {"cornell_box", "cornell_mirror_glass", "specular_spheres_room", "big_sphere_room"})
    seeds.push_back({"scene", std::string("scenarios/scenes/") + s + ".json"});
  seeds.push_back({"obj", "fuzz_seeds/cube.obj"});
  seeds.push_back({"scene", "fuzz_seeds/obj_scene.json"});
  for (const char* t : {"table5_fps", "table6_ms"}) seeds.push_back({"csv", std::string("scenarios/paper/") + t + ".csv"});
  return seeds;
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_all(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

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
  std::map<std::string, std::size_t> by_kind;
};

}  // namespace

int main(int argc, char** argv) {
  std::size_t mutants = 1000, first = 0;
  std::uint64_t seed = 14;
  bool verbose = false;
  long replay = -1;
  const double slow_s = 10.0;  // wall clock; far above any load of a shipped file (4.5 s for 1M triangles)
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto next = [&] { return i + 1 < argc ? std::strtoull(argv[++i], nullptr, 10) : 0ull; };
    if (a == "--mutants") mutants = next();
    else if (a == "--first") first = next();
    else if (a == "--seed") seed = next();
    else if (a == "--verbose") verbose = true;
    else if (a == "--replay") replay = long(next());
    else {
      std::fprintf(stderr, "usage: %s [--mutants N] [--first K] [--seed S] [--verbose] [--replay K]\n", argv[0]);
      return 2;
    }
  }
  const std::string scratch = std::string(GISIM_BINARY_DIR) + "/fuzz_scratch";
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
      std::fprintf(stderr, "FINDING mutant %zu (%s): %s after %.1f s wall\n", k, s.relative.c_str(), outcome.c_str(), wall_s);
    }
    ++tally.by_kind[s.kind + " " + outcome];
    write_all(root + "/" + s.relative, originals[which]);
  }
  const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("fuzz: mutants %zu..%zu (seed %llu): %zu accepted, %zu refused with InputError, %zu failed otherwise, "
              "%zu slower than %.0f s; %.1f s wall\n",
              begin, end - 1, static_cast<unsigned long long>(seed), tally.accepted, tally.refused, tally.failed,
              tally.slow, slow_s, total_s);
  for (const auto& [k, n] : tally.by_kind) std::printf("  %-22s %zu\n", k.c_str(), n);
  return tally.failed + tally.slow == 0 ? 0 : 1;
}
