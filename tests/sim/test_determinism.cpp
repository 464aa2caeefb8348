// The same scenario and seed give the same result files, byte for byte (design principle 2):
// a physical scenario on its corner cells in the fast suite, the default job's full sweep as [slow].
#include <catch2/catch.hpp>

#include "shipped_scenario_check.hpp"
#include "sim_test_support.hpp"

#include <filesystem>

using namespace gisim;

namespace {

void check_two_runs_identical(const std::string& name, const std::string& scenario, std::size_t min_files) {
  const std::string dir = test::scratch_directory(name);
  for (const char* run : {"a", "b"}) {
    const auto r = test::run_command(test::gisim_binary() + " run " + scenario + " --output " + dir + "/" + run);
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
  }
  std::size_t compared = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir + "/a")) {
    const std::string file = entry.path().filename().string();
    if (file == "wall_clock.json" || file == "cells_wall.csv") continue;  // wall-clock figures differ by nature
    INFO(file);
    CHECK(test::read_file(entry.path().string()) == test::read_file(dir + "/b/" + file));
    ++compared;
  }
  CHECK(compared >= min_files);
}

}  // namespace

TEST_CASE("running a physical scenario on its corner cells twice gives byte-identical results") {
  const std::string dir = test::scratch_directory("determinism_corner_cells");
  const std::string scenario = dir + "/physical_cornell_spheres_vm.json";
  test::write_corner_cell_scenario(test::source_path("scenarios/physical_cornell_spheres_vm.json"), scenario);
  check_two_runs_identical("determinism_corner_cells_runs", scenario, 6);
}

TEST_CASE("running the default job's full sweep twice gives byte-identical results", "[slow]") {
  check_two_runs_identical("determinism_full_sweep", test::source_path("scenarios/paper_vm_sweep.json"), 8);
}
