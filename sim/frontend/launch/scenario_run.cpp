#include "frontend/launch/scenario_run.hpp"

#include "common/write_failure.hpp"
#include "frontend/analysis/chrome_trace.hpp"
#include "frontend/analysis/map_products.hpp"
#include "frontend/analysis/run_warnings.hpp"
#include "frontend/analysis/scaling_analysis.hpp"
#include "frontend/input/result_folder.hpp"
#include "frontend/launch/grouped_launch.hpp"
#include "frontend/launch/plot_module.hpp"
#include "json_reader.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

namespace gisim {

namespace {

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  out.flush();
  if (!out) throw_write_failure(path, "result file");
}

nlohmann::ordered_json stats_json(const PaperTable& errors) {
  nlohmann::ordered_json j;
  for (auto [name, rows] : {std::pair{"all", RowSet::All}, std::pair{"odd_rows_held_out", RowSet::Odd},
                            std::pair{"even_rows_fitted", RowSet::Even}}) {
    const auto s = error_stats(errors, rows);
    j[name] = {{"cells", s.cells},
               {"median_abs_rel_error", s.median},
               {"p90_abs_rel_error", s.p90},
               {"max_abs_rel_error", s.max}};
  }
  return j;
}

ReportFacts report_facts(const Scenario& scenario, const ScenarioResult& r, Backend backend) {
  return {scenario.name, scenario.file, scenario.platform.file, backend == Backend::Smpi ? "smpi" : "mpich", r.cells,
          r.warnings,    false};
}

}  // namespace

ScenarioResult run_scenario(const Scenario& scenario, Backend backend, const std::string& scratch_directory,
                            const ProgressCallback& progress, const LaunchOptions& options) {
  namespace fs = std::filesystem;
  LaunchOptions launch_options = options;
  launch_options.smpi = with_paje_trace_file(merge_smpi_options(scenario.smpi, options.smpi));
  RunPlan plan = scenario.run_plan();
  const std::string fragments = fs::absolute(scratch_directory + "/trace").string();
  if (options.trace.cell >= 0) {
    plan.trace = options.trace;
    plan.trace.directory = fragments;
    fs::create_directories(fragments);
  }
  const bool maps = scenario.cycle.traffic == "physical" && (scenario.accuracy || scenario.outputs.any());
  if (maps) {
    // absolute: the cycle program runs inside the work folder
    plan.physical.photon_map_directory = std::filesystem::absolute(raw_map_directory(scratch_directory)).string();
    std::filesystem::create_directories(plan.physical.photon_map_directory);
  }
  std::vector<std::size_t> ids(plan.cells.size());
  for (std::size_t k = 0; k < ids.size(); ++k) ids[k] = k;
  LaunchResult launch =
      launch_per_slave_count(plan, ids, scenario.platform, scratch_directory, backend, progress, launch_options);
  ScenarioResult result = summarise_scenario(scenario, std::move(launch.frames), launch.wall_s,
                                             std::move(launch.smpirun_cfg), maps ? scratch_directory : std::string());
  result.smpi_allocator = launch.smpi_allocator;
  if (plan.trace.cell >= 0) {
    const Cell& cell = plan.cells[std::size_t(plan.trace.cell)];
    const ChromeTraceFacts facts{result.cells.empty() ? "" : result.cells.front().clock,
                                 scenario.name,
                                 backend == Backend::Smpi ? "smpi" : "mpich",
                                 plan.trace.cell,
                                 cell.machines,
                                 cell.photons,
                                 plan.trace.frames};
    const std::string path = scratch_directory + "/trace.json";
    write_text(path, chrome_trace_json(read_trace_fragments(fragments, cell.machines + 1), facts));
    result.traces.push_back(path);
  }
  const std::string paje = paje_trace_file(launch_options.smpi);
  if (!paje.empty()) {
    if (!fs::exists(scratch_directory + "/" + paje))
      throw std::runtime_error(scratch_directory + "/" + paje + ": SimGrid wrote no Paje trace (tracing:yes)");
    result.traces.push_back(scratch_directory + "/" + paje);
  }
  return result;
}

ScenarioResult summarise_scenario(const Scenario& scenario, std::vector<FrameRecord> frames, double launch_wall_s,
                                  SmpiOptions smpirun_cfg, const std::string& map_scratch_directory) {
  ScenarioResult r;
  r.frames = std::move(frames);
  r.launch_wall_s = launch_wall_s;
  r.smpirun_cfg = std::move(smpirun_cfg);
  r.cells = summarise_cells(r.frames);
  if (!map_scratch_directory.empty()) {
    r.map_products_directory = map_scratch_directory + "/products";
    make_map_products(scenario, map_scratch_directory, r.map_products_directory, r.cells);
  }
  r.warnings = scenario.warnings;  // what validate warned about, before what the run itself found
  if (scenario.cycle.traffic == "physical") {
    const auto found = run_warnings(r.cells, r.frames, scenario.cycle.bounce_limit);
    r.warnings.insert(r.warnings.end(), found.begin(), found.end());
  }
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
    md << side_by_side_markdown(*paper, simulated,
                                title + ", bounce depth " + std::to_string(scenario.cycle.bounce_limit), decimals);
  };
  // The clock the frame records were taken on: simulated (SMPI) or wall (MPICH).
  const std::string clock = " (" + (r.cells.empty() ? std::string("simulated") : r.cells.front().clock) + " clock)";
  if (!scenario.compare_table5.empty()) {
    compare(scenario.compare_table5, TableMetric::Fps, "Table 5: frames per second" + clock, 2, r.paper_fps,
            r.simulated_fps);
    md << "\n";
  }
  if (!scenario.compare_table6.empty())
    compare(scenario.compare_table6, TableMetric::MeanMs, "Table 6: mean time per frame, ms" + clock, 0, r.paper_ms,
            r.simulated_ms);
  r.comparison_markdown = md.str();
  return r;
}

namespace {

// The files every result folder has, complete or partial: the frame records, the per-cell tables
// and the wall-clock figures. Returns summary.json's common part, for the caller to complete.
nlohmann::ordered_json write_cell_files(const Scenario& scenario, const ScenarioResult& r, Backend backend,
                                        const std::string& partial) {
  {
    std::ofstream frames(partial + "/frames.jsonl");
    for (const auto& f : r.frames) frames << to_json(f, false).dump() << "\n";
  }
  write_text(partial + "/cells.csv", cells_csv(r.cells));
  if (traffic_uses_scene(scenario.cycle.traffic))
    write_text(partial + "/physical_cells.csv", physical_cells_csv(r.frames));

  nlohmann::ordered_json summary;
  summary["scenario"] = scenario.name;
  summary["scenario_file"] = scenario.file;
  summary["platform_file"] = scenario.platform.file;
  summary["backend"] = backend == Backend::Smpi ? "smpi" : "mpich";
  summary["clock"] = r.cells.empty() ? "" : r.cells.front().clock;
  summary["cells"] = r.cells.size();
  summary["frames_per_cell"] = scenario.cycle.frames;
  for (const auto& o : r.smpirun_cfg) summary["smpirun_cfg"][o.key] = o.value;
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
  if (const auto& a = r.smpi_allocator)
    wall["smpi_allocator"] = {{"name", a->name}, {"library", a->library}, {"why", a->why}};
  write_text(partial + "/wall_clock.json", wall.dump(2) + "\n");
  write_text(partial + "/cells_wall.csv", cells_wall_csv(r.cells));
  return summary;
}

}  // namespace

std::string write_scenario_results(const Scenario& scenario, const ScenarioResult& r, Backend backend,
                                   const std::string& directory) {
  namespace fs = std::filesystem;
  const std::string partial = directory + ".partial";
  make_gisim_folder(partial);
  nlohmann::ordered_json summary = write_cell_files(scenario, r, backend, partial);
  // The sweep in the paper's layout (photons down, machines across), compared or not.
  const bool compared = !scenario.compare_table5.empty() || !scenario.compare_table6.empty();
  const SweepTableNames tables =
      sweep_table_names(scenario.cycle.traffic, compared, scenario.machines, scenario.photons);
  write_text(partial + "/" + tables.fps, paper_table_csv(r.simulated_fps));
  write_text(partial + "/" + tables.mean_frame_ms, paper_table_csv(r.simulated_ms));
  if (r.paper_fps) {
    const PaperTable e = relative_error(r.simulated_fps, *r.paper_fps);
    write_text(partial + "/table5_fps_error.csv", paper_table_csv(e));
    summary["table5_fps"] = stats_json(e);
  }
  if (r.paper_ms) {
    const PaperTable e = relative_error(r.simulated_ms, *r.paper_ms);
    write_text(partial + "/table6_ms_error.csv", paper_table_csv(e));
    summary["table6_ms"] = stats_json(e);
  }
  if (!r.comparison_markdown.empty()) write_text(partial + "/comparison.md", r.comparison_markdown);
  bool any_accuracy = false;
  nlohmann::ordered_json accuracy = nlohmann::ordered_json::array();
  for (const auto& c : r.cells) {
    if (!c.accuracy) continue;
    any_accuracy = true;
    const auto& a = *c.accuracy;
    accuracy.push_back({{"machines", c.machines},
                        {"photons", c.photons},
                        {"mean_frame_ms", c.mean_ms},
                        {"clock", c.clock},
                        {"reference", a.reference},
                        {"density_rule", a.density_rule},
                        {"k", a.k},
                        {"points", a.points},
                        {"rms_rel_error", a.rms_rel_error},
                        {"bias", a.bias_known ? nlohmann::ordered_json(a.bias) : nlohmann::ordered_json()},
                        {"mean_knn_radius", a.mean_radius},
                        {"coincident_estimates", a.coincident_estimates},
                        {"edge_points", a.edge_points}});
  }
  if (any_accuracy) summary["accuracy"] = accuracy;
  if (!r.warnings.empty()) {
    summary["warnings"] = r.warnings;
    for (const auto& g : group_warnings(r.warnings))
      summary["warning_groups"].push_back({{"count", g.count}, {"first", g.first}});
  }
  for (const auto& trace : r.traces) fs::rename(trace, partial + "/" + fs::path(trace).filename().string());
  if (!r.map_products_directory.empty())
    for (const auto& entry : fs::directory_iterator(r.map_products_directory))
      if (!fs::is_empty(entry.path())) fs::rename(entry.path(), partial + "/" + entry.path().filename().string());
  // Speedup, efficiency, optimum slave count and serial fractions of the sweep.
  const ScalingAnalysis scaling = analyse_scaling(r.cells);
  write_text(partial + "/scaling.csv", scaling_csv(scaling));
  write_text(partial + "/scaling_fits.csv", scaling_fits_csv(scaling));
  write_text(partial + "/summary.json", summary.dump(2) + "\n");
  // Last, once every CSV is in place: the plots are drawn from them.
  const std::string plot_note = write_plots_and_report(partial, report_facts(scenario, r, backend));

  publish_gisim_folder(partial, directory);
  return plot_note;
}

std::string write_partial_results(const Scenario& scenario, const LaunchStopped& stop, Backend backend,
                                  const std::string& directory) {
  const auto* interrupt = dynamic_cast<const LaunchInterrupted*>(&stop);
  const std::string ended = interrupt ? "was interrupted" : "failed";
  ScenarioResult r;
  r.frames = stop.completed_frames;
  r.cells = summarise_cells(r.frames);
  const std::string partial = directory + ".partial";
  make_gisim_folder(partial);
  nlohmann::ordered_json summary = write_cell_files(scenario, r, backend, partial);
  summary["partial"] = true;
  summary["cells_completed"] = r.cells.size();
  summary["cells_planned"] = stop.cells_planned;
  if (interrupt) summary["interrupted_by"] = interrupt->signal_number;
  else summary["failed"] = stop.what();
  write_text(partial + "/summary.json", summary.dump(2) + "\n");
  ReportFacts facts = report_facts(scenario, r, backend);
  facts.partial = true;
  write_text(
      partial + "/report.html",
      plain_report_html(facts, "the run " + ended + " after " + std::to_string(r.cells.size()) + " of " +
                                   std::to_string(stop.cells_planned) + " cells; plots are drawn for complete runs"));
  write_text(partial + "/PARTIAL.md",
             "# Partial result: the run " + ended + "\n\n" + std::to_string(r.cells.size()) + " of " +
                 std::to_string(stop.cells_planned) + " cells of scenario `" + scenario.name +
                 "` completed before the run " + ended + " (" + stop.what() +
                 "). Only those cells are here: frames.jsonl, cells.csv and the per-cell tables. Nothing is "
                 "compared with the paper and no sweep-wide table (Table 5/6 layout, scaling) is written. `" +
                 directory +
                 "` was not touched; run the scenario again for a complete result, which replaces "
                 "this folder.\n");
  return partial;
}

}  // namespace gisim
