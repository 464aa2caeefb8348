#include "frontend/advise/advise_runs.hpp"

#include "frontend/analysis/map_products.hpp"
#include "frontend/input/result_folder.hpp"
#include "json_reader.hpp"
#include "scene_motion.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace gisim {

AdviseRuns::AdviseRuns(BaseScenario base, std::string work_directory, bool verbose)
    : base_(std::move(base)),
      work_(std::filesystem::absolute(work_directory).lexically_normal().string()),
      verbose_(verbose) {
  std::filesystem::create_directories(work_ + "/variants");
  make_gisim_folder(shared_output());  // the variants' "output": a folder gisim made, as loading checks
}

std::string AdviseRuns::write_variant(const nlohmann::ordered_json& variant, const std::string& stem) {
  const std::string path = work_ + "/variants/" + stem + ".json";
  std::ofstream out(path);
  out << variant.dump(2) << "\n";
  out.close();
  if (!out) throw InputError(path + ": cannot write the advisor's scenario");
  return path;
}

void AdviseRuns::check(const nlohmann::ordered_json& variant, const std::string& stem) {
  load_scenario(write_variant(variant, stem));
}

void AdviseRuns::keep_reference(const ScenarioResult& result) {
  // The reference map this run traced, for the next run to read (accuracy_reference.hpp). A run
  // that read the kept one holds a hard link to it (or, where links fail, a copy, counted as traced).
  if (result.map_products_directory.empty()) return;
  namespace fs = std::filesystem;
  const fs::path traced = fs::path(result.map_products_directory) / "reference";
  if (!fs::is_directory(traced)) return;
  for (const auto& file : fs::directory_iterator(traced)) {
    const fs::path kept = fs::path(shared_output()) / "reference" / file.path().filename();
    const bool map = file.path().extension() == ".hits";
    if (fs::exists(kept)) {
      if (map && !fs::equivalent(file.path(), kept)) ++reference_traces_;
      continue;
    }
    if (map) ++reference_traces_;
    fs::create_directories(kept.parent_path());
    fs::copy_file(file.path(), kept);
  }
}

ScenarioResult AdviseRuns::run(const nlohmann::ordered_json& variant, const std::string& stem) {
  const Scenario scenario = load_scenario(write_variant(variant, stem));
  const std::string scratch = work_ + "/scratch";
  make_gisim_folder(scratch);
  const auto start = std::chrono::steady_clock::now();
  ScenarioResult result = run_scenario(scenario, Backend::Smpi, scratch);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  keep_reference(result);
  remove_gisim_folder(scratch);
  ++runs_;
  wall_s_ += wall;
  if (verbose_) {
    const auto& c = variant["cycle"];
    std::fprintf(stderr, "gisim advise: ran %s (%s, %s, %d slaves, %lld photons, %s): %.1f s wall\n", stem.c_str(),
                 c.value("distribution", std::string()).c_str(), c.value("traffic", std::string()).c_str(),
                 variant["sweep"]["machines"][0].get<int>(),
                 static_cast<long long>(variant["sweep"]["photons"][0].get<std::int64_t>()),
                 c.value("wire_format", std::string()).c_str(), wall);
  }
  return result;
}

ScenarioResult AdviseRuns::measure_maps(const nlohmann::ordered_json& variant, const std::string& stem) {
  const Scenario scenario = load_scenario(write_variant(variant, stem));
  if (scenario.physical.wire_format != "float" || !load_sphere_motions(scenario.physical.scene_file).empty())
    return run(variant, stem);
  const std::string scratch = work_ + "/scratch";
  make_gisim_folder(scratch);
  const auto start = std::chrono::steady_clock::now();
  ScenarioResult result;
  result.map_products_directory = scratch + "/products";
  result.cells = measure_whole_scene_maps(scenario, scratch, result.map_products_directory);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  keep_reference(result);
  remove_gisim_folder(scratch);
  ++maps_traced_here_;
  wall_s_ += wall;
  if (verbose_)
    std::fprintf(stderr,
                 "gisim advise: traced %s (the float format's whole-scene maps, %zu photon count%s): %.1f s wall\n",
                 stem.c_str(), result.cells.size(), result.cells.size() == 1 ? "" : "s", wall);
  return result;
}

}  // namespace gisim
