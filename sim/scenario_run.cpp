#include "scenario_run.hpp"

#include "json_reader.hpp"
#include "result_folder.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

namespace gisim {

namespace {

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw InputError(path + ": cannot write result file");
}

nlohmann::ordered_json stats_json(const PaperTable& errors) {
  nlohmann::ordered_json j;
  for (auto [name, rows] : {std::pair{"all", RowSet::All}, std::pair{"odd_rows_held_out", RowSet::Odd},
                            std::pair{"even_rows_fitted", RowSet::Even}}) {
    const auto s = error_stats(errors, rows);
    j[name] = {{"cells", s.cells}, {"median_abs_rel_error", s.median}, {"p90_abs_rel_error", s.p90},
               {"max_abs_rel_error", s.max}};
  }
  return j;
}

}  // namespace

ScenarioResult run_scenario(const Scenario& scenario, Backend backend, const std::string& scratch_directory,
                            const ProgressCallback& progress, const MpichLaunch& mpich) {
  ScenarioResult r;
  const LaunchResult launch =
      launch_cycle(scenario.run_plan(), scenario.platform, scratch_directory, backend, progress, mpich);
  r.frames = launch.frames;
  r.launch_wall_s = launch.wall_s;
  r.cells = summarise_cells(r.frames);
  PaperTable grid;
  grid.photons = scenario.photons;
  grid.machines = scenario.machines;
  grid.values.assign(grid.photons.size(), std::vector<double>(grid.machines.size(), 0.0));
  r.simulated_fps = table_from_cells(r.cells, grid, TableMetric::Fps);
  r.simulated_ms = table_from_cells(r.cells, grid, TableMetric::MeanMs);
  std::ostringstream md;
  // The paper's table beside the simulated one, on the paper's grid.
  auto compare = [&](const std::string& paper_file, TableMetric metric, const std::string& title, int decimals,
                     std::optional<PaperTable>& paper, PaperTable& simulated) {
    paper = load_paper_table(paper_file);
    simulated = table_from_cells(r.cells, *paper, metric);
    md << side_by_side_markdown(*paper, simulated, title + ", bounce depth " + std::to_string(scenario.cycle.bounce_limit),
                                decimals);
  };
  if (!scenario.compare_table5.empty()) {
    compare(scenario.compare_table5, TableMetric::Fps, "Table 5: frames per second (simulated clock)", 2, r.paper_fps,
            r.simulated_fps);
    md << "\n";
  }
  if (!scenario.compare_table6.empty())
    compare(scenario.compare_table6, TableMetric::MeanMs, "Table 6: mean time per frame, ms (simulated clock)", 0,
            r.paper_ms, r.simulated_ms);
  r.comparison_markdown = md.str();
  return r;
}

void write_scenario_results(const Scenario& scenario, const ScenarioResult& r, Backend backend,
                            const std::string& directory) {
  namespace fs = std::filesystem;
  const std::string partial = directory + ".partial";
  make_gisim_folder(partial);

  {
    std::ofstream frames(partial + "/frames.jsonl");
    for (const auto& f : r.frames) frames << to_json(f, false).dump() << "\n";
  }
  write_text(partial + "/cells.csv", cells_csv(r.cells));
  if (scenario.cycle.traffic == "physical") write_text(partial + "/physical_cells.csv", physical_cells_csv(r.frames));

  nlohmann::ordered_json summary;
  summary["scenario"] = scenario.name;
  summary["scenario_file"] = scenario.file;
  summary["platform_file"] = scenario.platform.file;
  summary["backend"] = backend == Backend::Smpi ? "smpi" : "mpich";
  summary["clock"] = r.cells.empty() ? "" : r.cells.front().clock;
  summary["cells"] = r.cells.size();
  summary["frames_per_cell"] = scenario.cycle.frames;
  double clock_total = 0, wall_total = 0;
  for (const auto& c : r.cells) {
    clock_total += c.clock_total_s;
    wall_total += c.wall_total_s;
  }
  summary["frames_clock_total_s"] = clock_total;
  // Wall-clock figures change run to run, so they live apart from the reproducible results.
  nlohmann::ordered_json wall;
  wall["clock"] = "wall";
  wall["launch_wall_s"] = r.launch_wall_s;
  wall["frames_wall_total_s"] = wall_total;
  wall["wall_s_per_frame"] = r.frames.empty() ? 0.0 : wall_total / double(r.frames.size());
  write_text(partial + "/wall_clock.json", wall.dump(2) + "\n");
  write_text(partial + "/cells_wall.csv", cells_wall_csv(r.cells));
  // The sweep in the paper's layout (photons down, machines across), compared or not.
  write_text(partial + "/table5_fps.csv", paper_table_csv(r.simulated_fps, 2));
  write_text(partial + "/table6_ms.csv", paper_table_csv(r.simulated_ms, 1));
  if (r.paper_fps) {
    const PaperTable e = relative_error(r.simulated_fps, *r.paper_fps);
    write_text(partial + "/table5_fps_error.csv", paper_table_csv(e, 4));
    summary["table5_fps"] = stats_json(e);
  }
  if (r.paper_ms) {
    const PaperTable e = relative_error(r.simulated_ms, *r.paper_ms);
    write_text(partial + "/table6_ms_error.csv", paper_table_csv(e, 4));
    summary["table6_ms"] = stats_json(e);
  }
  if (!r.comparison_markdown.empty()) write_text(partial + "/comparison.md", r.comparison_markdown);
  write_text(partial + "/summary.json", summary.dump(2) + "\n");

  publish_gisim_folder(partial, directory);
}

}  // namespace gisim
