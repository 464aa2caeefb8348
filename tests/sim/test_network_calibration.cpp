// gisim calibrate-network's fit on synthetic ping-pong data whose truth is known: a piecewise
// link (socket-buffer and rendezvous steps), with and without noise, then the fitted platform
// re-simulated by SMPI against that truth.
#include <catch2/catch.hpp>

#include "frontend/calibration/network_fit.hpp"
#include "frontend/calibration/pingpong_run.hpp"
#include "frontend/calibration/train_fit.hpp"
#include "sim_test_support.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>

using namespace gisim;

namespace {

// The truth: 4 us overhead per side, then three regimes of (latency, bandwidth).
constexpr double kOverhead = 4e-6;
constexpr std::int64_t kSmallUpTo = 1024, kEagerUpTo = 65536;

// A loaded machine's loopback: the smallest messages wait for the scheduler (8 ms), the rest are
// memory copies at 3 GB/s.
double loaded_loopback_one_way_s(std::int64_t bytes) {
  return bytes <= 128 ? 8e-3 : 2 * kOverhead + 2e-6 + double(bytes) / 3e9;
}

double true_one_way_s(std::int64_t bytes) {
  const double s = double(bytes);
  if (bytes <= kSmallUpTo) return 2 * kOverhead + 30e-6 + s / 400e6;
  if (bytes <= kEagerUpTo) return 2 * kOverhead + 45e-6 + s / 150e6;
  return 2 * kOverhead + 160e-6 + s / 117e6;  // rendezvous: a handshake more, the wire's rate
}

// Streams on that link: a message behind another waits for the wire at 0.8 of its rate up to the
// eager switch (a shaper's rate below the burst the ping-pong sees) plus 3 us, and at the rate above;
// the later ones in steady state at the rate; both ways at once 10% slower.
constexpr double kWireRate = 117e6, kShapedFactor = 0.8;
double true_second_gap_s(std::int64_t bytes) {
  return bytes <= kEagerUpTo ? 3e-6 + double(bytes) / (kShapedFactor * kWireRate) : double(bytes) / kWireRate;
}
double true_later_gap_s(std::int64_t bytes) { return double(bytes) / kWireRate; }
constexpr double kBothWaysSlowdown = 1.1;
constexpr int kWindow = 16;

// A measurement file as gisim_pingpong writes it; `noise` is a relative error, alternating in sign
// with a size-dependent amplitude, so that it cannot line up with a segment. With streams: the
// streams above, from 1 KiB as gisim_pingpong measures them.
std::string synthetic_measurement(const std::string& name, double noise, double send_overhead_s = kOverhead,
                                  double (*truth)(std::int64_t) = true_one_way_s, bool streams = false) {
  nlohmann::ordered_json doc;
  doc["clock"] = "wall";
  doc["receiver_delay_s"] = 0.004;
  doc["send_overhead_s"] = send_overhead_s;
  int i = 0;
  for (std::int64_t bytes : default_size_ladder(2 << 20)) {
    const double e = noise * std::sin(1.7 * ++i);
    const double t = truth(bytes) * (1 + e);
    doc["sizes"].push_back({{"bytes", bytes},
                            {"round_trips", 20},
                            {"one_way_median_s", t},
                            {"one_way_q25_s", t * 0.98},
                            {"one_way_q75_s", t * 1.02},
                            {"late_receiver_send_s", bytes <= kEagerUpTo ? 6e-6 : 0.0041}});
  }
  doc["pack_photon_s"] = 3e-9;
  doc["unpack_photon_s"] = 5e-9;
  doc["hosts"] = {"alpha", "beta"};
  if (streams) {
    doc["stream_window"] = kWindow;
    for (std::int64_t bytes : default_size_ladder(2 << 20)) {
      if (bytes < 1024) continue;
      doc["streams"].push_back({{"bytes", bytes},
                                {"windows", 10},
                                {"second_gap_s", true_second_gap_s(bytes)},
                                {"steady_gap_s", true_later_gap_s(bytes)},
                                {"both_ways_second_gap_s", kBothWaysSlowdown * true_second_gap_s(bytes)},
                                {"both_ways_steady_gap_s", kBothWaysSlowdown * true_later_gap_s(bytes)}});
    }
  }
  const std::string path = test::scratch_directory(name) + "/pingpong.json";
  test::write_file(path, doc.dump(1));
  return path;
}

double relative_error(double a, double b) { return std::abs(a / b - 1); }

// The ping-pong re-run by SMPI on `platform` gives the measured one-way time at every size.
void check_simulated_pingpong(const PlatformModel& platform, const PingPongMeasurement& m, const std::string& dir,
                              double tolerance) {
  PingPongSettings settings;
  for (const auto& s : m.sizes) settings.sizes.push_back(s.bytes);
  settings.repeats = 3;
  const std::vector<double> simulated = simulate_pingpong(platform, settings, dir);
  REQUIRE(simulated.size() == m.sizes.size());
  for (std::size_t i = 0; i < simulated.size(); ++i) {
    INFO(m.sizes[i].bytes << " B: simulated " << simulated[i] << " s, measured " << m.sizes[i].one_way_s << " s");
    CHECK(relative_error(simulated[i], m.sizes[i].one_way_s) < tolerance);
  }
}

}  // namespace

TEST_CASE("calibrate-network fit recovers a piecewise link from exact ping-pong data") {
  const PingPongMeasurement m = load_pingpong_measurement(synthetic_measurement("netcal_exact", 0.0));
  const NetworkFit fit = fit_network(m);
  CHECK(fit.eager_threshold_bytes == 65536);
  CHECK_FALSE(fit.eager_at_every_size);
  REQUIRE(fit.segments.size() == 3);
  CHECK(fit.segments[0].last_bytes == 1024);
  CHECK(fit.segments[1].last_bytes == 65536);
  CHECK(fit.message_overhead_s == Approx(kOverhead));
  CHECK(fit.latency_s == Approx(30e-6).epsilon(1e-3));
  CHECK(fit.bandwidth_Bps == Approx(117e6).epsilon(1e-3));
  CHECK(fit.factors.latency[1].factor == Approx(1.5).epsilon(1e-3));
  CHECK(fit.factors.latency[2].factor == Approx(160.0 / 30.0).epsilon(1e-3));
  CHECK(fit.factors.bandwidth[0].factor == Approx(400.0 / 117.0).epsilon(1e-3));
  CHECK(fit.element_cost_s == Approx(4e-9));
  for (const auto& s : m.sizes) {
    INFO(s.bytes << " B");
    CHECK(relative_error(predicted_one_way_s(fit, s.bytes), s.one_way_s) < 1e-3);
  }
}

TEST_CASE("calibrate-network caps a send time that exceeds half a small message's one-way time") {
  // 1-byte sends measured at 30 us while a 1-byte message takes 38 us one way: 2 o would exceed it.
  const PingPongMeasurement m = load_pingpong_measurement(synthetic_measurement("netcal_capped", 0.0, 30e-6));
  const NetworkFit fit = fit_network(m);
  CHECK(fit.overhead_capped);
  CHECK(fit.message_overhead_s == Approx(0.45 * 38e-6).epsilon(1e-3));
  CHECK(fit.latency_s == Approx(0.1 * 38e-6).epsilon(1e-2));
  for (const auto& s : m.sizes) {
    INFO(s.bytes << " B");
    CHECK(relative_error(predicted_one_way_s(fit, s.bytes), s.one_way_s) < 1e-3);
  }
}

TEST_CASE("calibrate-network fit stays within the noise of noisy ping-pong data") {
  const PingPongMeasurement m = load_pingpong_measurement(synthetic_measurement("netcal_noisy", 0.03));
  const NetworkFit fit = fit_network(m);
  CHECK(fit.eager_threshold_bytes == 65536);
  CHECK(fit.bandwidth_Bps == Approx(117e6).epsilon(0.03));
  std::vector<double> truth_errors;
  for (const auto& s : m.sizes)
    truth_errors.push_back(relative_error(predicted_one_way_s(fit, s.bytes), true_one_way_s(s.bytes)));
  std::sort(truth_errors.begin(), truth_errors.end());
  CHECK(truth_errors[truth_errors.size() / 2] < 0.02);  // median, against the truth, not the noisy points
  CHECK(truth_errors.back() < 0.06);
}

TEST_CASE("calibrate-network platform carries every value as measured and SMPI reproduces the ping-pong") {
  const std::string path = synthetic_measurement("netcal_sim", 0.0);
  const PingPongMeasurement m = load_pingpong_measurement(path);
  const NetworkFit fit = fit_network(m);
  const std::string dir = test::scratch_directory("netcal_sim_platform");
  const PlatformModel p = calibrated_platform(fit, m, 4, "gisim calibrate-network --test", dir + "/net.json");
  for (const auto& [name, value] : p.parameters) {
    INFO(name);
    CHECK(value.origin.rfind("measured: gisim calibrate-network --test", 0) == 0);
  }
  save_platform_model(p, dir + "/net.json");
  const PlatformModel back = load_platform_model(dir + "/net.json");
  REQUIRE(back.size_factors.latency.size() == 3);
  CHECK(back.size_factors.latency[2].from_bytes == 65537);
  CHECK(back.value("eager_threshold") == 65537);
  CHECK(back.homogeneous_slaves == 3);  // 4 hosts, the master included

  check_simulated_pingpong(back, m, dir + "/sim", 0.01);
}

TEST_CASE("calibrate-network keeps a slow first segment from capping the simulated bandwidth") {
  // SimGrid bounds a flow by its TCP window over twice the route latency: the base latency must be
  // the quickest segment's, not the first one's 8 ms, or 3 GB/s would be simulated as 0.25 GB/s.
  const std::string path = synthetic_measurement("netcal_loaded", 0.0, kOverhead, loaded_loopback_one_way_s);
  const PingPongMeasurement m = load_pingpong_measurement(path);
  const NetworkFit fit = fit_network(m);
  CHECK(fit.latency_s == Approx(2e-6).epsilon(1e-2));
  const std::string dir = test::scratch_directory("netcal_loaded_platform");
  const PlatformModel p = calibrated_platform(fit, m, 2, "gisim calibrate-network --test", dir + "/net.json");
  check_simulated_pingpong(p, m, dir + "/sim", 0.02);
}

TEST_CASE("calibrate-network refuses ping-pong files with sizes out of order or too few") {
  const std::string dir = test::scratch_directory("netcal_bad");
  nlohmann::json doc = nlohmann::json::parse(test::read_file(synthetic_measurement("netcal_bad_src", 0.0)));
  std::swap(doc["sizes"][3], doc["sizes"][4]);
  test::write_file(dir + "/unordered.json", doc.dump());
  CHECK_THROWS_WITH(load_pingpong_measurement(dir + "/unordered.json"),
                    Catch::Contains("unordered.json") && Catch::Contains("sizes") && Catch::Contains("ascending"));
  doc["sizes"] = nlohmann::json::array();
  test::write_file(dir + "/few.json", doc.dump());
  CHECK_THROWS_WITH(load_pingpong_measurement(dir + "/few.json"), Catch::Contains("at least 6"));
}

TEST_CASE("platform size factors must ascend and are refused with their key path") {
  const std::string dir = test::scratch_directory("netcal_factors");
  nlohmann::json doc = nlohmann::json::parse(test::read_file(test::source_path("platforms/gigabit_beowulf.json")));
  doc["message_size_factors"] = {
      {"latency", {{{"from_bytes", 100}, {"factor", 1.0}}, {{"from_bytes", 50}, {"factor", 2.0}}}},
      {"bandwidth", {{{"from_bytes", 0}, {"factor", 1.0}}}},
      {"origin", "test"}};
  test::write_file(dir + "/p.json", doc.dump());
  CHECK_THROWS_WITH(load_platform_model(dir + "/p.json"), Catch::Contains("p.json") &&
                                                              Catch::Contains("message_size_factors.latency") &&
                                                              Catch::Contains("increasing"));
  doc["message_size_factors"]["latency"] = {{{"from_bytes", 0}, {"factor", 0.0}}};
  test::write_file(dir + "/p.json", doc.dump());
  CHECK_THROWS_WITH(load_platform_model(dir + "/p.json"), Catch::Contains("factor"));
  doc["message_size_factors"]["latency"] = {{{"from_bytes", 0}, {"factor", 2.0}}};
  test::write_file(dir + "/p.json", doc.dump());
  const PlatformModel ok = load_platform_model(dir + "/p.json");
  const auto g = generate_simgrid_platform(ok, 1, dir);
  CHECK(std::find(g.smpirun_config.begin(), g.smpirun_config.end(), "network/model:SMPI") != g.smpirun_config.end());
  CHECK(std::find(g.smpirun_config.begin(), g.smpirun_config.end(), "smpi/lat-factor:0:2") != g.smpirun_config.end());
}

TEST_CASE("gisim calibrate-network fits a kept measurement into a platform and a report with residuals") {
  const std::string measurement = synthetic_measurement("netcal_cli", 0.0);
  const std::string dir = test::scratch_directory("netcal_cli_out");
  const auto r = test::run_command(test::gisim_binary() + " calibrate-network --from-measurement " + measurement +
                                   " --nodes 3 --out " + dir + "/cluster.json");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const PlatformModel p = load_platform_model(dir + "/cluster.json");
  CHECK(p.kind == "switched_cluster");
  CHECK(p.homogeneous_slaves == 2);  // --nodes 3 counts the master
  CHECK(p.value("nic_bandwidth") == Approx(117e6).epsilon(1e-3));
  CHECK(p.parameters.at("nic_latency").origin.find("gisim calibrate-network --from-measurement") != std::string::npos);
  const std::string report = test::read_file(dir + "/cluster_fit.md");
  CHECK_THAT(report, Catch::Contains("| 2097152 |") && Catch::Contains("simulated error"));
}

TEST_CASE("gisim run and calibrate-network refuse rank placement they cannot use") {
  const std::string dir = test::scratch_directory("netcal_cli_bad");
  auto r = test::run_command(test::gisim_binary() + " run " + test::source_path("scenarios/paper_gigabit_sweep.json") +
                             " --hostfile " + dir + "/hosts --output " + dir + "/out");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("--backend mpich"));
  r = test::run_command(test::gisim_binary() + " run " + test::source_path("scenarios/paper_gigabit_sweep.json") +
                        " --backend mpich --hostfile " + dir + "/missing_hosts --output " + dir + "/out");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("missing_hosts") && Catch::Contains("--hostfile"));
  r = test::run_command(test::gisim_binary() + " calibrate-network --hostfile " + dir + "/missing_hosts --out " + dir +
                        "/c.json");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("missing_hosts"));
  CHECK_FALSE(std::filesystem::exists(dir + "/out"));
  CHECK_FALSE(std::filesystem::exists(dir + "/c.json"));
}

TEST_CASE("calibrate-network stream fit recovers a known rate factor for messages behind others") {
  const PingPongMeasurement m =
      load_pingpong_measurement(synthetic_measurement("netcal_streams", 0.0, kOverhead, true_one_way_s, true));
  REQUIRE(m.stream_window == kWindow);
  REQUIRE(m.streams.size() > 30);
  const NetworkFit fit = fit_network(m);
  const TrainFit t = fit_trains(m, fit);
  // Two regimes in the second message's gap, one in the later ones'.
  REQUIRE(t.one_way.second.size() == 2);
  CHECK(t.one_way.second[0].from_bytes == 1024);
  CHECK(t.one_way.second[1].from_bytes == kEagerUpTo + 1);
  CHECK(1.0 / (t.one_way.second[0].seconds_per_byte * kWireRate) == Approx(kShapedFactor).epsilon(1e-3));
  CHECK(t.one_way.second[0].intercept_s == Approx(3e-6).epsilon(1e-2));
  REQUIRE(t.one_way.later.size() == 1);
  CHECK(1.0 / (t.one_way.later[0].seconds_per_byte * kWireRate) == Approx(1.0).epsilon(1e-3));
  for (const auto& s : m.streams) {
    INFO(s.bytes << " B");
    CHECK(relative_error(gap_s(t.one_way.second, s.bytes), true_second_gap_s(s.bytes)) < 1e-3);
    CHECK(relative_error(gap_s(t.one_way.later, s.bytes), true_later_gap_s(s.bytes)) < 1e-3);
    CHECK(relative_error(gap_s(t.both_ways.later, s.bytes), kBothWaysSlowdown * true_later_gap_s(s.bytes)) < 1e-3);
  }
  CHECK(gap_s(t.one_way.second, 512) == 0.0);  // below the streams' sizes nothing is paced
  // A gap measured as nothing is noise, left out of the fit rather than followed to zero.
  PingPongMeasurement zeroed = m;
  zeroed.streams[5].second_gap_s = 0;
  CHECK(relative_error(gap_s(fit_trains(zeroed, fit).one_way.second, m.streams[5].bytes),
                       true_second_gap_s(m.streams[5].bytes)) < 1e-3);
  // A message alone holds the link for the ping-pong fit's one-way time less the overheads; the
  // ping-pong fit alone prices a following message at its marginal time on a shared link.
  for (std::int64_t bytes : {64, 4096, 1 << 20}) {
    INFO(bytes << " B");
    CHECK(gap_s(t.one_way.alone, bytes) == Approx(true_one_way_s(bytes) - 2 * kOverhead).epsilon(1e-3));
  }
  CHECK(pingpong_fit_gap_s(fit, 4096) == Approx(4096 / 150e6).epsilon(1e-3));
}

TEST_CASE("calibrate-network refuses stream files out of order or too short to fit") {
  const std::string dir = test::scratch_directory("netcal_streams_bad");
  nlohmann::json doc = nlohmann::json::parse(
      test::read_file(synthetic_measurement("netcal_streams_bad_src", 0.0, kOverhead, true_one_way_s, true)));
  std::swap(doc["streams"][3], doc["streams"][4]);
  test::write_file(dir + "/unordered.json", doc.dump());
  CHECK_THROWS_WITH(load_pingpong_measurement(dir + "/unordered.json"),
                    Catch::Contains("unordered.json") && Catch::Contains("streams") && Catch::Contains("ascending"));
  doc["streams"] = {doc["streams"][0], doc["streams"][1]};
  test::write_file(dir + "/short.json", doc.dump());
  const PingPongMeasurement few = load_pingpong_measurement(dir + "/short.json");
  CHECK_THROWS_WITH(fit_trains(few, fit_network(few)),
                    Catch::Contains("short.json") && Catch::Contains("streams") && Catch::Contains("at least 3"));
  doc["stream_window"] = 1;
  test::write_file(dir + "/window.json", doc.dump());
  CHECK_THROWS_WITH(load_pingpong_measurement(dir + "/window.json"),
                    Catch::Contains("stream_window") && Catch::Contains("at least 2"));
}

TEST_CASE("gisim calibrate-network writes the streams' gaps into the platform and both fits' residuals") {
  const std::string measurement = synthetic_measurement("netcal_cli_streams", 0.0, kOverhead, true_one_way_s, true);
  const std::string dir = test::scratch_directory("netcal_cli_streams_out");
  const auto r = test::run_command(test::gisim_binary() + " calibrate-network --from-measurement " + measurement +
                                   " --out " + dir + "/cluster.json");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const PlatformModel p = load_platform_model(dir + "/cluster.json");
  REQUIRE(p.train_gaps.second.size() == 2);
  CHECK(p.train_gaps_origin.find("streams of 16") != std::string::npos);
  CHECK(p.host_costs().train_gaps.later.size() == 1);
  const std::string report = test::read_file(dir + "/cluster_fit.md");
  CHECK_THAT(report, Catch::Contains("## Streams: trains of 16") &&
                         Catch::Contains("ping-pong fit: median abs. error") && Catch::Contains("| 2097152 |"));
  const auto refused = test::run_command(test::gisim_binary() + " calibrate-network --window 1 --from-measurement " +
                                         measurement + " --out " + dir + "/never.json");
  CHECK(refused.exit_code == 64);
  CHECK_THAT(refused.output, Catch::Contains("--window") && Catch::Contains("at least 2"));
  CHECK_FALSE(std::filesystem::exists(dir + "/never.json"));
}

TEST_CASE("platform message trains are refused with their key path where malformed") {
  const std::string dir = test::scratch_directory("netcal_trains_block");
  nlohmann::json doc = nlohmann::json::parse(test::read_file(test::source_path("platforms/gigabit_beowulf.json")));
  const nlohmann::json segment = {{"from_bytes", 1024}, {"intercept_s", 0.0}, {"seconds_per_byte", 1e-8}};
  doc["message_trains"] = {
      {"alone", {segment}}, {"second_gap", {segment, segment}}, {"later_gap", {segment}}, {"origin", "test"}};
  test::write_file(dir + "/p.json", doc.dump());
  CHECK_THROWS_WITH(load_platform_model(dir + "/p.json"), Catch::Contains("p.json") &&
                                                              Catch::Contains("message_trains.second_gap") &&
                                                              Catch::Contains("increasing"));
  doc["message_trains"]["second_gap"] = {segment};
  doc["message_trains"]["later_gap"][0]["seconds_per_byte"] = -1;
  test::write_file(dir + "/p.json", doc.dump());
  CHECK_THROWS_WITH(load_platform_model(dir + "/p.json"), Catch::Contains("seconds_per_byte"));
  doc["message_trains"]["later_gap"] = {segment};
  test::write_file(dir + "/p.json", doc.dump());
  const PlatformModel ok = load_platform_model(dir + "/p.json");
  CHECK(gap_s(ok.train_gaps.later, 2048) == Approx(2048e-8));
  save_platform_model(ok, dir + "/back.json");
  CHECK(load_platform_model(dir + "/back.json").train_gaps.second.size() == 1);
}
