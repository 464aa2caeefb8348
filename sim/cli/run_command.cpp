// gisim run and gisim validate: the same options, so validate refuses exactly what run would.
#include "cli/commands.hpp"

#include "device_model.hpp"
#include "dispatch.hpp"
#include "frontend/analysis/run_warnings.hpp"
#include "frontend/input/install_paths.hpp"
#include "frontend/input/output_guard.hpp"
#include "frontend/input/result_folder.hpp"
#include "frontend/input/scenario.hpp"
#include "frontend/launch/launcher.hpp"
#include "frontend/launch/output_lock.hpp"
#include "frontend/launch/progress_display.hpp"
#include "frontend/launch/run_status.hpp"
#include "frontend/launch/scenario_run.hpp"
#include "frontend/launch/smpi_allocator.hpp"
#include "frontend/launch/sweep_shard.hpp"
#include "json_reader.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <utility>

namespace gisim::cli {
namespace {

struct RunRequest {
  std::string scenario_path, backend = "smpi", output, slave_device, shard;
  std::vector<std::string> smpi_cfg;
  std::vector<std::string> trace;  // --trace's value, if one was given
  bool trace_requested = false;
  bool keep_work = false;
  bool print_output = false;    // validate: print the results folder only
  double stall_timeout_s = -1;  // -1: the backend's default
  MpichLaunch mpich;            // --hostfile, --launcher-arg
};

// Each cell's photon-map error beside its frame time, when the scenario measures accuracy.
void print_cell_accuracy(const std::vector<CellSummary>& cells) {
  if (cells.empty() || !cells.front().accuracy) return;
  std::printf("%8s %9s %14s %13s %9s %12s  %s\n", "slaves", "photons", "frame_ms", "rms_rel_err", "bias", "mean_r_k",
              "density rule (reference)");
  for (const auto& c : cells) {
    const auto& a = *c.accuracy;
    if (a.points == 0)  // no closed form: the gather radius only
      std::printf("%8d %9lld %14.3f %13s %9s %12.5g  %s (%s)\n", c.machines, static_cast<long long>(c.photons),
                  c.mean_ms, "-", "-", a.mean_radius, a.density_rule.c_str(), a.reference.c_str());
    else
      std::printf("%8d %9lld %14.3f %13.4f %+9.4f %12.5g  %s (%s)\n", c.machines, static_cast<long long>(c.photons),
                  c.mean_ms, a.rms_rel_error, a.bias, a.mean_radius, a.density_rule.c_str(), a.reference.c_str());
  }
  std::printf(
      "(frame_ms: mean per frame on the %s clock; errors: the last frame's map at %zu points; r_k in scene "
      "units)\n",
      cells.front().clock.c_str(), cells.front().accuracy->points);
}

int run_shard_command(const Scenario& scenario, const ShardSpec& shard, Backend backend, const std::string& scratch,
                      const std::string& out_dir, const LaunchOptions& options, ProgressDisplay& display) {
  const ProgressCallback no_cell_progress;  // the status lines say it, with an ETA that excludes setup
  const auto launch = run_shard(scenario, shard, backend, scratch, no_cell_progress, options);
  display.finish();
  write_shard_folder(scenario, shard, backend, launch, out_dir);
  remove_gisim_folder(scratch);
  std::printf(
      "shard %d/%d: %zu cells x %d frames, %.2f s wall for the launch.\nShard folder: %s "
      "(join all %d with gisim merge)\n",
      shard.index, shard.count, shard_cells(scenario.run_plan().cells.size(), shard).size(), scenario.cycle.frames,
      launch.wall_s, out_dir.c_str(), shard.count);
  return kExitDone;
}

void print_run_result(const Scenario& scenario, const ScenarioResult& result, const std::string& out_dir) {
  const std::string clock = result.cells.empty() ? "simulated" : result.cells.front().clock;
  // The paper's tables beside the simulated ones where the scenario compares; else the sweep's own.
  if (!result.comparison_markdown.empty()) std::cout << result.comparison_markdown << "\n";
  else if (!result.cells.empty())
    std::cout << sweep_result_markdown(result.simulated_fps, result.simulated_ms, clock) << "\n";
  print_cell_accuracy(result.cells);
  for (const auto& g : group_warnings(result.warnings)) {
    if (g.count == 1) std::printf("warning: %s\n", g.first.c_str());
    else
      std::printf("warning (%zu alike, the first shown; all in summary.json and report.html): %s\n", g.count,
                  g.first.c_str());
  }
  double clock_total = 0;
  for (const auto& c : result.cells) clock_total += c.clock_total_s;
  std::printf("%zu cells x %d frames: %.3f s on the %s clock in all, %.2f s wall for the launch.\nResults: %s\n",
              result.cells.size(), scenario.cycle.frames, clock_total, clock.c_str(), result.launch_wall_s,
              out_dir.c_str());
  for (const auto& trace : result.traces) {
    const std::string name = std::filesystem::path(trace).filename().string();
    std::printf("Trace: %s/%s (%s)\n", out_dir.c_str(), name.c_str(),
                name == "trace.json" ? "Chrome trace-event format: the Perfetto UI opens it"
                                     : "SimGrid's Paje trace: pj_dump -z reads it");
  }
}

// A run that ended early keeps the cells it completed, marked partial, beside the results folder
// it leaves alone: an interrupted run always, a failed one when a cell had completed. The scratch
// folder goes first unless --keep-work (on a full disk its space is what lets the cells be kept).
// Rethrows with where things are: an interrupt as an interrupt, a failure as a failed run.
[[noreturn]] void keep_partial_result(const Scenario& scenario, const LaunchStopped& stop, Backend backend,
                                      const std::string& out_dir, const std::string& scratch, bool keep_work) {
  const auto* interrupt = dynamic_cast<const LaunchInterrupted*>(&stop);
  std::string scratch_note = " The scratch folder is kept (--keep-work): " + scratch;
  if (!keep_work) {
    remove_gisim_folder(scratch);
    scratch_note.clear();
  }
  const std::size_t frames = std::size_t(std::max(1, scenario.cycle.frames));
  const std::string done = std::to_string(stop.completed_frames.size() / frames) + " of " +
                           std::to_string(stop.cells_planned) + " cells completed";
  std::string kept_note = " No cell had completed.";
  if (interrupt || !stop.completed_frames.empty()) {
    try {
      const std::string kept = write_partial_results(scenario, stop, backend, out_dir);
      kept_note = " " + done + "; they are kept in " + kept + " (a partial result: see its PARTIAL.md).";
    } catch (const std::exception& e) {  // a full disk, say: leave no half-written partial result
      remove_gisim_folder(out_dir + ".partial");
      kept_note = " " + done + " but could not be kept (" + e.what() + ").";
    }
  }
  const std::string message =
      std::string(stop.what()) + "." + kept_note + " " + out_dir + " was not touched." + scratch_note;
  if (interrupt) throw LaunchInterrupted(message, interrupt->signal_number, {}, stop.cells_planned);
  throw std::runtime_error(message);
}

// What run refuses about where and how the ranks run; validate checks the same. A "cuda" device choice
// needs CUDA where the ranks run: on this machine, unless a hostfile places them elsewhere.
Backend check_backend(const Scenario& scenario, const RunRequest& q) {
  const Backend backend = q.backend == "mpich" ? Backend::Mpich : Backend::Smpi;
  if (backend != Backend::Mpich && (!q.mpich.hostfile.empty() || !q.mpich.arguments.empty()))
    throw InputError("--hostfile and --launcher-arg place real ranks: they need --backend mpich");
  if (!q.mpich.hostfile.empty()) {
    require_regular_file(q.mpich.hostfile, "--hostfile");
    return backend;
  }
  if (backend == Backend::Smpi) smpi_allocator();  // GISIM_SMPI_ALLOCATOR, refused before anything runs
  const std::pair<const char*, const std::string&> roles[] = {{"master", scenario.physical.master_kernels},
                                                              {"slave", scenario.physical.slave_kernels}};
  for (const auto& [role, choice] : roles) {
    if (scenario.cycle.traffic != "physical" || choice != "cuda") continue;
    const kernels::CudaProbe cuda = kernels::probe_cuda();
    if (!cuda.usable())
      throw InputError(scenario.file + ": cycle.device." + role +
                       ": \"cuda\", but CUDA is not usable on this machine (" + cuda.problem +
                       "), where the ranks would run; allowed here: \"cpu\" or \"auto\", or "
                       "--backend mpich --hostfile placing the ranks on GPU machines");
  }
  return backend;
}

// The folder a run (or its shard) writes: --output, else the shard folder of the scenario's
// output, else the scenario's output; checked as a place for results. validate --print-output
// prints it, so scripts (tools/slurm_shards.sh) ask instead of guessing.
std::string result_folder(const Scenario& scenario, const RunRequest& q) {
  std::vector<std::string> inputs = scenario.input_files;
  inputs.insert(inputs.end(), {q.slave_device, q.mpich.hostfile});
  const std::string where = q.output.empty() ? q.scenario_path + ": output" : "--output";
  if (!q.output.empty()) return check_result_folder(q.output, inputs, where);
  if (q.shard.empty()) return check_result_folder(scenario.output_directory, inputs, where);
  return check_result_folder(default_shard_directory(scenario, parse_shard(q.shard, "--shard")), inputs, where);
}

// The cell and frames --trace asks for, checked against the scenario (none without --trace).
TracePlan checked_trace(const Scenario& scenario, const RunRequest& q) {
  if (!q.trace_requested) return {};
  if (!q.shard.empty()) throw UsageError("--trace traces a cell of a whole run; run it without --shard");
  return trace_option(q.trace, scenario.machines.size() * scenario.photons.size(), scenario.cycle.frames,
                      scenario.cycle.traffic);
}

// SimGrid's Paje trace goes into the results folder of a whole run: not over one of its inputs.
void check_paje_trace(const Scenario& scenario, const SmpiOptions& user, const std::string& out_dir, bool sharded) {
  const std::string paje = paje_trace_file(merge_smpi_options(scenario.smpi, user));
  if (paje.empty()) return;
  if (sharded)
    throw UsageError(
        "--shard: SimGrid's Paje trace (smpi option tracing:yes) is written for a whole run; run "
        "without --shard or without tracing");
  check_outputs_apart_from_inputs(file_output(out_dir + "/" + paje, "the Paje trace (smpi option tracing/filename)"),
                                  named_inputs(scenario.input_files, "an input of this run"));
}

int run_command(const RunRequest& q) {
  Scenario scenario = load_scenario(scenario_argument(q.scenario_path));
  if (!q.slave_device.empty()) {
    if (scenario.cycle.traffic != "physical")
      throw InputError("--slave-device: " + q.scenario_path + " runs worst-case traffic, which uses no device");
    require_regular_file(q.slave_device, "--slave-device");
    scenario.physical.slave_device = kernels::load_device_model(q.slave_device);
  }
  const Backend backend = check_backend(scenario, q);
  LaunchOptions options;
  options.smpi = smpi_cfg_options(q.smpi_cfg, q.backend);
  options.mpich = q.mpich;
  options.stall_timeout_s = q.stall_timeout_s >= 0      ? q.stall_timeout_s
                            : backend == Backend::Mpich ? kDefaultMpichStallTimeout_s
                                                        : 0.0;
  const bool sharded = !q.shard.empty();
  const ShardSpec shard = sharded ? parse_shard(q.shard, "--shard") : ShardSpec{};
  options.trace = checked_trace(scenario, q);
  const std::string out_dir = result_folder(scenario, q);
  check_paje_trace(scenario, options.smpi, out_dir, sharded);
  const OutputLock lock(out_dir);  // before the scratch reset: a second run must not touch the first's
  if (lock.stale_holder() != 0)
    std::fprintf(stderr, "gisim: %s: taking over the lock a stopped run (pid %ld) left\n", lock.path().c_str(),
                 lock.stale_holder());
  const std::string scratch = out_dir + ".work";
  make_gisim_folder(scratch);
  ProgressDisplay display("gisim run " + scenario.name);
  options.status = [&](const LaunchStatus& s) { display.note(status_line(s)); };
  ScenarioResult result;
  try {
    if (sharded) return run_shard_command(scenario, shard, backend, scratch, out_dir, options, display);
    result = run_scenario(scenario, backend, scratch, ProgressCallback{}, options);
  } catch (const LaunchStopped& stop) {
    display.finish();
    keep_partial_result(scenario, stop, backend, out_dir, scratch, q.keep_work);
  } catch (...) {
    // A failed run leaves nothing behind unless asked: the scratch folder is for debugging only.
    if (q.keep_work)
      std::fprintf(stderr, "gisim: the failed run's scratch folder is kept (--keep-work): %s\n", scratch.c_str());
    else remove_gisim_folder(scratch);
    throw;
  }
  display.finish();
  const std::string plot_note = write_scenario_results(scenario, result, backend, out_dir);
  remove_gisim_folder(scratch);
  print_run_result(scenario, result, out_dir);
  if (!plot_note.empty()) std::fprintf(stderr, "%s\n", plot_note.c_str());
  return kExitDone;
}

int validate_command(const RunRequest& q) {
  const std::string path = scenario_argument(q.scenario_path);
  const Scenario s = load_scenario(path);
  check_backend(s, q);
  smpi_cfg_options(q.smpi_cfg, q.backend);
  checked_trace(s, q);
  if (q.print_output) {
    const std::string folder = result_folder(s, q);
    for (const auto& w : s.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    std::printf("%s\n", std::filesystem::absolute(folder).lexically_normal().string().c_str());
    return kExitDone;
  }
  const std::size_t cells = s.machines.size() * s.photons.size();
  std::printf(
      "%s: valid scenario \"%s\": %zu machine counts x %zu photon counts = %zu cells, %d frames each, "
      "platform %s (%s, up to %d slaves)\n",
      path.c_str(), s.name.c_str(), s.machines.size(), s.photons.size(), cells, s.cycle.frames, s.platform.file.c_str(),
      s.platform.kind.c_str(), s.platform.max_slaves());
  if (!q.shard.empty()) {
    const ShardSpec shard = parse_shard(q.shard, "--shard");
    std::printf("shard %d/%d runs %zu of those %zu cells (cell k when k mod %d = %d)\n", shard.index, shard.count,
                shard_cells(cells, shard).size(), cells, shard.count, shard.index - 1);
  }
  for (const auto& w : s.warnings) std::printf("warning: %s\n", w.c_str());
  return kExitDone;
}

}  // namespace

void add_run_commands(CLI::App& app, Subcommands& out) {
  auto req = std::make_shared<RunRequest>();
  auto* run = app.add_subcommand("run", "Run a scenario (on SimGrid SMPI by default) and write its results");
  auto* validate = app.add_subcommand("validate", "Check a scenario and its platform without running anything");
  run->add_option(
      "SCENARIO", req->scenario_path,
      "scenario JSON file (default: the paper's Tables 5 and 6, scenarios/paper_vm_sweep.json in gisim's data)");
  validate->add_option("SCENARIO", req->scenario_path,
                       "scenario JSON file (default: the paper's Tables 5 and 6, as for run)");
  for (auto* command : {run, validate}) {
    command
        ->add_option("--backend", req->backend, "smpi: simulated clock on the scenario's platform; mpich: run for real")
        ->check(CLI::IsMember({"smpi", "mpich"}));
    command->add_option("--smpi-cfg", req->smpi_cfg,
                        "an smpirun option KEY:VALUE over the scenario's \"smpi\" (repeatable); settable keys:\n" +
                            settable_smpi_keys());
    command->add_option("--shard", req->shard, "run only shard I of N of the sweep's cells (I/N), into a shard folder");
    command
        ->add_option("--trace", req->trace,
                     "write trace.json (Chrome trace-event format, opened by the Perfetto UI): every rank's compute, "
                     "send, receive and idle spans, messages and counters of cell CELL (default 0, numbered as in "
                     "frames.jsonl), its first FRAMES frames (default all), on the run's clock; physical or "
                     "sampled traffic")
        ->expected(0, 1)
        ->type_name("[CELL[:FRAMES]]");
  }
  for (auto* command : {run, validate})
    command->add_option("--output", req->output, "results folder (default: the scenario's \"output\")");
  validate->add_flag("--print-output", req->print_output,
                     "print only the absolute results folder run would write with these options (--output, "
                     "--shard, the scenario's \"output\"), after the same checks");
  run->add_flag("--keep-work", req->keep_work, "keep the scratch folder <output>.work of a failed run (and say where)");
  run->add_option("--stall-timeout", req->stall_timeout_s,
                  "fail the run when the program says nothing (no cell or frame begun or done) for this many wall "
                  "seconds (0: wait as long as it takes; default " +
                      std::to_string(int(kDefaultMpichStallTimeout_s)) + " for --backend mpich, 0 for smpi)")
      ->check(CLI::Range(0.0, 1e7));
  run->add_option("--slave-device", req->slave_device,
                  "physical traffic: this device model for the slaves instead of the scenario's");
  for (auto* command : {run, validate}) {
    command->add_option("--hostfile", req->mpich.hostfile,
                        "--backend mpich: hydra hostfile (mpiexec -f), one host[:ranks] per line");
    command->add_option(
        "--launcher-arg", req->mpich.arguments,
        "--backend mpich: one argument passed to mpiexec as is (repeat; write --launcher-arg=-genv for a "
        "leading dash)");
  }

  out.push_back({run, [req, run](const std::string&) {
                   req->trace_requested = run->count("--trace") > 0;
                   if (req->scenario_path.empty())
                     req->scenario_path = data_directory() + "/scenarios/paper_vm_sweep.json";
                   return run_command(*req);
                 }});
  out.push_back({validate, [req, validate](const std::string&) {
                   req->trace_requested = validate->count("--trace") > 0;
                   if (req->scenario_path.empty())
                     req->scenario_path = data_directory() + "/scenarios/paper_vm_sweep.json";
                   return validate_command(*req);
                 }});
}

}  // namespace gisim::cli
