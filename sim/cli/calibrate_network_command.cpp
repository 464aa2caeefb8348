// gisim calibrate-network: a real MPICH ping-pong (or a kept measurement), fitted, re-simulated on
// the written platform, and reported with residuals per size.
#include "cli/commands.hpp"

#include "frontend/calibration/bucket_fit.hpp"
#include "frontend/calibration/network_fit.hpp"
#include "frontend/calibration/pingpong_run.hpp"
#include "frontend/calibration/train_fit.hpp"
#include "frontend/input/output_guard.hpp"
#include "frontend/input/platform_model.hpp"
#include "frontend/input/result_folder.hpp"
#include "json_reader.hpp"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

namespace gisim::cli {
namespace {

struct NetworkCalibrationRequest {
  std::string out, report, measurement, from_measurement;
  MpichLaunch mpich;
  int nodes = 2, repeats = 20, window = 16;
  std::string token_bucket = "auto";
  std::int64_t largest_bytes = 2 << 20;
};

PingPongMeasurement measured_or_kept(const NetworkCalibrationRequest& c, const std::string& stem,
                                     PingPongSettings& settings) {
  if (!c.from_measurement.empty()) {
    PingPongMeasurement m = load_pingpong_measurement(c.from_measurement);
    settings.sizes.clear();
    for (const auto& s : m.sizes) settings.sizes.push_back(s.bytes);
    return m;
  }
  const std::string kept = c.measurement.empty() ? stem + "_pingpong.json" : c.measurement;
  std::printf("gisim calibrate-network: ping-pong over %zu sizes (1 to %lld B) with %s ...\n", settings.sizes.size(),
              static_cast<long long>(c.largest_bytes), mpiexec_command(c.mpich, 2).c_str());
  std::fflush(stdout);
  return measure_pingpong(c.mpich, settings, kept);
}

int calibrate_network_command(const NetworkCalibrationRequest& c, const std::string& command) {
  const std::filesystem::path out_path(c.out);
  const std::string stem = (out_path.parent_path() / out_path.stem()).string();
  const std::string report = c.report.empty() ? stem + "_fit.md" : c.report;
  const std::string kept_measurement = !c.from_measurement.empty() ? ""
                                       : c.measurement.empty()     ? stem + "_pingpong.json"
                                                                   : c.measurement;
  std::vector<NamedPath> outputs = file_output(c.out, "--out");
  for (auto& written : {file_output(report, "--report"), file_output(kept_measurement, "--measurement"),
                        folder_output(c.out + ".work", "--out")})
    outputs.insert(outputs.end(), written.begin(), written.end());
  check_outputs_apart_from_inputs(outputs,
                                  {{c.from_measurement, "--from-measurement"}, {c.mpich.hostfile, "--hostfile"}});
  if (!c.mpich.hostfile.empty()) require_regular_file(c.mpich.hostfile, "--hostfile");
  PingPongSettings settings;
  settings.sizes = default_size_ladder(c.largest_bytes);
  settings.repeats = c.repeats;
  settings.window = c.window;
  const PingPongMeasurement m = measured_or_kept(c, stem, settings);
  if (m.clock != "wall") throw InputError(m.file + ": clock: a calibration needs a real (wall-clock) ping-pong");
  const NetworkFit pingpong_fit = fit_network(m);
  // A shaper found by the burst probe: the platform's link is the line without it, and the bucket
  // paces it; the trains it explains are not written beside it.
  std::string bucket_md;
  std::optional<BucketFit> bucket;
  std::optional<UnshapedPingPong> unshaped;
  if (c.token_bucket == "auto" && !m.probe.empty()) {
    bucket = fit_token_bucket(m);
    if (bucket->shaped) unshaped = without_shaper(m, bucket->bucket);
    bucket_md = bucket_fit_report_markdown(*bucket, m, unshaped ? unshaped->replaced : std::vector<std::int64_t>{});
  }
  const NetworkFit fit = unshaped ? fit_network(unshaped->measurement) : pingpong_fit;
  PlatformModel platform = calibrated_platform(fit, m, c.nodes, command, c.out);
  if (unshaped) {
    platform.token_bucket = bucket->bucket;
    platform.token_bucket_origin = "measured: " + command + " (burst probe: trains of " +
                                   std::to_string(m.probe.message_bytes) + "-byte messages after " +
                                   std::to_string(int(std::lround(m.probe.pause_s * 1e3))) + " ms idle)";
  }
  std::string trains_md;
  if (m.stream_window > 0) {
    const TrainFit trains = fit_trains(m, pingpong_fit);
    if (!unshaped) platform.train_gaps = trains.one_way;
    platform.train_gaps_origin = "measured: " + command + " (streams of " + std::to_string(m.stream_window) +
                                 " back-to-back messages one way: gaps between arrivals, fitted per size)";
    trains_md = train_fit_report_markdown(trains, fit, m);
  }
  const std::string scratch = c.out + ".work";
  make_gisim_folder(scratch);
  const std::vector<double> simulated = simulate_pingpong(platform, settings, scratch);
  remove_gisim_folder(scratch);
  // On a shaped link the residuals' model is the line alone and the simulated ping-pong is paced by
  // the bucket: the latter is the check of both against what was measured.
  const std::string md = network_fit_report_markdown(fit, m, simulated, command) +
                         (bucket_md.empty() ? "" : "\n" + bucket_md) + (trains_md.empty() ? "" : "\n" + trains_md);
  save_platform_model(platform, c.out);
  write_text_atomically(report, md);
  std::cout << md << "\nCalibrated platform: " << c.out << "\nFit report: " << report << "\n";
  return kExitDone;
}

}  // namespace

void add_calibrate_network_command(CLI::App& app, Subcommands& out) {
  auto net = std::make_shared<NetworkCalibrationRequest>();
  auto* c = app.add_subcommand(
      "calibrate-network",
      "Measure a real MPICH ping-pong between two ranks, fit latency, bandwidth, per-message overhead, the "
      "eager/rendezvous switch and SMPI's size factors, and write a switched_cluster platform (every value measured)");
  c->add_option("--out", net->out, "platform model JSON to write")->required();
  c->add_option("--report", net->report,
                "fit report (Markdown) with residuals per size (default: OUT's stem + _fit.md)");
  c->add_option("--measurement", net->measurement,
                "where to keep the raw ping-pong JSON (default: OUT's stem + _pingpong.json)");
  c->add_option("--from-measurement", net->from_measurement,
                "fit a ping-pong JSON measured before instead of running one")
      ->check(CLI::ExistingFile);
  c->add_option("--hostfile", net->mpich.hostfile, "hydra hostfile placing the two ranks (mpiexec -f)");
  c->add_option("--launcher-arg", net->mpich.arguments,
                "one argument passed to mpiexec as is (repeat; write --launcher-arg=-genv for a leading dash)");
  c->add_option("--nodes", net->nodes, "hosts in the written platform (master included)")
      ->check(CLI::Range(2, 1 << 20))
      ->capture_default_str();
  c->add_option("--largest", net->largest_bytes,
                "largest message size in bytes (ladder from 1 B, 4 sizes per doubling)")
      ->check(CLI::Range(std::int64_t(64), std::int64_t(1) << 30))
      ->capture_default_str();
  c->add_option("--repeats", net->repeats, "round trips timed per size (fewer above 64 MiB per size)")
      ->check(CLI::Range(3, 100000))
      ->capture_default_str();
  c->add_option("--window", net->window,
                "messages per stream window: trains one way and both ways, fitted into the platform's "
                "message_trains (0: ping-pong only)")
      ->check(CLI::Range(0, 1024) & CLI::Validator(
                                        [](std::string& v) {
                                          return v == "1" ? std::string("a train needs at least 2 messages (0: none)")
                                                          : std::string();
                                        },
                                        "0 or 2-1024"))
      ->capture_default_str();
  c->add_option("--token-bucket", net->token_bucket,
                "auto: fit a token-bucket shaper from the burst probe and, where the link has one, write the "
                "line without it and the bucket (token_bucket) instead of message_trains; off: the ping-pong as "
                "measured")
      ->check(CLI::IsMember({"auto", "off"}))
      ->capture_default_str();
  out.push_back({c, [net](const std::string& command) { return calibrate_network_command(*net, command); }});
}

}  // namespace gisim::cli
