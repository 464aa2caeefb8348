// Token-bucket shapers (common/token_bucket.hpp, rank/shaped_links.hpp,
// frontend/calibration/bucket_fit.hpp): the fluid rule on a given clock, the burst probe's fit on
// data whose truth is known, the ping-pong without its shaper, the platform block, and a bucket
// reaching the simulated frame cycle.
#include <catch2/catch.hpp>

#include "common/token_bucket.hpp"
#include "frontend/calibration/bucket_fit.hpp"
#include "frontend/input/platform_model.hpp"
#include "rank/shaped_links.hpp"
#include "sim_test_support.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>

using namespace gisim;

namespace {

// 1 Gbit/s of TCP goodput, a 256 KB bucket, a 2.5 GB/s line.
TokenBucket gigabit_bucket() {
  TokenBucket b;
  b.rate_Bps = 119.5e6;
  b.burst_bytes = 256000;
  b.line_Bps = 2.5e9;
  return b;
}

// The probe's trains as gisim_pingpong sends them: one 1-byte message, then 1 to 256 of 16 KiB.
nlohmann::ordered_json probe_block(const TokenBucket& truth, double fixed_s) {
  nlohmann::ordered_json trains = nlohmann::ordered_json::array();
  // A full bucket runs dry after burst line / (line - R) bytes: it fills while they pass.
  const double dry_at = truth.burst_bytes * truth.line_Bps / (truth.line_Bps - truth.rate_Bps);
  auto time_of = [&](double x) {
    double t = fixed_s + x / truth.line_Bps;
    if (!truth.empty()) t += std::max(0.0, x - dry_at) * (1 / truth.rate_Bps - 1 / truth.line_Bps);
    return t;
  };
  trains.push_back({{"messages", 1}, {"bytes", 1}, {"time_s", time_of(1)}});
  for (int k : {1, 2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64, 96, 128, 192, 256})
    trains.push_back({{"messages", k}, {"bytes", 16384 * k}, {"time_s", time_of(16384.0 * k)}});
  return {{"message_bytes", 16384}, {"pause_s", 0.02}, {"windows", 5}, {"trains", trains}};
}

// A ping-pong measurement on the ladder 1 B-2 MiB: each size's one-way time `one_way(bytes)`, with
// streams (so that a calibration also fits trains) and, where given, the probe.
std::string measurement_file(const std::string& name, double (*one_way)(std::int64_t),
                             const nlohmann::ordered_json& probe) {
  nlohmann::ordered_json doc;
  doc["clock"] = "wall";
  doc["receiver_delay_s"] = 0.004;
  doc["send_overhead_s"] = 3e-6;
  for (std::int64_t bytes : default_size_ladder(2 << 20)) {
    const double t = one_way(bytes);
    doc["sizes"].push_back({{"bytes", bytes},
                            {"round_trips", 20},
                            {"one_way_median_s", t},
                            {"one_way_q25_s", t},
                            {"one_way_q75_s", t},
                            {"late_receiver_send_s", 6e-6}});
  }
  doc["pack_photon_s"] = 3e-9;
  doc["unpack_photon_s"] = 5e-9;
  doc["hosts"] = {"alpha", "beta"};
  doc["stream_window"] = 16;
  for (std::int64_t bytes : default_size_ladder(2 << 20))
    if (bytes >= 1024)
      doc["streams"].push_back({{"bytes", bytes},
                                {"windows", 5},
                                {"second_gap_s", double(bytes) / 119.5e6},
                                {"steady_gap_s", double(bytes) / 119.5e6},
                                {"both_ways_second_gap_s", double(bytes) / 119.5e6},
                                {"both_ways_steady_gap_s", double(bytes) / 119.5e6}});
  if (!probe.is_null()) doc["burst_probe"] = probe;
  const std::string path = test::scratch_directory(name) + "/pingpong.json";
  test::write_file(path, doc.dump(1));
  return path;
}

double line_one_way_s(std::int64_t bytes) { return 10e-6 + double(bytes) / 2.5e9; }
// What a ping-pong through the shaper measures: the line's time while the bucket lasts; from 64 KiB
// on, the steady state in which each message finds only the tokens its reply's trip refilled,
// half its own bytes: s / (2 R).
double shaped_one_way_s(std::int64_t bytes) {
  return bytes < 65536 ? line_one_way_s(bytes) : double(bytes) / (2 * 119.5e6);
}

// Simulated mean frame ms and the master's bytes per frame of test::beowulf_worst_case_cell with
// `bucket` as its token_bucket block (none where null).
std::pair<double, double> worst_case_frame(const std::string& name, const nlohmann::json& bucket, int slaves = 1) {
  const auto cell = test::beowulf_worst_case_cell("token_bucket_" + name, "token_bucket",
                                                  bucket.is_null() ? "" : bucket.dump(), slaves);
  return {std::stod(cell.at("mean_frame_ms")), std::stod(cell.at("master_bytes_per_frame"))};
}

}  // namespace

// How long the rule holds back `bytes` asked to leave at `now` from a bucket with `tokens` at
// `start` (>= now: behind a message still passing), and when its last byte passes.
std::pair<double, double> expected_hold(const TokenBucket& b, double now, double start, double tokens, double bytes) {
  const double at_line = tokens * b.line_Bps / (b.line_Bps - b.rate_Bps);
  if (bytes <= at_line) return {start - now, start + bytes / b.line_Bps};
  const double last_byte = start + tokens / (b.line_Bps - b.rate_Bps) + (bytes - at_line) / b.rate_Bps;
  return {last_byte - bytes / b.line_Bps - now, last_byte};
}

TEST_CASE("a token bucket lets its burst through and holds the rest back to its rate") {
  const TokenBucket b = gigabit_bucket();
  const double refilled_while_passing = b.rate_Bps / b.line_Bps;
  BucketState state;
  CHECK(state.tokens(b, 0.0) == b.burst_bytes);  // a bucket never used is full
  CHECK(state.take(b, 1.0, 200000) == 0.0);      // within the burst: at the line's speed
  const double passed = 1.0 + 200000 / b.line_Bps;
  const double left = b.burst_bytes - 200000 * (1 - refilled_while_passing);
  CHECK(state.tokens(b, passed) == Approx(left));
  // 100,000 B more: more than what is left passes at the line's speed, the rest is held to the rate.
  const auto [hold, last_byte] = expected_hold(b, passed, passed, left, 100000);
  // Between what the rest alone would take at the rate and the whole deficit at the rate.
  CHECK(hold > (100000 - left / (1 - refilled_while_passing)) / b.rate_Bps - 100000 / b.line_Bps);
  CHECK(hold < (100000 - left) / b.rate_Bps);
  CHECK(state.take(b, passed, 100000) == Approx(hold));
  // Empty when that message's last byte passes, then refilling at the rate up to the burst.
  CHECK(state.tokens(b, last_byte) == Approx(0.0).margin(1e-6));
  CHECK(state.tokens(b, last_byte + 1e-3) == Approx(b.rate_Bps * 1e-3));
  CHECK(state.tokens(b, last_byte + 1.0) == b.burst_bytes);
}

TEST_CASE("a receiver's bucket holds back what two senders send it at once") {
  ShapedLinks links(gigabit_bucket(), 3);
  // Ranks 1 and 2 each send 200,000 B to rank 0 at the same moment: each sender's own bucket has
  // the tokens, rank 0's receiving bucket only for the first; the second passes behind it.
  const TokenBucket b = gigabit_bucket();
  CHECK(links.hold_s(1, 0, 1.0, 200000) == 0.0);
  const double behind = 1.0 + 200000 / b.line_Bps;
  const double left = b.burst_bytes - 200000 * (1 - b.rate_Bps / b.line_Bps);
  CHECK(links.hold_s(2, 0, 1.0, 200000) == Approx(expected_hold(b, 1.0, behind, left, 200000).first));
  // A third rank's link to rank 1 is untouched.
  CHECK(links.hold_s(0, 1, 1.0, 200000) == 0.0);
}

TEST_CASE("the burst probe's fit recovers a known token bucket and finds none on a plain link") {
  const TokenBucket truth = gigabit_bucket();
  const std::string shaped = measurement_file("bucket_fit_shaped", line_one_way_s, probe_block(truth, 30e-6));
  const BucketFit fit = fit_token_bucket(load_pingpong_measurement(shaped));
  INFO(fit.verdict);
  CHECK(fit.shaped);
  CHECK(fit.bucket.rate_Bps == Approx(truth.rate_Bps).epsilon(0.01));
  CHECK(fit.bucket.line_Bps == Approx(truth.line_Bps).epsilon(0.05));
  CHECK(fit.bucket.burst_bytes == Approx(truth.burst_bytes).epsilon(0.03));
  CHECK(fit.fixed_s == Approx(30e-6).epsilon(0.05));
  CHECK(fit.relative_rms < 0.01);

  TokenBucket none;
  none.line_Bps = 119.5e6;  // a plain gigabit link: one speed at every train length
  const std::string plain = measurement_file("bucket_fit_plain", line_one_way_s, probe_block(none, 30e-6));
  const BucketFit plain_fit = fit_token_bucket(load_pingpong_measurement(plain));
  INFO(plain_fit.verdict);
  CHECK_FALSE(plain_fit.shaped);
  CHECK_THAT(plain_fit.verdict, Catch::Contains("not shaped"));
}

TEST_CASE("the ping-pong without its shaper keeps the sizes the bucket let through and gives the rest the line") {
  const TokenBucket truth = gigabit_bucket();
  const PingPongMeasurement m =
      load_pingpong_measurement(measurement_file("bucket_unshaped", shaped_one_way_s, probe_block(truth, 30e-6)));
  const UnshapedPingPong u = without_shaper(m, truth);
  REQUIRE_FALSE(u.replaced.empty());
  CHECK(u.replaced.front() >= 16384);
  CHECK(u.replaced.back() == 2 << 20);
  for (std::size_t i = 0; i < m.sizes.size(); ++i) {
    const std::int64_t bytes = m.sizes[i].bytes;
    INFO(bytes << " B: measured " << m.sizes[i].one_way_s << " s, without the shaper "
               << u.measurement.sizes[i].one_way_s);
    if (bytes < u.replaced.front()) CHECK(u.measurement.sizes[i].one_way_s == m.sizes[i].one_way_s);
    // Every size from 64 KiB on was measured at s / (2 R) and is the line's again.
    if (bytes >= 65536) CHECK(u.measurement.sizes[i].one_way_s == Approx(line_one_way_s(bytes)).epsilon(0.01));
  }
}

TEST_CASE("gisim calibrate-network writes a shaped link as its line and its token bucket, or as measured when off") {
  const std::string measurement =
      measurement_file("bucket_cli", shaped_one_way_s, probe_block(gigabit_bucket(), 30e-6));
  const std::string dir = test::scratch_directory("bucket_cli_out");
  const auto r = test::run_command(test::gisim_binary() + " calibrate-network --from-measurement " + measurement +
                                   " --out " + dir + "/shaped.json");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const PlatformModel shaped = load_platform_model(dir + "/shaped.json");
  CHECK(shaped.token_bucket.rate_Bps == Approx(119.5e6).epsilon(0.01));
  CHECK(shaped.token_bucket_origin.find("burst probe") != std::string::npos);
  CHECK(shaped.train_gaps.empty());  // the bucket explains the trains
  CHECK(shaped.host_costs().token_bucket.burst_bytes == shaped.token_bucket.burst_bytes);
  CHECK_THAT(test::read_file(dir + "/shaped_fit.md"),
             Catch::Contains("## Burst probe: a token-bucket shaper") && Catch::Contains("Verdict: shaped"));

  const auto off =
      test::run_command(test::gisim_binary() + " calibrate-network --token-bucket off --from-measurement " +
                        measurement + " --out " + dir + "/as_measured.json");
  REQUIRE(off.exit_code == 0);
  const PlatformModel as_measured = load_platform_model(dir + "/as_measured.json");
  CHECK(as_measured.token_bucket.empty());
  CHECK_FALSE(as_measured.train_gaps.empty());

  const auto refused = test::run_command(test::gisim_binary() + " calibrate-network --token-bucket sometimes " +
                                         "--from-measurement " + measurement + " --out " + dir + "/never.json");
  CHECK(refused.exit_code == 64);
  CHECK_THAT(refused.output, Catch::Contains("--token-bucket"));
  CHECK_FALSE(std::filesystem::exists(dir + "/never.json"));
}

TEST_CASE("platform token buckets are refused with their key path where malformed") {
  const std::string dir = test::scratch_directory("bucket_block");
  nlohmann::json doc = nlohmann::json::parse(test::read_file(test::source_path("platforms/gigabit_beowulf.json")));
  doc["token_bucket"] = {
      {"rate_bytes_per_s", 119.5e6}, {"burst_bytes", 50000}, {"line_bytes_per_s", 100e6}, {"origin", "test"}};
  test::write_file(dir + "/p.json", doc.dump());
  CHECK_THROWS_WITH(load_platform_model(dir + "/p.json"), Catch::Contains("p.json") &&
                                                              Catch::Contains("token_bucket.line_bytes_per_s") &&
                                                              Catch::Contains("above rate_bytes_per_s"));
  doc["token_bucket"]["line_bytes_per_s"] = 2.5e9;
  doc["token_bucket"]["burst_bytes"] = -1;
  test::write_file(dir + "/p.json", doc.dump());
  CHECK_THROWS_WITH(load_platform_model(dir + "/p.json"), Catch::Contains("token_bucket.burst_bytes"));
  doc["token_bucket"]["burst_bytes"] = 50000;
  doc["token_bucket"].erase("origin");
  test::write_file(dir + "/p.json", doc.dump());
  CHECK_THROWS_WITH(load_platform_model(dir + "/p.json"), Catch::Contains("token_bucket.origin"));
  doc["token_bucket"]["origin"] = "test";
  test::write_file(dir + "/p.json", doc.dump());
  const PlatformModel ok = load_platform_model(dir + "/p.json");
  save_platform_model(ok, dir + "/back.json");
  CHECK(load_platform_model(dir + "/back.json").token_bucket.burst_bytes == 50000);
  // What `run` refuses, `validate` refuses: a scenario on a platform whose line is below its rate.
  doc["token_bucket"]["line_bytes_per_s"] = 1e6;
  test::write_file(dir + "/bad.json", doc.dump());
  test::write_file(dir + "/s.json",
                   test::worst_case_scenario("bucket_block", dir + "/bad.json", "[1]", "[1000]", 1, 3, dir + "/out"));
  const auto validated = test::run_command(test::gisim_binary() + " validate " + dir + "/s.json");
  CHECK(validated.exit_code == 2);
  CHECK_THAT(validated.output, Catch::Contains("bad.json") && Catch::Contains("token_bucket.line_bytes_per_s"));
}

TEST_CASE("a platform's token bucket slows the simulated frames to its rate once its burst is spent") {
  const auto [plain_ms, bytes] = worst_case_frame("plain", nullptr);
  // No burst and 1 MB/s: every byte the master sends or receives waits for its token.
  const auto [empty_ms, empty_bytes] = worst_case_frame(
      "empty", {{"rate_bytes_per_s", 1e6}, {"burst_bytes", 0}, {"line_bytes_per_s", 1e12}, {"origin", "test"}});
  // A burst larger than all the frames' bytes: nothing is ever held.
  const auto [deep_ms, deep_bytes] = worst_case_frame(
      "deep", {{"rate_bytes_per_s", 1e6}, {"burst_bytes", 1e9}, {"line_bytes_per_s", 1e12}, {"origin", "test"}});
  INFO("plain " << plain_ms << " ms, empty bucket " << empty_ms << " ms, deep bucket " << deep_ms
                << " ms (simulated); master bytes per frame " << bytes);
  CHECK(empty_bytes == bytes);
  CHECK(empty_ms - plain_ms == Approx(bytes / 1e6 * 1e3).epsilon(0.03));
  CHECK(deep_ms == Approx(plain_ms).epsilon(1e-9));
}

TEST_CASE("with four slaves the master's own link's buckets carry all its traffic") {
  const auto [plain_ms, bytes] = worst_case_frame("four_plain", nullptr, 4);
  const auto [empty_ms, empty_bytes] = worst_case_frame(
      "four_empty", {{"rate_bytes_per_s", 1e6}, {"burst_bytes", 0}, {"line_bytes_per_s", 1e12}, {"origin", "test"}}, 4);
  INFO("plain " << plain_ms << " ms, empty bucket " << empty_ms << " ms (simulated); master bytes per frame " << bytes);
  CHECK(empty_bytes == bytes);
  // Every byte the master sends waits in its sending bucket and every byte it receives in its
  // receiving one: at most all of them one after the other, at least the larger half (sends and
  // receives may overlap). Each slave's own link carries a quarter and adds nothing beyond.
  const double added_ms = empty_ms - plain_ms;
  CHECK(added_ms <= bytes / 1e6 * 1e3 * 1.03);
  CHECK(added_ms >= bytes / 2 / 1e6 * 1e3 * 0.97);
}

TEST_CASE("a burst probe out of order or too short to fit is refused naming the measurement") {
  nlohmann::ordered_json probe = probe_block(gigabit_bucket(), 30e-6);
  std::swap(probe["trains"][3], probe["trains"][4]);
  const std::string unordered = measurement_file("bucket_probe_unordered", line_one_way_s, probe);
  CHECK_THROWS_WITH(load_pingpong_measurement(unordered), Catch::Contains("pingpong.json") &&
                                                              Catch::Contains("burst_probe.trains") &&
                                                              Catch::Contains("strictly ascending"));
  probe = probe_block(gigabit_bucket(), 30e-6);
  probe["trains"] = {probe["trains"][0], probe["trains"][1], probe["trains"][2]};
  const std::string few = measurement_file("bucket_probe_few", line_one_way_s, probe);
  CHECK_THROWS_WITH(fit_token_bucket(load_pingpong_measurement(few)), Catch::Contains("pingpong.json") &&
                                                                          Catch::Contains("burst_probe.trains") &&
                                                                          Catch::Contains("at least 6"));
  // The command gives the same error, exit 2, and writes no platform.
  const std::string dir = test::scratch_directory("bucket_probe_few_out");
  const auto r = test::run_command(test::gisim_binary() + " calibrate-network --from-measurement " + few + " --out " +
                                   dir + "/never.json");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("at least 6"));
  CHECK_FALSE(std::filesystem::exists(dir + "/never.json"));
}
