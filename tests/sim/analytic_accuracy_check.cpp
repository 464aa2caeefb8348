#include "analytic_accuracy_check.hpp"

#include "common/photon_map_file.hpp"
#include "sim_test_support.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>

namespace gisim::test {

bool has_accuracy_bound(const std::string& scenario_name) {
  for (const char* bounded : {"analytic_point_plane", "analytic_area_light", "analytic_sphere_furnace",
                              "analytic_mirror_ceiling", "analytic_glass_slab"})
    if (scenario_name == bounded) return true;
  return false;
}

void check_analytic_accuracy(const std::string& name, const ShippedRun& run) {
  // k = 50: one estimate's relative sd is 1/sqrt(48) = 0.144; 0.2 leaves room for a bias of 0.14 RMS
  // (curvature of E over the gather disc), which these scenes stay well below at 40,000 photons.
  INFO(name);
  INFO(run.output);
  CHECK(run.output.find("rms_rel_err") != std::string::npos);  // printed beside the frame time
  // a second slave only adds hand-offs on these one-surface scenes: the run says so, with the figures
  if (name == "analytic_point_plane") CHECK(run.output.find("2 slaves take") != std::string::npos);
  const auto cells = csv_table(read_file(run.results_dir + "/cells.csv"));
  REQUIRE(cells.size() == 4u);
  int bounded_cells = 0;
  for (const auto& c : cells) {
    INFO("cell " << c.at("machines") << " x " << c.at("photons") << ": rms " << c.at("rms_rel_error") << " bias "
                 << c.at("bias"));
    CHECK(c.at("reference") != "none");
    CHECK(std::stoi(c.at("accuracy_points")) >= 81);
    if (c.at("photons") == "40000") {
      ++bounded_cells;
      CHECK(std::stod(c.at("rms_rel_error")) < 0.2);
      CHECK(std::fabs(std::stod(c.at("bias"))) < 0.06);
    }
  }
  CHECK(bounded_cells == 2);
  const std::string summary = read_file(run.results_dir + "/summary.json");
  CHECK(summary.find("\"rms_rel_error\"") != std::string::npos);
  for (int cell = 0; cell < 4; ++cell) {
    CHECK(std::filesystem::exists(run.results_dir + "/photon_maps/cell" + std::to_string(cell) + ".hits"));
    CHECK(std::filesystem::exists(run.results_dir + "/render/cell" + std::to_string(cell) + ".png"));
  }
  // float maps: 1 slave (cell 0) and 2 slaves (cell 2) at 10,000 photons give the same bytes
  CHECK(read_file(run.results_dir + "/photon_maps/cell0.hits") ==
        read_file(run.results_dir + "/photon_maps/cell2.hits"));
  CHECK(read_photon_map_file(run.results_dir + "/photon_maps/cell1.hits").emitted == 40000u);
}

}  // namespace gisim::test
