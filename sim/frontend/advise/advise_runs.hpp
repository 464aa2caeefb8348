#pragma once
// Runs the advisor's scenario variants (scenario_variant.hpp) on SMPI, one at a time, inside the
// advisor's work folder, and keeps the tally of what they cost. A reference map traced by one run is
// kept for the next, so it is traced once per advice.
#include "frontend/advise/scenario_variant.hpp"
#include "frontend/launch/scenario_run.hpp"

#include <nlohmann/json.hpp>

#include <string>

namespace gisim {

class AdviseRuns {
 public:
  // `work_directory`: a folder gisim made (make_gisim_folder), for the variants and their scratch;
  // kept absolute, since a variant's paths are read against the variant file's own folder.
  AdviseRuns(BaseScenario base, std::string work_directory, bool verbose);
  const BaseScenario& base() const { return base_; }
  // The variant's output folder: the one whose reference/ the runs share.
  std::string shared_output() const { return work_ + "/shared"; }
  // Writes the variant as WORK/variants/STEM.json, loads it (InputError when gisim would refuse it)
  // and runs it.
  ScenarioResult run(const nlohmann::ordered_json& variant, const std::string& stem);
  // As run, for a variant that only measures its maps: on the float format of a scene without
  // moving spheres they are the whole-scene maps, traced here without the cycle
  // (measure_whole_scene_maps; the result has cells with their accuracy, no frames); else run.
  ScenarioResult measure_maps(const nlohmann::ordered_json& variant, const std::string& stem);
  // Loads (validates) it only.
  void check(const nlohmann::ordered_json& variant, const std::string& stem);
  int runs() const { return runs_; }
  int maps_traced_here() const { return maps_traced_here_; }  // measure_maps calls that ran no cycle
  double wall_s() const { return wall_s_; }                   // wall seconds the runs took
  int reference_traces() const { return reference_traces_; }  // runs that traced the reference map

 private:
  std::string write_variant(const nlohmann::ordered_json& variant, const std::string& stem);
  // Keeps the reference map a result traced (its map products' reference/) for the next run.
  void keep_reference(const ScenarioResult& result);
  BaseScenario base_;
  std::string work_;
  bool verbose_ = false;
  int runs_ = 0;
  int reference_traces_ = 0;
  int maps_traced_here_ = 0;
  double wall_s_ = 0;
};

}  // namespace gisim
