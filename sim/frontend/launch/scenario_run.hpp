#pragma once
// Runs a scenario end to end: plan, launch, summarise, compare with the paper, write results.
#include "frontend/analysis/cell_summary.hpp"
#include "frontend/analysis/paper_table.hpp"
#include "frontend/input/scenario.hpp"
#include "frontend/launch/launcher.hpp"

#include <optional>
#include <ostream>
#include <string>

namespace gisim {

struct ScenarioResult {
  std::vector<FrameRecord> frames;
  std::vector<CellSummary> cells;
  double launch_wall_s = 0.0;
  SmpiOptions smpirun_cfg;                        // smpirun's --cfg options as run (empty for MPICH)
  std::optional<SmpiAllocator> smpi_allocator;    // the launch's (LaunchResult); none for MPICH and merges
  PaperTable simulated_fps, simulated_ms;         // the sweep in the paper's table layout
  std::optional<PaperTable> paper_fps, paper_ms;  // the paper's tables, when compared
  std::string comparison_markdown;                // empty when the scenario compares with nothing
  std::string map_products_directory;             // photon_maps/, irradiance/, render/ to publish; empty: none
  std::vector<std::string> warnings;              // run_warnings.hpp, each with its figure
  // Files the launch left in the scratch folder that go into the results folder under their own
  // names: trace.json (--trace), SimGrid's Paje trace (tracing:yes).
  std::vector<std::string> traces;
};

// Runs the scenario; the MPI work directory is `scratch_directory`. `options.smpi` is the
// user's (command line) smpirun options, applied over the scenario's; `options.trace` the cell and
// frames to trace (trace.json), if any.
ScenarioResult run_scenario(const Scenario& scenario, Backend backend, const std::string& scratch_directory,
                            const ProgressCallback& progress = {}, const LaunchOptions& options = {});

// Everything run_scenario derives from the frame records of all the scenario's cells (in the
// scenario's cell order): what `gisim merge` calls on the records of joined shards.
// `map_scratch_directory`: where the launch left the cells' photon maps (maps/cellN.hits), when the
// scenario measures accuracy or writes map products; empty otherwise.
ScenarioResult summarise_scenario(const Scenario& scenario, std::vector<FrameRecord> frames, double launch_wall_s,
                                  SmpiOptions smpirun_cfg, const std::string& map_scratch_directory = "");

// Writes every result file into `directory` atomically: all files go to a sibling
// "<directory>.partial" first, which replaces `directory` only once complete. The CSVs first, then
// the plots and report.html (frontend/launch/plot_module.hpp). Returns the one line to show when
// the plots could not be drawn, else "".
std::string write_scenario_results(const Scenario& scenario, const ScenarioResult& result, Backend backend,
                                   const std::string& directory);

// After an interrupt: the completed cells' records and per-cell tables in "<directory>.partial",
// which says in summary.json ("partial": true, cells_completed, cells_planned) and in PARTIAL.md
// that it is incomplete; `directory` itself is not touched. Returns the folder written.
std::string write_partial_results(const Scenario& scenario, const LaunchStopped& stop, Backend backend,
                                  const std::string& directory);

}  // namespace gisim
