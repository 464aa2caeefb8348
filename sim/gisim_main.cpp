// gisim: the command-line front end. Thin by design: it parses, validates, launches and writes;
// the model lives in the frame-cycle program and the platform files.
#include "calibration.hpp"
#include "device_model.hpp"
#include "json_reader.hpp"
#include "progress_display.hpp"
#include "result_folder.hpp"
#include "run_status.hpp"
#include "scenario.hpp"
#include "scenario_run.hpp"
#include "smpi_options.hpp"
#include "sweep_shard.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

namespace {

// The command line's --smpi-cfg options, checked; only the SMPI backend has smpirun options.
gisim::SmpiOptions smpi_cfg_options(const std::vector<std::string>& texts, const std::string& backend) {
  gisim::SmpiOptions out;
  for (const auto& t : texts) out.push_back(gisim::parse_smpi_cfg(t, "--smpi-cfg"));
  if (!out.empty() && backend != "smpi")
    throw gisim::InputError("--smpi-cfg: smpirun options apply to --backend smpi only, not " + backend);
  return out;
}

struct RunRequest {
  std::string scenario_path, backend = "smpi", output, slave_device, shard;
  std::vector<std::string> smpi_cfg;
};

int run_command(const RunRequest& q) {
  gisim::Scenario scenario = gisim::load_scenario(q.scenario_path);
  if (!q.slave_device.empty()) {
    if (scenario.cycle.traffic != "physical")
      throw gisim::InputError("--slave-device: " + q.scenario_path + " runs worst-case traffic, which uses no device");
    scenario.slave_device = gisim::kernels::load_device_model(q.slave_device);
    scenario.physical.slave_device = gisim::device_costs(scenario.slave_device);
  }
  const gisim::Backend backend = q.backend == "mpich" ? gisim::Backend::Mpich : gisim::Backend::Smpi;
  gisim::LaunchOptions options;
  options.smpi = smpi_cfg_options(q.smpi_cfg, q.backend);
  const bool sharded = !q.shard.empty();
  const gisim::ShardSpec shard = sharded ? gisim::parse_shard(q.shard, "--shard") : gisim::ShardSpec{};
  const std::string out_dir = !q.output.empty() ? q.output
                              : sharded         ? gisim::default_shard_directory(scenario, shard)
                                                : scenario.output_directory;
  if (!q.output.empty() || sharded) gisim::check_result_folder(out_dir, scenario.input_files, "--output");
  const std::string scratch = out_dir + ".work";
  gisim::make_gisim_folder(scratch);
  gisim::ProgressDisplay display("gisim run " + scenario.name);
  std::fprintf(stderr, "gisim run %s: work folder %s (removed when the run completes)\n", scenario.name.c_str(),
               scratch.c_str());
  options.status = [&](const gisim::LaunchStatus& s) { display.note(gisim::status_line(s)); };
  const gisim::ProgressCallback no_cell_progress;  // the status lines say it, with an ETA that excludes setup
  if (sharded) {
    const auto launch = gisim::run_shard(scenario, shard, backend, scratch, no_cell_progress, options);
    display.finish();
    gisim::write_shard_folder(scenario, shard, backend, launch, out_dir);
    gisim::remove_gisim_folder(scratch);
    std::printf("shard %d/%d: %zu cells x %d frames, %.2f s wall for the launch.\nShard folder: %s "
                "(join all %d with gisim merge)\n",
                shard.index, shard.count, gisim::shard_cells(scenario.run_plan().cells.size(), shard).size(),
                scenario.cycle.frames, launch.wall_s, out_dir.c_str(), shard.count);
    return 0;
  }
  const auto result = gisim::run_scenario(scenario, backend, scratch, no_cell_progress, options);
  display.finish();
  gisim::write_scenario_results(scenario, result, backend, out_dir);
  gisim::remove_gisim_folder(scratch);
  if (!result.comparison_markdown.empty()) std::cout << result.comparison_markdown << "\n";
  double clock_total = 0;
  for (const auto& c : result.cells) clock_total += c.clock_total_s;
  const std::string clock = result.cells.empty() ? "simulated" : result.cells.front().clock;
  std::printf("%zu cells x %d frames: %.3f s on the %s clock in all, %.2f s wall for the launch.\nResults: %s\n",
              result.cells.size(), scenario.cycle.frames, clock_total, clock.c_str(), result.launch_wall_s,
              out_dir.c_str());
  return 0;
}

int merge_command(const std::string& scenario_path, const std::vector<std::string>& shards, const std::string& output) {
  const gisim::Scenario scenario = gisim::load_scenario(scenario_path);
  const std::string out_dir = output.empty() ? scenario.output_directory : output;
  if (!output.empty()) gisim::check_result_folder(out_dir, scenario.input_files, "--output");
  for (const auto& dir : shards)
    if (!gisim::is_gisim_folder(dir)) throw gisim::InputError(dir + ": not a shard folder gisim wrote (no " +
                                                              std::string(gisim::kResultFolderMarker) + ")");
  auto merged = gisim::merge_shard_folders(scenario, shards);
  const auto result = gisim::summarise_scenario(scenario, std::move(merged.frames), merged.launch_wall_s,
                                                std::move(merged.smpirun_cfg));
  gisim::write_scenario_results(scenario, result, merged.backend, out_dir);
  if (!result.comparison_markdown.empty()) std::cout << result.comparison_markdown << "\n";
  std::printf("%zu cells from %zu shard folders.\nResults: %s\n", result.cells.size(), shards.size(), out_dir.c_str());
  return 0;
}

// Writes the SimGrid platform and hostfile gisim would run `slaves` slaves on, and the smpirun
// options it would pass, so another SMPI program (tests/bench/fanout_skeleton) can run on the same.
int platform_command(const std::string& platform_file, int slaves, const std::string& directory,
                     const std::vector<std::string>& smpi_cfg) {
  const gisim::PlatformModel model = gisim::load_platform_model(platform_file);
  if (slaves > model.max_slaves())
    throw gisim::InputError("--slaves: " + platform_file + " holds at most " + std::to_string(model.max_slaves()) +
                            " slaves; allowed [1, " + std::to_string(model.max_slaves()) + "]");
  gisim::check_result_folder(directory, {platform_file}, "--out");  // never over a user's own files
  gisim::make_gisim_folder(directory);
  const auto g = gisim::generate_simgrid_platform(model, slaves, directory);
  std::ofstream out(directory + "/smpirun_cfg.txt");
  for (const auto& o : gisim::smpirun_options(g, model, smpi_cfg_options(smpi_cfg, "smpi"))) out << "--cfg=" << o.key << ":" << o.value << "\n";
  if (!out) throw gisim::InputError(directory + "/smpirun_cfg.txt: cannot write");
  std::printf("%s\n%s\n%s/smpirun_cfg.txt\n", g.xml_path.c_str(), g.hostfile_path.c_str(), directory.c_str());
  return 0;
}

int validate_command(const std::string& scenario_path, const RunRequest& q) {
  const gisim::Scenario s = gisim::load_scenario(scenario_path);
  smpi_cfg_options(q.smpi_cfg, q.backend);
  if (!q.shard.empty()) gisim::parse_shard(q.shard, "--shard");
  std::printf("%s: valid scenario \"%s\": %zu machine counts x %zu photon counts = %zu cells, %d frames each, "
              "platform %s (%s, up to %d slaves)\n",
              scenario_path.c_str(), s.name.c_str(), s.machines.size(), s.photons.size(),
              s.machines.size() * s.photons.size(), s.cycle.frames, s.platform.file.c_str(), s.platform.kind.c_str(),
              s.platform.max_slaves());
  return 0;
}

int calibrate_command(gisim::CalibrationOptions options, const std::string& out, const std::string& report) {
  options.scratch_directory = out + ".work";
  gisim::make_gisim_folder(options.scratch_directory);
  options.report_file = std::filesystem::relative(report, GISIM_SOURCE_DIR).string();
  options.display_root = GISIM_SOURCE_DIR;
  gisim::ProgressDisplay display("gisim calibrate: iterations");
  const auto result =
      gisim::calibrate_platform(options, [&](std::size_t d, std::size_t t) { display.update(d, t); });
  display.finish();
  gisim::remove_gisim_folder(options.scratch_directory);
  const gisim::PlatformModel prior = gisim::load_platform_model(options.platform_file);
  const std::string md = gisim::calibration_report_markdown(options, result, prior);
  std::filesystem::create_directories(std::filesystem::path(report).parent_path());
  {
    std::ofstream r(report + ".partial");
    r << md;
    if (!r) throw gisim::InputError(report + ": cannot write the fit report");
  }
  gisim::save_platform_model(result.model, out);
  std::filesystem::rename(report + ".partial", report);
  std::cout << md << "\nCalibrated platform: " << out << "\nFit report: " << report << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"gisim: discrete-event simulation of the distributed photon-mapping frame cycle"};
  app.require_subcommand(1);

  std::string scenario_path;
  RunRequest req;
  auto* run = app.add_subcommand("run", "Run a scenario (on SimGrid SMPI by default) and write its results");
  run->add_option("SCENARIO", req.scenario_path, "scenario JSON file")->required();
  for (auto* command : {run, app.add_subcommand("validate", "Check a scenario and its platform without running anything")}) {
    command->add_option("--backend", req.backend, "smpi: simulated clock on the scenario's platform; mpich: run for real")
        ->check(CLI::IsMember({"smpi", "mpich"}));
    command->add_option("--smpi-cfg", req.smpi_cfg,
                        "an smpirun option KEY:VALUE over the scenario's \"smpi\" (repeatable); settable keys:\n" +
                            gisim::settable_smpi_keys());
    command->add_option("--shard", req.shard, "run only shard I of N of the sweep's cells (I/N), into a shard folder");
  }
  auto* validate = app.get_subcommand("validate");
  run->add_option("--output", req.output, "results folder (default: the scenario's \"output\")");
  run->add_option("--slave-device", req.slave_device,
                  "physical traffic: this device model for the slaves instead of the scenario's");
  validate->add_option("SCENARIO", scenario_path, "scenario JSON file")->required();

  std::vector<std::string> shard_folders;
  std::string merge_output;
  auto* merge = app.add_subcommand("merge", "Join the shard folders of `gisim run --shard` into one run's results");
  merge->add_option("SCENARIO", scenario_path, "the scenario the shards ran")->required();
  merge->add_option("SHARDS", shard_folders, "every shard folder, in any order")->required();
  merge->add_option("--output", merge_output, "results folder (default: the scenario's \"output\")");

  gisim::CalibrationOptions cal;
  cal.platform_file = std::string(GISIM_SOURCE_DIR) + "/platforms/vm_alpha.json";
  cal.table6_file = std::string(GISIM_SOURCE_DIR) + "/scenarios/paper/table6_ms.csv";
  cal.table5_file = std::string(GISIM_SOURCE_DIR) + "/scenarios/paper/table5_fps.csv";
  cal.fitted = {"master_message_overhead", "bridge_latency", "bridge_bandwidth", "master_element_cost"};
  cal.polish_median_evaluations = 120;
  std::string cal_out = std::string(GISIM_SOURCE_DIR) + "/platforms/vm_alpha_calibrated.json";
  std::string cal_report = std::string(GISIM_SOURCE_DIR) + "/results/calibration/vm_alpha_fit.md";
  auto* calibrate = app.add_subcommand(
      "calibrate", "Fit up to four platform parameters to the even-photon rows of the paper's Table 6");
  calibrate->add_option("--platform", cal.platform_file, "prior platform model")->capture_default_str();
  calibrate->add_option("--table6", cal.table6_file, "paper's Table 6 (ms per frame) CSV")->capture_default_str();
  calibrate->add_option("--table5", cal.table5_file, "paper's Table 5 (FPS) CSV, reported only")->capture_default_str();
  calibrate->add_option("--fit", cal.fitted, "parameters to fit (1 to 4)")->delimiter(',')->capture_default_str();
  calibrate->add_option("--out", cal_out, "calibrated platform model to write")->capture_default_str();
  calibrate->add_option("--report", cal_report, "fit report (Markdown) to write")->capture_default_str();
  calibrate->add_option("--iterations", cal.max_iterations, "maximum IRLS iterations")->check(CLI::Range(1, 100));
  calibrate->add_option("--polish-median", cal.polish_median_evaluations,
                        "then up to this many simulator runs of Nelder-Mead on the median error (0: none)")
      ->check(CLI::Range(0, 2000));

  std::string figures_path, device_out, device_source = "gpu";
  auto* calibrate_device = app.add_subcommand(
      "calibrate-device", "Turn the figures of tests/gpu/check.sh (or bench_kernels) into a device model");
  calibrate_device->add_option("FIGURES", figures_path, "figures JSON written by tests/gpu/check.sh")->required();
  calibrate_device->add_option("--out", device_out, "device model JSON to write")->required();
  calibrate_device->add_option("--source", device_source, "gpu: the GPU figures; cpu_twin: one CPU core")
      ->check(CLI::IsMember({"gpu", "cpu_twin"}));

  std::string platform_file, platform_out;
  int platform_slaves = 1;
  auto* platform = app.add_subcommand(
      "platform", "Write the SimGrid platform, hostfile and smpirun options gisim would use for N slaves");
  platform->add_option("PLATFORM", platform_file, "platform model JSON (platforms/)")->required();
  platform->add_option("--slaves", platform_slaves, "slave count")->required()->check(CLI::Range(1, 1 << 20));
  platform->add_option("--out", platform_out, "folder to write platform.xml, hostfile and smpirun_cfg.txt into")
      ->required();
  platform->add_option("--smpi-cfg", req.smpi_cfg, "an smpirun option KEY:VALUE (repeatable)");

  CLI11_PARSE(app, argc, argv);
  try {
    if (run->parsed()) return run_command(req);
    if (validate->parsed()) return validate_command(scenario_path, req);
    if (merge->parsed()) return merge_command(scenario_path, shard_folders, merge_output);
    if (platform->parsed()) return platform_command(platform_file, platform_slaves, platform_out, req.smpi_cfg);
    if (calibrate->parsed()) return calibrate_command(cal, cal_out, cal_report);
    if (calibrate_device->parsed()) {
      const auto model = gisim::kernels::calibrate_device(figures_path, device_out, device_source);
      std::printf("%s: device model \"%s\" (%s) written from %s\n", device_out.c_str(), model.name.c_str(),
                  model.kind.c_str(), figures_path.c_str());
      return 0;
    }
  } catch (const gisim::LaunchInterrupted& e) {
    std::fprintf(stderr, "\ngisim: %s\n", e.what());
    return 128 + e.signal_number;
  } catch (const gisim::InputError& e) {
    std::fprintf(stderr, "gisim: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gisim: failed: %s\n", e.what());
    return 1;
  }
  return 0;
}
