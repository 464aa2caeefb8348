// gisim advise: the fewest slaves (or fastest frame, or smallest error) of every design, slave
// count, photon count, wire format, density rule and platform that meets a frame rate and a
// photon-map error, found by search (frontend/advise/) and checked by full physical runs.
#include "cli/commands.hpp"

#include "frontend/advise/accuracy_measurement.hpp"
#include "frontend/advise/advise_report.hpp"
#include "frontend/advise/advise_request.hpp"
#include "frontend/advise/scenario_variant.hpp"
#include "frontend/advise/simulated_evaluator.hpp"
#include "frontend/advise/verification.hpp"
#include "frontend/input/result_folder.hpp"
#include "frontend/input/scenario.hpp"
#include "frontend/launch/output_lock.hpp"
#include "scene_loader.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

namespace gisim::cli {
namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

int advise(const AdviseRequest& r, const std::string& command_line, const std::string& work) {
  const auto start = std::chrono::steady_clock::now();
  const Scene scene = load_scene(r.base.scene_file);
  AdviseRuns runs(r.base, work, true);
  Advice a;
  a.request = &r;
  a.command_line = command_line;
  a.plan = accuracy_plan(r.space.min_photons(), r.space.max_photons(), r.reference_photons, r.fit_tolerance,
                         r.space.platforms.front());
  a.model = measure_accuracy_model(runs, a.plan, advised_density_rules(), scene);
  measure_near_target(runs, a.plan, advised_density_rules(), scene, r.space.photons, r.targets.max_error, *a.model);
  a.accuracy = accuracy_object(r.base, scene, r.reference_photons, nullptr);
  a.accuracy.erase("density");
  a.accuracy_wall_s = seconds_since(start);
  for (const auto& rule : a.model->rules())
    if (const std::string problem = rule_model_problem(rule); !problem.empty())
      std::fprintf(stderr, "gisim advise: density rule left out, its accuracy model fails its check: %s\n",
                   problem.c_str());
  const bool refused = a.model->usable_rules().empty();
  if (!refused) {
    const auto search_start = std::chrono::steady_clock::now();
    SimulatedEvaluator evaluator(runs, r.memory_limit_MiB);
    a.search = search_space(r.space, r.targets, *a.model, evaluator, [&] { return seconds_since(start); });
    a.search_wall_s = seconds_since(search_start);
    const auto verify_start = std::chrono::steady_clock::now();
    const std::vector<Candidate> top(a.search.ranked.begin(),
                                     a.search.ranked.begin() + std::min<std::size_t>(r.verify, a.search.ranked.size()));
    a.verified = verify_candidates(runs, top, r.targets, scene, r.reference_photons, r.memory_limit_MiB);
    a.verify_wall_s = seconds_since(verify_start);
    a.answer = answer_for(a.search, a.verified);
    if (a.answer) {
      const std::string run_output = std::filesystem::absolute(r.output).lexically_normal().string() + "_chosen_run";
      a.chosen = chosen_scenario(runs, *a.answer, scene, r.reference_photons, r.memory_limit_MiB, run_output);
    }
  } else {
    a.search.grid_size = grid_size(r.space, a.model->rules().size());
    a.search.notes.push_back("refused: no density rule's accuracy model passes its held-out check");
  }
  a.simulation_runs = runs.runs();
  a.maps_traced_here = runs.maps_traced_here();
  a.reference_traces = runs.reference_traces();
  a.total_wall_s = seconds_since(start);
  const std::string plot_note = write_advice(a, r.output);
  std::cout << advise_summary(a);
  if (!plot_note.empty()) std::fprintf(stderr, "%s\n", plot_note.c_str());
  std::printf("Advice: %s (advise.md, advise.csv, pareto.png%s, accuracy.json)\n", r.output.c_str(),
              a.chosen ? ", chosen.json" : "");
  if (refused) {
    std::fprintf(stderr,
                 "gisim advise: refusing to advise: the accuracy model of every density rule misses its held-out map "
                 "by more than --fit-tolerance (%.0f %%); see %s/advise.md\n",
                 100 * r.fit_tolerance, r.output.c_str());
    return kExitRunFailed;
  }
  if (!a.answer && !a.search.ranked.empty()) {
    std::fprintf(stderr,
                 "gisim advise: every configuration checked by a full run misses its targets (see the verification "
                 "in %s/advise.md)\n",
                 r.output.c_str());
    return kExitRunFailed;
  }
  return kExitDone;
}

int advise_command(const AdviseOptions& o, const std::string& command_line) {
  const AdviseRequest r = check_advise_options(o);
  load_scenario(r.base.file);       // the user's scenario must be one gisim runs
  const OutputLock lock(r.output);  // a second advice into the same folder is refused
  const std::string work = r.output + ".work";
  make_gisim_folder(work);
  try {
    const int status = advise(r, command_line, work);
    remove_gisim_folder(work);
    return status;
  } catch (...) {
    remove_gisim_folder(work);
    throw;
  }
}

}  // namespace

void add_advise_command(CLI::App& app, Subcommands& out) {
  auto o = std::make_shared<AdviseOptions>();
  auto* advise = app.add_subcommand(
      "advise",
      "Find the design, slaves, photons, wire format and density rule that meet a frame rate and a photon-map error");
  advise->add_option("SCENARIO", o->scenario, "a physical scenario: its scene, devices and cycle keys")->required();
  advise->add_option("--fps", o->fps, "frames per second to meet, simulated clock")->required();
  advise->add_option("--max-error", o->max_error, "photon-map RMS relative error to meet, in (0, 1)")->required();
  advise
      ->add_option("--platforms", o->platforms,
                   "platforms to choose from: shipped names (gigabit_cluster) or files, comma-separated "
                   "(default: the scenario's)")
      ->delimiter(',');
  advise->add_option("--designs", o->designs, "designs to choose from, comma-separated (default: every physical one)")
      ->delimiter(',');
  advise->add_option("--max-slaves", o->max_slaves, "most slaves; the search walks 1, 2, 4, ... up to it (default 64)");
  advise->add_option("--photons", o->photons,
                     "photons per frame: a range MIN:MAX (every count at two significant digits) or a list N1,N2,... "
                     "(default 1000:100000)");
  advise->add_option("--memory-limit", o->memory_limit_MiB,
                     "MiB per rank a slave's share must fit (default: the scenario's memory_limit_per_rank_MiB)");
  advise->add_option("--minimize", o->minimize,
                     "slaves (fewest, then highest FPS; default), frame_ms or error, among those meeting both targets");
  advise->add_option("--wall-budget", o->wall_budget_s,
                     "stop searching after this many wall seconds and answer from what was evaluated (0: none)");
  advise->add_option("--output", o->output,
                     "folder for advise.md, advise.csv, pareto.png, chosen.json, accuracy.json "
                     "(default advise_<scenario name>)");
  advise->add_option("--reference-photons", o->reference_photons,
                     "photons of the reference map errors are measured against (default 20 x MAX)");
  advise->add_option("--fit-tolerance", o->fit_tolerance,
                     "how far the accuracy model may miss its held-out map, relative (default 0.25)");
  advise->add_option("--verify", o->verify, "top configurations re-run with the full physical cycle (default 3)");
  out.push_back({advise, [o](const std::string& command_line) { return advise_command(*o, command_line); }});
}

}  // namespace gisim::cli
