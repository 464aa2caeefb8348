// Each shipped scenario on its corner cells (fewest and most slaves x fewest and most photons)
// reproduces its expected cells.csv and physical_cells.csv in tests/golden/corner_cells/.
// The full sweeps, as shipped, reproduce tests/golden/full_sweep/ (tag [slow], ctest label "slow":
// `./test.sh --all` and CI run them with the rest, `./test.sh --slow` alone), and so do the 1M-triangle
// scene's corner cells.
// Regenerate after an intended model change with tools/update_golden.sh, and say why in the commit.
#include <catch2/catch.hpp>

#include "analytic_accuracy_check.hpp"
#include "shipped_scenario_check.hpp"

#include "sim_test_support.hpp"

#include <algorithm>
#include <filesystem>
#include <sstream>

using namespace gisim::test;

namespace {
// The 1M-triangle scene's corner cells take 5-7 s of wall clock (reading, binning and building the
// scene in two processes): they run with the slow entries, beside its full sweep.
const char* corner_cells_tags(const std::string& name) { return name == "physical_big_scene_gigabit" ? "[slow]" : ""; }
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

TEST_CASE("every shipped scenario has its entries and its expected outputs") {
#define GISIM_NAME_STRING(name) #name,
  const std::vector<std::string> tested{GISIM_SHIPPED_SCENARIOS(GISIM_NAME_STRING)};
  CHECK(shipped_scenario_names() == tested);
  for (const auto& name : shipped_scenario_names())
    for (auto extent : {SweepExtent::CornerCells, SweepExtent::FullSweep}) {
      INFO(name);
      CHECK(std::filesystem::exists(golden_directory(extent) + "/" + name + ".cells.csv"));
    }
}

TEST_CASE("each corner cell's expected row is the full sweep's row for that cell") {
  // Cells are independent, so the fast suite's expectations are the slow suite's, cell for cell
  // (up to the last bits a cell takes from the clock it started at: golden_tolerance).
  for (const auto& name : shipped_scenario_names())
    for (const std::string file : {"cells.csv", "physical_cells.csv"}) {
      const std::string corner = golden_directory(SweepExtent::CornerCells) + "/" + name + "." + file;
      if (!std::filesystem::exists(corner)) continue;
      INFO(corner);
      const auto corner_rows = csv_rows(read_file(corner));
      const auto full_rows = csv_rows(read_file(golden_directory(SweepExtent::FullSweep) + "/" + name + "." + file));
      REQUIRE(corner_rows.size() >= 3);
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
}
