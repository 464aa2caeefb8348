// Each shipped scenario on its corner cells (fewest and most slaves x fewest and most photons)
// reproduces its expected cells.csv and physical_cells.csv in tests/golden/corner_cells/.
// The full sweeps, as shipped, reproduce tests/golden/full_sweep/ (tag [slow], ctest label "slow":
// `./test.sh --all` and CI run them with the rest, `./test.sh --slow` alone), and so do the corner
// cells that take over about 5 s of wall clock.
// The design scenarios, scenarios/designs/*.json, are the same tests, their expected files under
// designs/ in both folders; their list is generated from that folder (design_scenarios.hpp, written
// by tests/CMakeLists.txt), so a scenario added there gets its entries at the next build.
// Regenerate after an intended model change with tools/update_golden.sh, and say why in the commit.
#include <catch2/catch.hpp>

#include "analytic_accuracy_check.hpp"
#include "design_scenarios.hpp"
#include "shipped_scenario_check.hpp"

#include "sim_test_support.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <set>
#include <sstream>

using namespace gisim::test;

namespace {
// Corner cells that take over about 5 s of wall clock run with the slow entries, beside their full
// sweep. The 1M-triangle scene's take 5-7 s (reading, binning and building the scene in two processes).
const char* corner_cells_tags(const std::string& name) {
  static const std::set<std::string> slow{"physical_big_scene_gigabit"};
  return slow.count(name) ? "[slow]" : "";
}

// Every scenario, top level and design, by the name its entries and expected files go by.
std::vector<std::string> every_scenario_name() {
  std::vector<std::string> names = shipped_scenario_names();
  for (const auto& name : design_scenario_names()) names.push_back(name);
  return names;
}
}  // namespace

// An analytic scenario's entry also checks its accuracy on the same run (analytic_accuracy_check.hpp).
#define GISIM_CORNER_CELLS_TEST(name)                                                     \
  TEST_CASE("shipped scenario " #name " on its corner cells", corner_cells_tags(#name)) { \
    const ShippedRun run = check_shipped_scenario(#name, SweepExtent::CornerCells);       \
    if (has_accuracy_bound(#name)) check_analytic_accuracy(#name, run);                   \
  }
GISIM_SHIPPED_SCENARIOS(GISIM_CORNER_CELLS_TEST)

#define GISIM_FULL_SWEEP_TEST(name)                               \
  TEST_CASE("shipped scenario " #name ", full sweep", "[slow]") { \
    check_shipped_scenario(#name, SweepExtent::FullSweep);        \
  }
GISIM_SHIPPED_SCENARIOS(GISIM_FULL_SWEEP_TEST)

// A design scenario's entries name it by its path under scenarios/. Their names hold no ',' (which
// splits a name given on the command line): "on its full sweep", not the top level's ", full sweep".
#define GISIM_DESIGN_CORNER_CELLS_TEST(stem)                                                                 \
  TEST_CASE("shipped scenario designs/" #stem " on its corner cells", corner_cells_tags("designs/" #stem)) { \
    check_shipped_scenario("designs/" #stem, SweepExtent::CornerCells);                                      \
  }
GISIM_DESIGN_SCENARIOS(GISIM_DESIGN_CORNER_CELLS_TEST)

#define GISIM_DESIGN_FULL_SWEEP_TEST(stem)                                      \
  TEST_CASE("shipped scenario designs/" #stem " on its full sweep", "[slow]") { \
    check_shipped_scenario("designs/" #stem, SweepExtent::FullSweep);           \
  }
GISIM_DESIGN_SCENARIOS(GISIM_DESIGN_FULL_SWEEP_TEST)

TEST_CASE("every shipped scenario has its entries and its expected outputs") {
#define GISIM_NAME_STRING(name) #name,
  const std::vector<std::string> tested{GISIM_SHIPPED_SCENARIOS(GISIM_NAME_STRING)};
  CHECK(shipped_scenario_names() == tested);
  // The design list was generated from scenarios/designs/ when the build was configured: a scenario
  // added or removed since shows here until the next build (which re-runs CMake and makes its entries).
#define GISIM_DESIGN_NAME_STRING(stem) "designs/" #stem,
  const std::vector<std::string> built{GISIM_DESIGN_SCENARIOS(GISIM_DESIGN_NAME_STRING)};
  CHECK(design_scenario_names() == built);
  CHECK(design_scenario_names().size() >= 9);
  for (const auto& name : every_scenario_name())
    for (auto extent : {SweepExtent::CornerCells, SweepExtent::FullSweep}) {
      INFO(name);
      const std::string stem = golden_directory(extent) + "/" + name;
      if (refused_on_purpose(name)) {
        CHECK(std::filesystem::exists(stem + ".refusal.txt"));
        continue;
      }
      CHECK(std::filesystem::exists(stem + ".cells.csv"));
      if (runs_physical_traffic(name)) CHECK(std::filesystem::exists(stem + ".physical_cells.csv"));
    }
}

TEST_CASE("no shipped scenario names an output folder: a run writes under the folder it is run from") {
  // Without an output key a run writes ./results/runs/NAME under the folder it is run from; a key
  // pointing up out of scenarios/ would write into a clone's committed results, or under PREFIX.
  int scenarios = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(source_path("scenarios"))) {
    if (e.path().extension() != ".json" || e.path().parent_path().filename() == "scenes") continue;
    const auto j = nlohmann::json::parse(read_file(e.path().string()));
    if (!j.is_object() || !j.contains("cycle")) continue;  // not a scenario (a table, a device)
    ++scenarios;
    INFO(e.path().string());
    CHECK_FALSE(j.contains("output"));
  }
  CHECK(scenarios > 20);
}

TEST_CASE("each corner cell's expected row is the full sweep's row for that cell") {
  // Cells are independent, so the fast suite's expectations are the slow suite's, cell for cell
  // (up to the last bits a cell takes from the clock it started at: golden_tolerance).
  for (const auto& name : every_scenario_name())
    for (const std::string file : {"cells.csv", "physical_cells.csv"}) {
      const std::string corner = golden_directory(SweepExtent::CornerCells) + "/" + name + "." + file;
      if (!std::filesystem::exists(corner)) continue;
      INFO(corner);
      const auto corner_rows = csv_rows(read_file(corner));
      const auto full_rows = csv_rows(read_file(golden_directory(SweepExtent::FullSweep) + "/" + name + "." + file));
      REQUIRE(corner_rows.size() >= 2);  // the header and at least one cell
      REQUIRE(full_rows.size() >= corner_rows.size());
      CHECK(corner_rows[0] == full_rows[0]);
      for (std::size_t i = 1; i < corner_rows.size(); ++i) {
        const auto& row = corner_rows[i];
        INFO(row[0] << " machines x " << row[1] << " photons");
        const auto same_cell = std::find_if(full_rows.begin() + 1, full_rows.end(), [&](const auto& r) {
          return r.size() >= 2 && r[0] == row[0] && r[1] == row[1];
        });
        REQUIRE(same_cell != full_rows.end());
        check_row_matches(full_rows[0], *same_cell, row, golden_tolerance(file));
      }
    }
  // A refusal comes before any cell: the same whatever the cells.
  for (const auto& name : every_scenario_name()) {
    if (!refused_on_purpose(name)) continue;
    INFO(name);
    CHECK(read_file(golden_directory(SweepExtent::CornerCells) + "/" + name + ".refusal.txt") ==
          read_file(golden_directory(SweepExtent::FullSweep) + "/" + name + ".refusal.txt"));
  }
}
