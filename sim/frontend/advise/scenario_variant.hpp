#pragma once
// The scenarios the advisor runs: the user's scenario with one configuration (design, slaves,
// photons, wire format, traffic model, platform) and, where a map is measured, an "accuracy" key.
// Every path in them is absolute, so a variant runs as it is from any folder: the one written as the
// answer is what `gisim run` runs.
#include "common/design_catalogue.hpp"
#include "scene.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>

namespace gisim {

struct BaseScenario {
  std::string file;
  std::string name;
  nlohmann::ordered_json doc;  // the user's scenario, its paths made absolute
  std::string scene_file;      // absolute
  int bounce_limit = 0;
};

// Reads `path`; InputError naming it and the key when it is not a physical scenario with a scene.
BaseScenario read_base_scenario(const std::string& path);

struct Variant {
  const DesignFacts* design = nullptr;
  std::string platform_file;  // absolute
  int slaves = 1;
  std::int64_t photons = 0;
  std::string wire_format = "float";
  std::string traffic = "physical";        // or "sampled"
  double sample_fraction = 0.1;            // sampled only
  std::optional<nlohmann::json> accuracy;  // the "accuracy" object to measure the map with; physical only
  bool gather_map = false;                 // designs that keep the map on the slaves: gather it (to measure it)
  double memory_limit_MiB = 0;             // 0: the user's scenario's own limit, if any; physical only
  std::string name;  // what the variant is ("advised"): the scenario's name is the user's, then this
  std::string description;
  std::string output;  // the scenario's "output"
};

nlohmann::ordered_json scenario_variant(const BaseScenario& base, const Variant& variant);

// The accuracy object: the user's scenario's "accuracy" (its points and reference) when it has one,
// else a reference map of `reference_photons` photons at a 6 x 6 grid on the scene's far wall (the
// bounding box's face the camera looks at, inset by a tenth); the density rule is `density`.
nlohmann::json accuracy_object(const BaseScenario& base, const Scene& scene, std::int64_t reference_photons,
                               const nlohmann::json& density);

}  // namespace gisim
