#pragma once
// After a physical run: each cell's last photon map becomes its accuracy figures and the outputs the
// scenario asked for (map file with its emitted count, irradiance table, PNG render), written into a
// products folder that write_scenario_results moves into the results.
#include "frontend/analysis/accuracy.hpp"
#include "frontend/analysis/cell_summary.hpp"
#include "frontend/input/scenario.hpp"

#include <string>
#include <vector>

namespace gisim {

// The folder the cycle writes its maps to (inside the run's scratch folder).
std::string raw_map_directory(const std::string& scratch_directory);

// Reads every cell's map from raw_map_directory, sets cells[i].accuracy when the scenario has an
// "accuracy" key, and writes photon_maps/, irradiance/ and render/ under products_directory.
void make_map_products(const Scenario& scenario, const std::string& scratch_directory,
                       const std::string& products_directory, std::vector<CellSummary>& cells);

// The float wire format's maps without the cycle: a physical scenario's map with that format is the
// whole-scene map hit for hit, whatever the design and slave count ("partitioned equals whole"), so
// each photon count's last-frame map is traced here (trace_whole_scene_map) into
// raw_map_directory(scratch_directory) and handed to make_map_products. Returns a cell per photon
// count (the scenario's first slave count; no frame times: the clock is empty). Throws
// std::logic_error for a scenario that is not physical with the float format.
std::vector<CellSummary> measure_whole_scene_maps(const Scenario& scenario, const std::string& scratch_directory,
                                                  const std::string& products_directory);

// Renders a photon map from the scene's camera to a PNG (k nearest per pixel) and, beside it, the
// same image as linear HDR (`hdr_path`, PFM; none when empty). An irradiance view gets a colour bar
// in irradiance E, W per scene unit squared (kIrradianceCaption).
void render_map_png(const Scene& scene, const PhotonMap& map, std::uint32_t k, bool irradiance_view,
                    const std::string& png_path, const std::string& hdr_path = "");
// The PFM beside a PNG: the same path with .pfm for its extension.
std::string hdr_path_beside(const std::string& png_path);
constexpr const char* kIrradianceCaption = "irradiance E, W/unit^2";

}  // namespace gisim
