#pragma once
// Runs a scenario end to end: plan, launch, summarise, compare with the paper, write results.
#include "cell_summary.hpp"
#include "launcher.hpp"
#include "paper_table.hpp"
#include "scenario.hpp"

#include <optional>
#include <ostream>
#include <string>

namespace gisim {

struct ScenarioResult {
  std::vector<FrameRecord> frames;
  std::vector<CellSummary> cells;
  double launch_wall_s = 0.0;
  PaperTable simulated_fps, simulated_ms;      // the sweep in the paper's table layout
  std::optional<PaperTable> paper_fps, paper_ms;  // the paper's tables, when compared
  std::string comparison_markdown;  // empty when the scenario compares with nothing
};

// Runs the scenario; the MPI work directory is `scratch_directory`.
ScenarioResult run_scenario(const Scenario& scenario, Backend backend, const std::string& scratch_directory,
                            const ProgressCallback& progress = {}, const MpichLaunch& mpich = {});

// Writes every result file into `directory` atomically: all files go to a sibling
// "<directory>.partial" first, which replaces `directory` only once complete.
void write_scenario_results(const Scenario& scenario, const ScenarioResult& result, Backend backend,
                            const std::string& directory);

}  // namespace gisim
