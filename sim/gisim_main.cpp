// gisim: the command-line front end. Thin by design: it parses, validates, launches and writes;
// the model lives in the frame-cycle program and the platform files.
#include "calibration.hpp"
#include "device_model.hpp"
#include "json_reader.hpp"
#include "network_calibration.hpp"
#include "pingpong_run.hpp"
#include "progress_display.hpp"
#include "result_folder.hpp"
#include "scenario.hpp"
#include "scenario_run.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>

namespace {

int run_command(const std::string& scenario_path, const std::string& backend_name, const std::string& output,
                const std::string& slave_device, const gisim::MpichLaunch& mpich) {
  gisim::Scenario scenario = gisim::load_scenario(scenario_path);
  if (!slave_device.empty()) {
    if (scenario.cycle.traffic != "physical")
      throw gisim::InputError("--slave-device: " + scenario_path + " runs worst-case traffic, which uses no device");
    scenario.slave_device = gisim::kernels::load_device_model(slave_device);
    scenario.physical.slave_device = gisim::device_costs(scenario.slave_device);
  }
  const gisim::Backend backend = backend_name == "mpich" ? gisim::Backend::Mpich : gisim::Backend::Smpi;
  if (backend != gisim::Backend::Mpich && (!mpich.hostfile.empty() || !mpich.arguments.empty()))
    throw gisim::InputError("--hostfile and --launcher-arg place real ranks: they need --backend mpich");
  if (!mpich.hostfile.empty() && !std::filesystem::is_regular_file(mpich.hostfile))
    throw gisim::InputError("--hostfile: " + mpich.hostfile + " is not a readable file");
  const std::string out_dir = output.empty() ? scenario.output_directory : output;
  if (!output.empty()) gisim::check_result_folder(out_dir, scenario.input_files, "--output");
  const std::string scratch = out_dir + ".work";
  gisim::make_gisim_folder(scratch);
  gisim::ProgressDisplay display("gisim run " + scenario.name + ": cells");
  const auto result = gisim::run_scenario(scenario, backend, scratch,
                                          [&](std::size_t d, std::size_t t) { display.update(d, t); }, mpich);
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

struct NetworkCalibrationCommand {
  std::string out, report, measurement, from_measurement;
  gisim::MpichLaunch mpich;
  int nodes = 2, repeats = 20;
  std::int64_t largest_bytes = 2 << 20;
};

// calibrate-network: ping-pong for real (or a kept measurement), fit, re-simulate, write.
int calibrate_network_command(const NetworkCalibrationCommand& c, const std::string& command) {
  const std::string stem = (std::filesystem::path(c.out).parent_path() / std::filesystem::path(c.out).stem()).string();
  const std::string report = c.report.empty() ? stem + "_fit.md" : c.report;
  if (!c.mpich.hostfile.empty() && !std::filesystem::is_regular_file(c.mpich.hostfile))
    throw gisim::InputError("--hostfile: " + c.mpich.hostfile + " is not a readable file");
  gisim::PingPongSettings settings;
  settings.sizes = gisim::default_size_ladder(c.largest_bytes);
  settings.repeats = c.repeats;
  gisim::PingPongMeasurement m;
  if (!c.from_measurement.empty()) {
    m = gisim::load_pingpong_measurement(c.from_measurement);
    settings.sizes.clear();
    for (const auto& s : m.sizes) settings.sizes.push_back(s.bytes);
  } else {
    const std::string kept = c.measurement.empty() ? stem + "_pingpong.json" : c.measurement;
    std::printf("gisim calibrate-network: ping-pong over %zu sizes (1 to %lld B) with %s ...\n", settings.sizes.size(),
                static_cast<long long>(c.largest_bytes), gisim::mpiexec_command(c.mpich, 2).c_str());
    std::fflush(stdout);
    m = gisim::measure_pingpong(c.mpich, settings, kept);
  }
  if (m.clock != "wall") throw gisim::InputError(m.file + ": clock: a calibration needs a real (wall-clock) ping-pong");
  const gisim::NetworkFit fit = gisim::fit_network(m);
  const gisim::PlatformModel platform = gisim::calibrated_platform(fit, m, c.nodes, command, c.out);
  const std::string scratch = c.out + ".work";
  gisim::make_gisim_folder(scratch);
  const std::vector<double> simulated = gisim::simulate_pingpong(platform, settings, scratch);
  gisim::remove_gisim_folder(scratch);
  const std::string md = gisim::network_fit_report_markdown(fit, m, simulated, command);
  {
    std::ofstream r(report + ".partial");
    r << md;
    if (!r) throw gisim::InputError(report + ": cannot write the fit report");
  }
  gisim::save_platform_model(platform, c.out);
  std::filesystem::rename(report + ".partial", report);
  std::cout << md << "\nCalibrated platform: " << c.out << "\nFit report: " << report << "\n";
  return 0;
}

std::string command_text(int argc, char** argv) {
  std::string out = "gisim";
  for (int i = 1; i < argc; ++i) out += std::string(" ") + argv[i];
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return out + " (" + stamp + ")";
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
  run->add_option("--slave-device", slave_device, "physical traffic: this device model for the slaves instead of the scenario's");
  gisim::MpichLaunch run_mpich;
  run->add_option("--hostfile", run_mpich.hostfile, "--backend mpich: hydra hostfile (mpiexec -f), one host[:ranks] per line");
  run->add_option("--launcher-arg", run_mpich.arguments,
                  "--backend mpich: one argument passed to mpiexec as is (repeat; write --launcher-arg=-genv for a leading dash)");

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

  NetworkCalibrationCommand net;
  auto* calibrate_network = app.add_subcommand(
      "calibrate-network",
      "Measure a real MPICH ping-pong between two ranks, fit latency, bandwidth, per-message overhead, the "
      "eager/rendezvous switch and SMPI's size factors, and write a switched_cluster platform (every value measured)");
  calibrate_network->add_option("--out", net.out, "platform model JSON to write")->required();
  calibrate_network->add_option("--report", net.report, "fit report (Markdown) with residuals per size (default: OUT's stem + _fit.md)");
  calibrate_network->add_option("--measurement", net.measurement, "where to keep the raw ping-pong JSON (default: OUT's stem + _pingpong.json)");
  calibrate_network->add_option("--from-measurement", net.from_measurement, "fit a ping-pong JSON measured before instead of running one")
      ->check(CLI::ExistingFile);
  calibrate_network->add_option("--hostfile", net.mpich.hostfile, "hydra hostfile placing the two ranks (mpiexec -f)");
  calibrate_network->add_option("--launcher-arg", net.mpich.arguments,
                                "one argument passed to mpiexec as is (repeat; write --launcher-arg=-genv for a leading dash)");
  calibrate_network->add_option("--nodes", net.nodes, "hosts in the written platform (master included)")
      ->check(CLI::Range(2, 1 << 20))->capture_default_str();
  calibrate_network->add_option("--largest", net.largest_bytes, "largest message size in bytes (ladder from 1 B, 4 sizes per doubling)")
      ->check(CLI::Range(std::int64_t(64), std::int64_t(1) << 30))->capture_default_str();
  calibrate_network->add_option("--repeats", net.repeats, "round trips timed per size (fewer above 64 MiB per size)")
      ->check(CLI::Range(3, 100000))->capture_default_str();

  CLI11_PARSE(app, argc, argv);
  try {
    if (run->parsed()) return run_command(scenario_path, backend, output, slave_device, run_mpich);
    if (calibrate_network->parsed()) return calibrate_network_command(net, command_text(argc, argv));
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
