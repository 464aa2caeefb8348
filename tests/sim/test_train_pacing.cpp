// Trains of messages (common/train_gaps.hpp, rank/train_pacing.hpp): the pacing rule on a given
// clock, and a platform's message_trains block reaching the simulated frame cycle.
#include <catch2/catch.hpp>

#include "rank/train_pacing.hpp"
#include "sim_test_support.hpp"

#include <nlohmann/json.hpp>

using namespace gisim;

namespace {

// One segment from 1 KiB: every message from that size on, `intercept` + `per_byte` x bytes.
std::vector<GapSegment> from_1k(double intercept_s, double seconds_per_byte) {
  return {{1024, intercept_s, seconds_per_byte}};
}

// Simulated mean frame ms of test::beowulf_worst_case_cell with `trains` as its message_trains
// block (none where null).
double worst_case_frame_ms(const std::string& name, const nlohmann::json& trains) {
  return std::stod(
      test::beowulf_worst_case_cell("train_pacing_" + name, "message_trains", trains.is_null() ? "" : trains.dump())
          .at("mean_frame_ms"));
}

nlohmann::json trains_block(double alone_intercept_s, double alone_per_byte, double gap_s) {
  auto segment = [](double intercept, double per_byte) {
    return nlohmann::json{{"from_bytes", 1024}, {"intercept_s", intercept}, {"seconds_per_byte", per_byte}};
  };
  return {{"alone", {segment(alone_intercept_s, alone_per_byte)}},
          {"second_gap", {segment(gap_s, 0)}},
          {"later_gap", {segment(gap_s, 0)}},
          {"origin", "test"}};
}

}  // namespace

TEST_CASE("a message sent while the link carries the previous one leaves one measured gap after it") {
  TrainPacing p;
  TrainGaps g;
  g.alone = from_1k(100e-6, 0);  // a message alone holds the link for 100 us
  g.second = from_1k(0, 1e-8);   // the second of a train arrives 10 ns per byte after the first
  g.later = from_1k(0, 2e-8);    // the later ones 20 ns per byte after the one before
  p.set_gaps(g);
  CHECK(p.departure_s(1.0, 4000) == 1.0);                                      // the first leaves at once
  CHECK(p.departure_s(1.0 + 50e-6, 4000) == Approx(1.0 + 4000e-8));            // behind it: its second gap
  CHECK(p.departure_s(1.0 + 60e-6, 4000) == Approx(1.0 + 4000e-8 + 8000e-8));  // third: the later gap
  CHECK(p.departure_s(1.0 + 1e-3, 4000) == 1.0 + 1e-3);                        // the link idle again: at once
  CHECK(p.departure_s(1.0 + 1e-3 + 500e-6, 500) == 1.0 + 1e-3 + 500e-6);       // after the link freed: at once
  CHECK(p.departure_s(1.0 + 1e-3 + 500e-6, 4000) == 1.0 + 1e-3 + 500e-6);      // behind 500 B: nothing paced
  // A gap shorter than the time already passed does not hold a message back.
  CHECK(p.departure_s(1.0 + 1e-3 + 560e-6, 4000) == Approx(1.0 + 1e-3 + 560e-6));
}

TEST_CASE("a platform's message trains slow the simulated frames by the gaps of the messages sent back to back") {
  const double plain = worst_case_frame_ms("plain", nullptr);
  // Gaps of 2 ms: each of the three pairs' second message leaves 2 ms after the first, where it
  // left about 0.25 ms after it (the slave packs the hits between) and shared the link with it.
  const double paced = worst_case_frame_ms("paced", trains_block(100e-6, 1 / 117e6, 2e-3));
  // A message alone holds the link 1 us: nothing is ever behind another, so nothing changes.
  const double never_busy = worst_case_frame_ms("never_busy", trains_block(1e-6, 0, 2e-3));
  INFO("plain " << plain << " ms, paced " << paced << " ms, never busy " << never_busy << " ms (simulated)");
  CHECK(paced - plain > 3 * 1.0);
  CHECK(paced - plain < 3 * 2.0);
  CHECK(never_busy == Approx(plain).epsilon(1e-9));
}
