// The worst-case frame cycle under SMPI: Fig. 5 arithmetic, and the simulated time's response to
// the platform's latency and bandwidth as the model predicts.
#include <catch2/catch.hpp>

#include "common/worst_case_traffic.hpp"
#include "frontend/launch/launcher.hpp"
#include "sim_test_support.hpp"

#include <cmath>

using namespace gisim;

namespace {

std::vector<FrameRecord> simulate(const PlatformModel& platform, const std::vector<Cell>& cells, int bounce_limit,
                                  const std::string& name, int frames = 1) {
  RunPlan plan;
  plan.cycle.bounce_limit = bounce_limit;
  plan.cycle.frames = frames;
  plan.costs = platform.host_costs();
  plan.cells = cells;
  return launch_cycle(plan, platform, test::scratch_directory(name), Backend::Smpi).frames;
}

double frame_time(const PlatformModel& platform, Cell cell, const std::string& name) {
  return simulate(platform, {cell}, 3, name).at(0).frame_s;
}

}  // namespace

TEST_CASE("Fig. 5: 1000 photons at depth 3 move 11,000 elements") {
  const auto t = expected_worst_case_traffic(1, 1000, 3);
  CHECK(t.elements == 11000);
  CHECK(t.master_messages_sent == 4);      // photons at bounce 0, 1, 2, 3
  CHECK(t.master_messages_received == 7);  // 3 bounced-photon buffers + 4 hit buffers
}

TEST_CASE("photons are split evenly, the remainder to the first slaves") {
  std::int64_t sum = 0;
  for (int s = 1; s <= 7; ++s) sum += photons_for_slave(1000, 7, s);
  CHECK(sum == 1000);
  CHECK(photons_for_slave(1000, 7, 1) == 143);
  CHECK(photons_for_slave(1000, 7, 7) == 142);
}

TEST_CASE("simulated frames move exactly the Fig. 5 messages and elements") {
  const PlatformModel platform = test::vm_platform(1e8, 5e-5);
  const std::vector<Cell> cells = {{1, 1000}, {3, 1000}, {8, 20000}, {5, 3}, {2, 7}};
  for (int depth : {1, 3, 5}) {
    const auto frames = simulate(platform, cells, depth, "fig5_depth" + std::to_string(depth), 2);
    REQUIRE(frames.size() == cells.size() * 2);
    for (const auto& f : frames) {
      INFO("depth " << depth << ", " << f.machines << " machines, " << f.photons << " photons");
      const auto expected = expected_worst_case_traffic(f.machines, f.photons, depth);
      CHECK(f.elements_moved() == expected.elements);
      CHECK(f.master_messages_sent == expected.master_messages_sent);
      CHECK(f.master_messages_received == expected.master_messages_received);
      CHECK(f.master_bytes_sent == std::uint64_t(f.photons) * (depth + 1) * 36);
      CHECK(f.master_bytes_received == std::uint64_t(f.photons) * (2 * depth + 1) * 36);
      CHECK(f.hits_returned == std::uint64_t(f.photons) * (depth + 1));
      CHECK(f.rounds == depth + 1);
      CHECK(f.clock == "simulated");
      CHECK(f.frame_s > 0);
    }
  }
}

double frame_time_at_depth(const PlatformModel& platform, Cell cell, int depth, const std::string& name) {
  return simulate(platform, {cell}, depth, name).at(0).frame_s;
}

TEST_CASE("frame time is affine in the bridge latency, three latencies per extra round") {
  // One slave, no software costs, messages below the eager threshold. Each round puts three bridge
  // crossings on the critical path: photons out, then bounced photons and hits back, each crossing
  // when the master receives it (platform_model.cpp). So the frame time grows by a whole number of
  // latencies, and each extra bounce adds exactly three.
  const double lat = 1e-3;
  const Cell cell{1, 1000};
  auto slope_at_depth = [&](int depth) {
    const double t1 = frame_time_at_depth(test::vm_platform(1e8, lat), cell, depth, "lat1");
    const double t2 = frame_time_at_depth(test::vm_platform(1e8, 2 * lat), cell, depth, "lat2");
    const double t3 = frame_time_at_depth(test::vm_platform(1e8, 3 * lat), cell, depth, "lat3");
    const double slope = (t2 - t1) / lat;
    CHECK((t3 - t2) / lat == Approx(slope).epsilon(1e-6));   // affine in latency
    CHECK(slope == Approx(std::round(slope)).margin(1e-6));  // a whole number of crossings
    return slope;
  };
  const double s1 = slope_at_depth(1), s3 = slope_at_depth(3), s5 = slope_at_depth(5);
  CHECK(s3 - s1 == Approx(6.0).margin(1e-6));
  CHECK(s5 - s3 == Approx(6.0).margin(1e-6));
  CHECK(s1 >=
        3 * 2 - 1);  // the rounds' own crossings (the last round has no bounced photons); the rest are the barrier's
}

TEST_CASE("frame time is affine in 1/bandwidth, every master byte crossing the bridge in series") {
  // One slave: all traffic shares the single bridge link, so the bandwidth term is the bytes
  // through the master over the bandwidth. CM02 with cross-traffic (TCP acknowledgements) charges
  // 5% of each flow's rate on the reverse path too, which on a loopback bridge is the same link.
  const double bw = 1e7, ack_share = 1.05;
  const Cell cell{1, 1000};
  const auto frame = simulate(test::vm_platform(bw, 1e-5), {cell}, 3, "bw1").at(0);
  const double t_half = frame_time(test::vm_platform(bw / 2, 1e-5), cell, "bw2");
  const double t_quarter = frame_time(test::vm_platform(bw / 4, 1e-5), cell, "bw4");
  const double bytes = double(frame.master_bytes_sent + frame.master_bytes_received);
  CHECK(t_half - frame.frame_s == Approx(ack_share * bytes / bw).epsilon(1e-3));
  CHECK(t_quarter - t_half == Approx(2 * ack_share * bytes / bw).epsilon(1e-3));
}

TEST_CASE("per-message overhead at the master adds once per master message") {
  // With an instant bridge and free slaves the master never waits, so none of its overhead hides
  // behind waiting: the frame grows by exactly messages x overhead.
  PlatformModel p = test::vm_platform(1e12, 0.0);
  const Cell cell{4, 4000};
  const double base = frame_time(p, cell, "ovh0");
  p.parameters["master_message_overhead"].value = 1e-3;
  const auto frame = simulate(p, {cell}, 3, "ovh1").at(0);
  const double messages = double(frame.master_messages_sent + frame.master_messages_received);
  // The bridge still takes bytes/bandwidth (about 2 us here) that the overhead can hide: 1e-4 relative.
  CHECK(frame.frame_s - base == Approx(messages * 1e-3).epsilon(1e-4));
}
