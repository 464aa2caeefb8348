// gisim: the command-line front end. Thin by design: it parses, validates, launches and writes;
// the model lives in the frame-cycle program and the platform files.
#include "calibration.hpp"
#include "device_model.hpp"
#include "json_reader.hpp"
#include "progress_display.hpp"
#include "result_folder.hpp"
#include "scenario.hpp"
#include "scenario_run.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

namespace {

int run_command(const std::string& scenario_path, const std::string& backend_name, const std::string& output,
                const std::string& slave_device, bool keep_work, double stall_timeout_s) {
  gisim::Scenario scenario = gisim::load_scenario(scenario_path);
  if (!slave_device.empty()) {
    if (scenario.cycle.traffic != "physical")
      throw gisim::InputError("--slave-device: " + scenario_path + " runs worst-case traffic, which uses no device");
    gisim::require_regular_file(slave_device, "--slave-device");
    scenario.slave_device = gisim::kernels::load_device_model(slave_device);
    scenario.physical.slave_device = gisim::device_costs(scenario.slave_device);
  }
  const gisim::Backend backend = backend_name == "mpich" ? gisim::Backend::Mpich : gisim::Backend::Smpi;
  const std::string out_dir = output.empty() ? scenario.output_directory : output;
  if (!output.empty()) gisim::check_result_folder(out_dir, scenario.input_files, "--output");
  const std::string scratch = out_dir + ".work";
  gisim::make_gisim_folder(scratch);
  gisim::ProgressDisplay display("gisim run " + scenario.name + ": cells");
  gisim::ScenarioResult result;
  try {
    result = gisim::run_scenario(scenario, backend, scratch, [&](std::size_t d, std::size_t t) { display.update(d, t); },
                                 stall_timeout_s);
  } catch (const gisim::LaunchInterrupted& stop) {
    display.finish();
    const std::string kept = gisim::write_partial_results(scenario, stop, backend, out_dir);
    if (!keep_work) gisim::remove_gisim_folder(scratch);
    std::fprintf(stderr, "gisim: interrupted: %zu of %zu cells completed; they are kept in %s (a partial result, "
                 "see its PARTIAL.md); %s was not touched\n", stop.done, stop.total, kept.c_str(), out_dir.c_str());
    return 130;
  } catch (...) {
    // A failed run leaves nothing behind unless asked: the scratch folder is for debugging only.
    if (keep_work)
      std::fprintf(stderr, "gisim: the failed run's scratch folder is kept (--keep-work): %s\n", scratch.c_str());
    else
      gisim::remove_gisim_folder(scratch);
    throw;
  }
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

int validate_command(const std::string& scenario_path) {
  const gisim::Scenario s = gisim::load_scenario(scenario_path);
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

  std::string scenario_path, backend = "smpi", output, slave_device;
  auto* run = app.add_subcommand("run", "Run a scenario (on SimGrid SMPI by default) and write its results");
  run->add_option("SCENARIO", scenario_path, "scenario JSON file")->required();
  run->add_option("--backend", backend, "smpi: simulated clock on the scenario's platform; mpich: run for real")
      ->check(CLI::IsMember({"smpi", "mpich"}));
  run->add_option("--output", output, "results folder (default: the scenario's \"output\")");
  bool keep_work = false;
  run->add_flag("--keep-work", keep_work, "keep the scratch folder <output>.work of a failed run (and say where)");
  double stall_timeout_s = -1;
  run->add_option("--stall-timeout", stall_timeout_s,
                  "fail the run when no cell completes for this many seconds of wall clock (0: never; default 600 "
                  "for mpich, 0 for smpi)")
      ->check(CLI::Range(0.0, 1e7));
  run->add_option("--slave-device", slave_device, "physical traffic: this device model for the slaves instead of the scenario's");

  auto* validate = app.add_subcommand("validate", "Check a scenario and its platform without running anything");
  validate->add_option("SCENARIO", scenario_path, "scenario JSON file")->required();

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

  CLI11_PARSE(app, argc, argv);
  try {
    if (run->parsed()) return run_command(scenario_path, backend, output, slave_device, keep_work,
                                         stall_timeout_s >= 0 ? stall_timeout_s
                                         : backend == "mpich" ? gisim::kDefaultMpichStallTimeout_s
                                                              : 0.0);
    if (validate->parsed()) return validate_command(scenario_path);
    if (calibrate->parsed()) return calibrate_command(cal, cal_out, cal_report);
    if (calibrate_device->parsed()) {
      const auto model = gisim::kernels::calibrate_device(figures_path, device_out, device_source);
      std::printf("%s: device model \"%s\" (%s) written from %s\n", device_out.c_str(), model.name.c_str(),
                  model.kind.c_str(), figures_path.c_str());
      return 0;
    }
  } catch (const gisim::InputError& e) {
    std::fprintf(stderr, "gisim: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gisim: failed: %s\n", e.what());
    return 1;
  }
  return 0;
}
