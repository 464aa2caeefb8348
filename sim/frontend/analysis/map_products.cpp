#include "frontend/analysis/map_products.hpp"

#include "colour_bar.hpp"
#include "common/photon_map_file.hpp"
#include "common/whole_scene_map.hpp"
#include "frontend/analysis/accuracy_reference.hpp"
#include "image.hpp"
#include "json_reader.hpp"
#include "scene_loader.hpp"

#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace gisim {

std::string raw_map_directory(const std::string& scratch_directory) { return scratch_directory + "/maps"; }

void render_map_png(const Scene& scene, const PhotonMap& map, std::uint32_t k, bool irradiance_view,
                    const std::string& png_path, const std::string& hdr_path) {
  WorkCounters counters;
  const WholeScene whole = build_whole_scene(scene, counters);
  ImageParams params;
  params.k = k;
  params.irradiance_view = irradiance_view;
  const RadianceImage image = render_radiance(scene, whole, map, params, counters);
  if (irradiance_view) {  // the view shows E/pi: the bar's ticks are E
    const ColourBarImage barred = with_colour_bar(image, 3.14159265358979323846, kIrradianceCaption);
    write_png_rgb(barred.width, barred.height, barred.rgb, png_path);
  } else {
    write_png(image, png_path);
  }
  if (!hdr_path.empty()) write_pfm(image, hdr_path);
}

std::string hdr_path_beside(const std::string& png_path) {
  return std::filesystem::path(png_path).replace_extension(".pfm").string();
}

void make_map_products(const Scenario& scenario, const std::string& scratch_directory,
                       const std::string& products_directory, std::vector<CellSummary>& cells) {
  namespace fs = std::filesystem;
  const Scene scene = load_scene(scenario.physical.scene_file);
  const auto& o = scenario.outputs;
  for (const char* sub : {"photon_maps", "irradiance", "render"})
    fs::create_directories(products_directory + "/" + sub);
  const DensityRule rule = scenario.accuracy ? scenario.accuracy->rule : DensityRule{};
  const std::uint32_t seed = scenario.physical.seed;
  std::vector<double> reference_values;  // a reference map's estimates, once for every cell
  if (scenario.accuracy && scenario.accuracy->reference == ReferenceKind::Map) {
    const std::string file = reference_map_file(*scenario.accuracy, seed);
    reference_values = reference_map_values(*scenario.accuracy, scene, scenario.cycle.bounce_limit, seed,
                                            scenario.output_directory + "/" + file, products_directory + "/" + file);
  }
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const std::string name = "cell" + std::to_string(i);
    const std::string raw = raw_map_directory(scratch_directory) + "/" + name + ".hits";
    std::vector<Hit> hits = read_photon_map(raw);
    const double emitted = double(cells[i].photons);
    if (o.photon_maps) write_photon_map(hits, products_directory + "/photon_maps/" + name + ".hits", cells[i].photons);
    const PhotonMap map(std::move(hits));
    if (scenario.accuracy && scenario.accuracy->reference == ReferenceKind::Seeds)
      cells[i].accuracy =
          measure_seed_spread(*scenario.accuracy, scene, scenario.cycle.bounce_limit, seed, cells[i].photons, map);
    else if (scenario.accuracy)
      cells[i].accuracy = measure_accuracy(*scenario.accuracy, scene, scenario.cycle.bounce_limit, map, emitted,
                                           reference_values.empty() ? nullptr : &reference_values);
    if (!o.irradiance_points.empty()) {
      std::ofstream out(products_directory + "/irradiance/" + name + ".csv");
      out << irradiance_table_csv(map, &scene, rule, emitted, o.irradiance_points);
      if (!out) throw InputError(products_directory + "/irradiance/" + name + ".csv: cannot write");
    }
    if (o.render)
      render_map_png(scene, map, std::max(kMinDensityNeighbours, neighbours_for(rule, emitted)), o.render_irradiance,
                     products_directory + "/render/" + name + ".png", products_directory + "/render/" + name + ".pfm");
  }
}

std::vector<CellSummary> measure_whole_scene_maps(const Scenario& scenario, const std::string& scratch_directory,
                                                  const std::string& products_directory) {
  if (scenario.cycle.traffic != "physical" || scenario.physical.wire_format != "float")
    throw std::logic_error("measure_whole_scene_maps: " + scenario.name + " is not physical with the float format");
  const Scene scene = load_scene(scenario.physical.scene_file);
  std::filesystem::create_directories(raw_map_directory(scratch_directory));
  std::vector<CellSummary> cells;
  for (const std::int64_t photons : scenario.photons) {
    const std::string raw = raw_map_directory(scratch_directory) + "/cell" + std::to_string(cells.size()) + ".hits";
    write_photon_map(trace_whole_scene_map(scene, std::uint32_t(photons), scenario.physical.seed,
                                           std::uint32_t(scenario.cycle.frames - 1), scenario.cycle.bounce_limit),
                     raw);
    CellSummary c;
    c.machines = scenario.machines.front();
    c.photons = photons;
    cells.push_back(c);
  }
  make_map_products(scenario, scratch_directory, products_directory, cells);
  return cells;
}

}  // namespace gisim
