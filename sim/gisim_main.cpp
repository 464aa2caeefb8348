// gisim: the command-line front end. Thin by design: it parses, validates, launches and writes;
// the model lives in the frame-cycle program and the platform files.
// Exit status, one per class (README.md): 0 done, 1 the run failed, 2 bad input (nothing ran or
// was written), 64 usage error (the command line itself).
#include "calibration.hpp"
#include "device_model.hpp"
#include "generated_docs.hpp"
#include "install_paths.hpp"
#include "json_reader.hpp"
#include "map_products.hpp"
#include "network_calibration.hpp"
#include "pingpong_run.hpp"
#include "photon_map_file.hpp"
#include "kernels_info.hpp"
#include "progress_display.hpp"
#include "result_folder.hpp"
#include "run_status.hpp"
#include "scenario.hpp"
#include "scenario_run.hpp"
#include "smpi_options.hpp"
#include "sweep_shard.hpp"
#include "scene_loader.hpp"
#include "whole_scene_map.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

namespace {

// Each cell's photon-map error beside its frame time, when the scenario measures accuracy.
void print_cell_accuracy(const std::vector<gisim::CellSummary>& cells) {
  if (cells.empty() || !cells.front().accuracy) return;
  std::printf("%8s %9s %14s %13s %9s %12s  %s\n", "slaves", "photons", "frame_ms", "rms_rel_err", "bias",
              "mean_r_k", "density rule (reference)");
  for (const auto& c : cells) {
    const auto& a = *c.accuracy;
    if (a.points == 0)  // no closed form: the gather radius only
      std::printf("%8d %9lld %14.3f %13s %9s %12.5g  %s (%s)\n", c.machines, static_cast<long long>(c.photons),
                  c.mean_ms, "-", "-", a.mean_radius, a.density_rule.c_str(), a.reference.c_str());
    else
      std::printf("%8d %9lld %14.3f %13.4f %+9.4f %12.5g  %s (%s)\n", c.machines, static_cast<long long>(c.photons),
                  c.mean_ms, a.rms_rel_error, a.bias, a.mean_radius, a.density_rule.c_str(), a.reference.c_str());
  }
  std::printf("(frame_ms: mean per frame on the %s clock; errors: the last frame's map at %zu points; r_k in scene "
              "units)\n",
              cells.front().clock.c_str(), cells.front().accuracy->points);
}

gisim::PhotonMapFile read_map_input(const std::string& path) {
  try {
    return gisim::read_photon_map_file(path);
  } catch (const std::runtime_error& e) {
    throw gisim::InputError(e.what());
  }
}

int query_command(const std::string& map_path, const std::string& points_path, std::uint32_t k, double radius,
                  const std::string& scene_path, std::uint64_t photons) {
  gisim::DensityRule rule;
  if (radius > 0) {
    rule.kind = gisim::DensityRuleKind::FixedRadius;
    rule.radius = float(radius);
  } else {
    rule.k = k;
  }
  if (const std::string problem = gisim::density_rule_problem(rule); !problem.empty())
    throw gisim::InputError((radius > 0 ? "--radius: " : "--k: ") + problem);
  const auto points = gisim::read_query_points(points_path);
  const gisim::PhotonMapFile file = read_map_input(map_path);
  std::optional<gisim::Scene> scene;
  if (!scene_path.empty()) {
    scene = gisim::load_scene(scene_path);
    rule.boundary_correction = true;
  }
  const gisim::PhotonMap map(file.hits);
  std::cout << gisim::irradiance_table_csv(map, scene ? &*scene : nullptr, rule,
                                           double(photons ? photons : file.emitted), points);
  std::fprintf(stderr, "%s: %zu hits, %zu points, %s; irradiance in W per scene unit squared\n", map_path.c_str(),
               map.size(), points.size(), gisim::density_rule_label(rule).c_str());
  return 0;
}

int render_command(const std::string& input, const std::string& scene_path, std::int64_t photons, std::uint32_t k,
                   bool irradiance_view, const std::string& png) {
  if (k < gisim::kMinDensityNeighbours)
    throw gisim::InputError("--k: " + std::to_string(k) + " neighbours; the k-NN estimate needs k >= 3");
  const bool is_map = input.size() > 5 && input.substr(input.size() - 5) == ".hits";
  std::vector<gisim::Hit> hits;
  gisim::Scene scene;
  if (is_map) {
    if (scene_path.empty()) throw gisim::InputError(input + ": a photon map needs --scene SCENE.json to render from");
    scene = gisim::load_scene(scene_path);
    hits = read_map_input(input).hits;
  } else {
    const gisim::Scenario s = gisim::load_scenario(input);
    if (s.cycle.traffic != "physical")
      throw gisim::InputError(input + ": cycle.traffic is \"worst_case\": no scene to render; use a physical scenario");
    scene = gisim::load_scene(s.physical.scene_file);
    const std::int64_t n = photons > 0 ? photons : s.photons.back();
    hits = gisim::trace_whole_scene_map(scene, std::uint32_t(n), s.physical.seed, 0, s.cycle.bounce_limit);
  }
  const gisim::PhotonMap map(std::move(hits));
  gisim::render_map_png(scene, map, k, irradiance_view, png);
  std::printf("%s: %dx%d from the camera of %s, %zu hits, k = %u\n", png.c_str(), scene.camera.width,
              scene.camera.height, scene.source.c_str(), map.size(), k);
  return 0;
}
constexpr int kExitRunFailed = 1;
constexpr int kExitBadInput = 2;
constexpr int kExitUsage = 64;  // sysexits.h EX_USAGE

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
  bool keep_work = false;
  gisim::MpichLaunch mpich;  // --hostfile, --launcher-arg
};

int run_command(const RunRequest& q) {
  gisim::Scenario scenario = gisim::load_scenario(q.scenario_path);
  if (!q.slave_device.empty()) {
    if (scenario.cycle.traffic != "physical")
      throw gisim::InputError("--slave-device: " + q.scenario_path + " runs worst-case traffic, which uses no device");
    gisim::require_regular_file(q.slave_device, "--slave-device");
    scenario.physical.slave_device = gisim::kernels::load_device_model(q.slave_device);
  }
  const gisim::Backend backend = q.backend == "mpich" ? gisim::Backend::Mpich : gisim::Backend::Smpi;
  if (backend != gisim::Backend::Mpich && (!q.mpich.hostfile.empty() || !q.mpich.arguments.empty()))
    throw gisim::InputError("--hostfile and --launcher-arg place real ranks: they need --backend mpich");
  if (!q.mpich.hostfile.empty()) gisim::require_regular_file(q.mpich.hostfile, "--hostfile");
  gisim::LaunchOptions options;
  options.smpi = smpi_cfg_options(q.smpi_cfg, q.backend);
  options.mpich = q.mpich;
  const bool sharded = !q.shard.empty();
  const gisim::ShardSpec shard = sharded ? gisim::parse_shard(q.shard, "--shard") : gisim::ShardSpec{};
  const std::string out_dir = !q.output.empty() ? q.output
                              : sharded         ? gisim::default_shard_directory(scenario, shard)
                                                : scenario.output_directory;
  if (!q.output.empty() || sharded) gisim::check_result_folder(out_dir, scenario.input_files, "--output");
  const std::string scratch = out_dir + ".work";
  gisim::make_gisim_folder(scratch);
  gisim::ProgressDisplay display("gisim run " + scenario.name);
  options.status = [&](const gisim::LaunchStatus& s) { display.note(gisim::status_line(s)); };
  const gisim::ProgressCallback no_cell_progress;  // the status lines say it, with an ETA that excludes setup
  gisim::ScenarioResult result;
  try {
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
    result = gisim::run_scenario(scenario, backend, scratch, no_cell_progress, options);
  } catch (const gisim::LaunchInterrupted&) {
    throw;  // its message says where the work folder is
  } catch (...) {
    // A failed run leaves nothing behind unless asked: the scratch folder is for debugging only.
    if (q.keep_work)
      std::fprintf(stderr, "gisim: the failed run's scratch folder is kept (--keep-work): %s\n", scratch.c_str());
    else
      gisim::remove_gisim_folder(scratch);
    throw;
  }
  display.finish();
  gisim::write_scenario_results(scenario, result, backend, out_dir);
  gisim::remove_gisim_folder(scratch);
  if (!result.comparison_markdown.empty()) std::cout << result.comparison_markdown << "\n";
  print_cell_accuracy(result.cells);
  for (const auto& w : result.warnings) std::printf("warning: %s\n", w.c_str());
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

// Regenerates the marked tables of each file in place (docs --write), or says which are stale.
int docs_command(const std::vector<std::string>& files, bool write) {
  int stale = 0;
  for (const auto& file : files) {
    std::ifstream in(file);
    if (!in) throw gisim::InputError(file + ": cannot read");
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string regenerated = gisim::with_generated_blocks(text, file);
    if (regenerated == text) continue;
    if (!write) {
      std::printf("%s: generated tables differ from the specs (gisim docs --write %s)\n", file.c_str(), file.c_str());
      ++stale;
      continue;
    }
    std::ofstream(file + ".partial") << regenerated;
    std::filesystem::rename(file + ".partial", file);
    std::printf("%s: generated tables rewritten\n", file.c_str());
  }
  return stale > 0 ? kExitRunFailed : 0;
}

int calibrate_command(gisim::CalibrationOptions options, const std::string& out, const std::string& report) {
  options.scratch_directory = out + ".work";
  gisim::make_gisim_folder(options.scratch_directory);
  options.report_file = report;
  gisim::ProgressDisplay display("gisim calibrate: iterations");
  const auto result =
      gisim::calibrate_platform(options, [&](std::size_t d, std::size_t t) { display.update(d, t); });
  display.finish();
  gisim::remove_gisim_folder(options.scratch_directory);
  const gisim::PlatformModel prior = gisim::load_platform_model(options.platform_file);
  const std::string md = gisim::calibration_report_markdown(options, result, prior);
  std::filesystem::create_directories(std::filesystem::absolute(report).parent_path());
  std::filesystem::create_directories(std::filesystem::absolute(out).parent_path());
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
  app.set_version_flag("--version", "gisim " GISIM_VERSION);
  app.footer("Exit status: 0 done, 1 the run failed, 2 bad input (file, key path and allowed range named), "
             "64 usage error.\nData (platforms/, scenarios/): GISIM_DATA_DIR, else ../share/gisim beside bin/gisim.");

  std::string scenario_path;
  RunRequest req;
  auto* run = app.add_subcommand("run", "Run a scenario (on SimGrid SMPI by default) and write its results");
  run->add_option("SCENARIO", req.scenario_path,
                  "scenario JSON file (default: the paper's Tables 5 and 6, scenarios/paper_vm_sweep.json in gisim's data)");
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
  run->add_flag("--keep-work", req.keep_work, "keep the scratch folder <output>.work of a failed run (and say where)");
  run->add_option("--slave-device", req.slave_device,
                  "physical traffic: this device model for the slaves instead of the scenario's");
  validate->add_option("SCENARIO", scenario_path, "scenario JSON file")->required();

  run->add_option("--hostfile", req.mpich.hostfile, "--backend mpich: hydra hostfile (mpiexec -f), one host[:ranks] per line");
  run->add_option("--launcher-arg", req.mpich.arguments,
                  "--backend mpich: one argument passed to mpiexec as is (repeat; write --launcher-arg=-genv for a leading dash)");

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

  std::vector<std::string> shard_folders;
  std::string merge_output;
  auto* merge = app.add_subcommand("merge", "Join the shard folders of `gisim run --shard` into one run's results");
  merge->add_option("SCENARIO", scenario_path, "the scenario the shards ran")->required();
  merge->add_option("SHARDS", shard_folders, "every shard folder, in any order")->required();
  merge->add_option("--output", merge_output, "results folder (default: the scenario's \"output\")");

  // Inputs default to gisim's data; outputs to results/runs/ under the current folder, so a
  // calibration never replaces a committed file unless --out/--report name it.
  gisim::CalibrationOptions cal;
  cal.fitted = {"master_message_overhead", "bridge_latency", "bridge_bandwidth", "master_element_cost"};
  cal.polish_median_evaluations = 120;
  std::string cal_out = "results/runs/calibration/vm_alpha_calibrated.json";
  std::string cal_report = "results/runs/calibration/vm_alpha_fit.md";
  auto* calibrate = app.add_subcommand(
      "calibrate", "Fit up to four platform parameters to the even-photon rows of the paper's Table 6");
  calibrate->add_option("--platform", cal.platform_file, "prior platform model (default: platforms/vm_alpha.json in gisim's data)");
  calibrate->add_option("--table6", cal.table6_file,
                        "paper's Table 6 (ms per frame) CSV (default: scenarios/paper/table6_ms.csv in gisim's data)");
  calibrate->add_option("--table5", cal.table5_file,
                        "paper's Table 5 (FPS) CSV, reported only (default: scenarios/paper/table5_fps.csv in gisim's data)");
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

  std::string map_path, points_path, query_scene;
  std::uint32_t query_k = 50;
  double query_radius = 0;
  std::uint64_t query_photons = 0;
  auto* query = app.add_subcommand("query", "Print the irradiance a photon map (.hits) estimates at given points (CSV)");
  query->add_option("MAP", map_path, "photon map file written by a run (photon_maps/cellN.hits)")->required();
  query->add_option("--points", points_path, "CSV with the header x,y,z,nx,ny,nz, one point per line")->required();
  auto* qk = query->add_option("--k", query_k, "k nearest photons per estimate (>= 3)")->capture_default_str();
  query->add_option("--radius", query_radius, "fixed gather radius (scene units) instead of k nearest")->excludes(qk);
  query->add_option("--scene", query_scene, "scene JSON: clip each gather disc to its surface (boundary correction)");
  query->add_option("--photons", query_photons, "photons emitted (default: the map's header)");

  std::string render_input, render_scene, render_png;
  std::int64_t render_photons = 0;
  std::uint32_t render_k = 50;
  bool render_irradiance = false;
  auto* render = app.add_subcommand("render", "Write a PNG of a photon map (or of a scenario's scene) from the scene's camera");
  render->add_option("INPUT", render_input, "physical scenario JSON (traces its map here) or a .hits photon map")
      ->required();
  render->add_option("--scene", render_scene, "scene JSON (needed with a .hits map)");
  render->add_option("--photons", render_photons, "scenario: photons to trace (default: the sweep's largest)")
      ->check(CLI::Range(std::int64_t(1), std::int64_t(1) << 31));
  render->add_option("--k", render_k, "k nearest photons per pixel (>= 3)")->capture_default_str();
  render->add_option("--out", render_png, "PNG file to write")->required();
  render->add_flag("--irradiance", render_irradiance, "show E/pi as if every diffuse albedo were 1 (black surfaces too)");

  std::vector<std::string> doc_files;
  bool docs_write = false;
  auto* docs = app.add_subcommand("docs", "Check (or --write) the READMEs' tables generated from the loaders' specs");
  docs->add_option("FILE", doc_files, "Markdown files with generated blocks")->required();
  docs->add_flag("--write", docs_write, "rewrite the generated tables in place");

  std::string kernels_device = "auto";
  auto* kernels_info = app.add_subcommand("kernels-info", "Say which kernel back end a device choice picks here, and why");
  kernels_info->add_option("DEVICE", kernels_device, "auto, cuda or cpu (cuda: exit 1 when unusable)")
      ->check(CLI::IsMember({"auto", "cuda", "cpu"}));

  std::string platform_file, platform_out;
  int platform_slaves = 1;
  auto* platform = app.add_subcommand(
      "platform", "Write the SimGrid platform, hostfile and smpirun options gisim would use for N slaves");
  platform->add_option("PLATFORM", platform_file, "platform model JSON (platforms/)")->required();
  platform->add_option("--slaves", platform_slaves, "slave count")->required()->check(CLI::Range(1, 1 << 20));
  platform->add_option("--out", platform_out, "folder to write platform.xml, hostfile and smpirun_cfg.txt into")
      ->required();
  platform->add_option("--smpi-cfg", req.smpi_cfg, "an smpirun option KEY:VALUE (repeatable)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int status = app.exit(e);  // prints --help, --version or the usage error
    return status == 0 ? 0 : kExitUsage;
  }
  try {
    if (run->parsed()) {
      if (req.scenario_path.empty()) req.scenario_path = gisim::data_directory() + "/scenarios/paper_vm_sweep.json";
      return run_command(req);
    }
    if (validate->parsed()) return validate_command(scenario_path, req);
    if (calibrate_network->parsed()) return calibrate_network_command(net, command_text(argc, argv));
    if (merge->parsed()) return merge_command(scenario_path, shard_folders, merge_output);
    if (platform->parsed()) return platform_command(platform_file, platform_slaves, platform_out, req.smpi_cfg);
    if (query->parsed())
      return query_command(map_path, points_path, query_k, query_radius, query_scene, query_photons);
    if (render->parsed()) return render_command(render_input, render_scene, render_photons, render_k, render_irradiance, render_png);
    if (calibrate->parsed()) {
      const std::pair<std::string*, const char*> defaults[] = {{&cal.platform_file, "/platforms/vm_alpha.json"},
                                                               {&cal.table6_file, "/scenarios/paper/table6_ms.csv"},
                                                               {&cal.table5_file, "/scenarios/paper/table5_fps.csv"}};
      for (const auto& [input, in_data] : defaults)
        if (input->empty()) {
          cal.display_root = gisim::data_directory();  // the report names data files relative to it
          *input = cal.display_root + in_data;
        }
      return calibrate_command(cal, cal_out, cal_report);
    }
    if (docs->parsed()) return docs_command(doc_files, docs_write);
    if (kernels_info->parsed()) {
      gisim::kernels::print_kernels_info(kernels_device, std::cout);
      return 0;
    }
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
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gisim: failed: %s\n", e.what());
    return kExitRunFailed;
  }
  return 0;
}
