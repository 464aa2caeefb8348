#pragma once
// Every shipped scenario is also a regression test (SimGrid's examples ship their expected output):
// run it through the gisim binary and compare its result files with tests/golden/.
//   corner cells: the fewest and most slaves x the fewest and most photons (fast suite);
//   full sweep:   every cell, as shipped (ctest label "slow").
// A scenario's name is its path under scenarios/ without ".json" ("paper_vm_sweep",
// "designs/peer_to_peer_cornell_spheres_gigabit"); its expected files are at the same path under
// tests/golden/corner_cells/ and tests/golden/full_sweep/.
// GISIM_UPDATE_GOLDEN=1 writes the expected files instead (tools/update_golden.sh).
#include <string>
#include <vector>

// The top-level shipped scenarios, one ctest entry each (so ctest -j runs them side by side); a test
// checks that this list is exactly scenarios/*.json. The design scenarios' list, GISIM_DESIGN_SCENARIOS,
// is generated from scenarios/designs/*.json by tests/CMakeLists.txt (design_scenarios.hpp).
// One line per group of names (clang-format would stair-step the continuation lines).
// clang-format off
#define GISIM_SHIPPED_SCENARIOS(X)                                                                    \
  X(analytic_area_light) X(analytic_caustic) X(analytic_glass_slab) X(analytic_mirror_ceiling)       \
  X(analytic_point_plane) X(analytic_sphere_furnace)                                                 \
  X(paper_gigabit_sweep) X(paper_vm_sweep) X(physical_big_scene_gigabit) X(physical_cornell_gigabit) \
  X(physical_cornell_spheres_gigabit) X(physical_cornell_spheres_vm) X(physical_cornell_vm)          \
  X(physical_specular_room_gigabit) X(physical_specular_room_vm)
// clang-format on

namespace gisim::test {

enum class SweepExtent { CornerCells, FullSweep };

// The stems of scenarios/*.json, sorted.
std::vector<std::string> shipped_scenario_names();

// "designs/" + the stem of each scenarios/designs/*.json, sorted: read from the folder when called,
// so that a test can compare it with the list the build generated.
std::vector<std::string> design_scenario_names();

// Whether scenario `name` runs physical traffic (cycle.traffic), and so writes physical_cells.csv:
// read from its JSON, without loading its scene.
bool runs_physical_traffic(const std::string& name);

// A scenario that gisim refuses on purpose says so in its name ("_limited_", as test_designs.cpp
// reads it): its expected output is the refusal, NAME.refusal.txt (exit 2 and the message), not cells.
bool refused_on_purpose(const std::string& name);

// tests/golden/corner_cells/ or tests/golden/full_sweep/.
std::string golden_directory(SweepExtent extent);

// Writes the corner-cell version of `scenario_file` to `out_file` (no comparison with the paper,
// no output key; paths made absolute so it runs from anywhere).
void write_corner_cell_scenario(const std::string& scenario_file, const std::string& out_file);

// A CSV's rows split at commas (the golden tables quote nothing).
std::vector<std::vector<std::string>> csv_rows(const std::string& text);

// Simulated figures are deterministic, but a cell's last bits depend on the SimGrid clock it
// started at, i.e. on the cells run before it: expected and actual numbers match within the
// tolerance of the 9 (cells.csv) and 6 (physical_cells.csv) significant digits these tables were
// first written with, text exactly.
double golden_tolerance(const std::string& file);  // "cells.csv" or "physical_cells.csv"
void check_row_matches(const std::vector<std::string>& header, const std::vector<std::string>& expected,
                       const std::vector<std::string>& actual, double relative_tolerance);

// What a checked run left: its results folder and what gisim printed.
struct ShippedRun {
  std::string results_dir;
  std::string output;
};

// Runs scenario `name` at `extent` in a scratch folder and checks (Catch2 assertions) that
// cells.csv and, for physical traffic, physical_cells.csv match the expected files; for a scenario
// refused on purpose, that gisim exits 2 with the expected message. The run is returned so that a
// test can check more of it without running it again.
ShippedRun check_shipped_scenario(const std::string& name, SweepExtent extent);

}  // namespace gisim::test
