// Issue 12: the oversubscription model. Cores per host, ranks per host and a poll slice (or the
// kernel's scheduler tick) in a platform's optional "oversubscription" block; a cell's waits
// busy-poll only where its host holds more of its ranks than cores.
#include <catch2/catch.hpp>

#include "frontend/calibration/paper_fit.hpp"
#include "json_reader.hpp"
#include "rank/tick_schedule.hpp"
#include "sim_test_support.hpp"

#include <sstream>

using namespace gisim;

namespace {

std::string parameter(const std::string& name, double value, const std::string& unit) {
  std::ostringstream s;
  s << "\"" << name << "\": {\"value\": " << value << ", \"unit\": \"" << unit << "\", \"origin\": \"test\"}";
  return s.str();
}

// A homogeneous cluster of `count` slaves whose ranks share machines as the block says.
std::string cluster_json(const std::string& oversubscription, int count = 4) {
  return "{\"kind\": \"switched_cluster\", \"description\": \"test\", \"parameters\": {" +
         parameter("nic_bandwidth", 1e9, "B/s") + ", " + parameter("nic_latency", 1e-5, "s") + ", " +
         parameter("switch_bandwidth", 1e10, "B/s") + ", " + parameter("switch_latency", 0, "s") + ", " +
         parameter("eager_threshold", 65536, "B") + ", " + parameter("master_message_overhead", 2e-5, "s") + ", " +
         parameter("slave_message_overhead", 2e-5, "s") + ", " + parameter("master_element_cost", 1e-7, "s") + ", " +
         parameter("slave_element_cost", 1e-7, "s") + "}, \"nodes\": {\"count\": " + std::to_string(count) +
         ", \"speed\": 1}" + (oversubscription.empty() ? "" : ", \"oversubscription\": {" + oversubscription + "}") +
         "}";
}

std::string block(double cores, double ranks, double slice) {
  return parameter("cores_per_host", cores, "cores") + ", " + parameter("ranks_per_host", ranks, "ranks") + ", " +
         parameter("poll_slice", slice, "s");
}

std::string tick_block(double cores, double ranks, double tick, double slice = 0) {
  return block(cores, ranks, slice) + ", " + parameter("scheduler_tick", tick, "s");
}

// Mean simulated ms per frame of a 2-slave worst-case cell on `platform_text`.
std::string mean_frame_ms(const std::string& dir, const std::string& name, const std::string& platform_text) {
  test::write_file(dir + "/" + name + ".json", platform_text);
  test::write_file(
      dir + "/" + name + "_scenario.json",
      test::worst_case_scenario(name, dir + "/" + name + ".json", "[2]", "[2000]", 2, 3, dir + "/" + name + "_out"));
  const auto r = test::run_command(test::gisim_binary() + " run " + dir + "/" + name + "_scenario.json");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const std::string cells = test::read_file(dir + "/" + name + "_out/cells.csv");
  // machines,photons,frames,clock,mean_frame_ms,...
  std::istringstream lines(cells);
  std::string header, row;
  std::getline(lines, header);
  std::getline(lines, row);
  std::istringstream fields(row);
  std::string field;
  for (int i = 0; i < 5; ++i) std::getline(fields, field, ',');
  return field;
}

}  // namespace

TEST_CASE("an oversubscription block puts ranks on shared cores, and the generated platform says so") {
  const std::string dir = test::scratch_directory("oversubscription_platform");
  test::write_file(dir + "/p.json", cluster_json(block(2, 3, 1e-3)));
  const PlatformModel m = load_platform_model(dir + "/p.json");
  CHECK(m.cores_per_host() == 2);
  CHECK(m.ranks_per_host() == 3);
  CHECK(m.host_costs().poll_slice_s == 1e-3);

  const auto two = generate_simgrid_platform(m, 2, dir);
  const std::string xml = test::read_file(two.xml_path);
  CHECK(xml.find("radical=\"0-0\"") != std::string::npos);
  CHECK(xml.find("core=\"2\"") != std::string::npos);
  // Ranks of one machine talk through its loopback, with the NIC-switch-NIC path's latency.
  CHECK(xml.find("loopback_bw=\"1000000000Bps\" loopback_lat=\"2e-05s\"") != std::string::npos);
  CHECK(test::read_file(two.hostfile_path) == "node-0\nnode-0\nnode-0\n");  // one line per rank
  CHECK(std::find(two.smpirun_config.begin(), two.smpirun_config.end(), "smpi/test:0") != two.smpirun_config.end());

  const auto four = generate_simgrid_platform(m, 4, dir);
  CHECK(test::read_file(four.xml_path).find("radical=\"0-1\"") != std::string::npos);
  CHECK(test::read_file(four.hostfile_path) == "node-0\nnode-0\nnode-0\nnode-1\nnode-1\n");

  save_platform_model(m, dir + "/saved.json");
  const PlatformModel again = load_platform_model(dir + "/saved.json");
  CHECK(again.has_oversubscription);
  CHECK(again.value("poll_slice") == 1e-3);
  CHECK(again.ranks_per_host() == 3);

  // Without the block: one rank per one-core machine, as before.
  test::write_file(dir + "/plain.json", cluster_json(""));
  const auto plain = generate_simgrid_platform(load_platform_model(dir + "/plain.json"), 2, dir);
  CHECK(test::read_file(plain.hostfile_path) == "node-0\nnode-1\nnode-2\n");
  CHECK(test::read_file(plain.xml_path).find("core=") == std::string::npos);
  CHECK(std::find(plain.smpirun_config.begin(), plain.smpirun_config.end(), "smpi/test:0") ==
        plain.smpirun_config.end());
}

TEST_CASE("busy-polling waits slow an oversubscribed host and cost nothing where every rank has a core") {
  const std::string dir = test::scratch_directory("oversubscription_run");
  const std::string blocked = mean_frame_ms(dir, "blocked", cluster_json(block(2, 3, 0)));
  const std::string polling = mean_frame_ms(dir, "polling", cluster_json(block(2, 3, 1e-3)));
  const std::string cores_blocked = mean_frame_ms(dir, "cores_blocked", cluster_json(block(3, 3, 0)));
  const std::string cores_polling = mean_frame_ms(dir, "cores_polling", cluster_json(block(3, 3, 1e-3)));
  INFO("2 cores: blocked " << blocked << " ms, polling " << polling << " ms; 3 cores: blocked " << cores_blocked
                           << " ms, polling " << cores_polling << " ms");
  // 3 ranks on 2 cores: every wait spins in 1 ms slices at 2/3 of a core, and so do the busy ranks.
  CHECK(std::stod(polling) > 1.2 * std::stod(blocked));
  // 3 ranks on 3 cores: the shared cores alone cost what they cost, the slice nothing.
  CHECK(std::stod(cores_blocked) < std::stod(blocked));
  CHECK(cores_polling == cores_blocked);
}

TEST_CASE("under the tick model each core runs its ranks in turn, one tick each") {
  // 3 ranks on 2 cores, 4 ms ticks: ranks 0 and 2 share core 0, rank 1 has core 1 to itself.
  TickSchedule master{0.004, 2, 3, 0}, alone{0.004, 2, 3, 1}, sharing{0.004, 2, 3, 2};
  CHECK(master.ranks_on_my_core() == 2);
  CHECK(alone.ranks_on_my_core() == 1);
  CHECK(sharing.ranks_on_my_core() == 2);
  CHECK(master.holds_core_at(0.001));
  CHECK_FALSE(sharing.holds_core_at(0.001));
  CHECK(alone.holds_core_at(0.001));
  CHECK_FALSE(master.holds_core_at(0.005));
  CHECK(sharing.holds_core_at(0.005));
  CHECK(alone.holds_core_at(0.005));
  // The next turn: now where the rank holds the tick, else the start of its next one.
  CHECK(master.next_turn(0.001) == 0.001);
  CHECK(sharing.next_turn(0.001) == Approx(0.004));
  CHECK(master.next_turn(0.005) == Approx(0.008));
  CHECK(master.tick_end(0.001) == Approx(0.004));
  // A time slept until, a tick's start computed as k * tick, falls in tick k.
  CHECK(sharing.tick_at(3 * 0.004) == 3);
  CHECK(master.holds_core_at(2 * 0.004));
  // 5 ranks on 2 cores: core 0 holds ranks 0, 2, 4, each every third tick.
  TickSchedule fourth{0.004, 2, 5, 4};
  CHECK(fourth.ranks_on_my_core() == 3);
  CHECK(fourth.next_turn(0.0) == Approx(0.008));
  CHECK(fourth.next_turn(0.013) == Approx(0.020));
  CHECK_FALSE(TickSchedule{}.active());
}

TEST_CASE("under the tick model waits on an oversubscribed host last until the receiver's tick") {
  const std::string dir = test::scratch_directory("oversubscription_ticks");
  const double blocked = std::stod(mean_frame_ms(dir, "blocked", cluster_json(block(2, 3, 0))));
  const double ticks = std::stod(mean_frame_ms(dir, "ticks", cluster_json(tick_block(2, 3, 0.004))));
  const double cores_ticks = std::stod(mean_frame_ms(dir, "cores_ticks", cluster_json(tick_block(3, 3, 0.004))));
  const double cores_blocked = std::stod(mean_frame_ms(dir, "cores_blocked", cluster_json(block(3, 3, 0))));
  INFO("2 cores: blocked " << blocked << " ms, 4 ms ticks " << ticks << " ms; 3 cores: blocked " << cores_blocked
                           << " ms, ticks " << cores_ticks << " ms");
  // 3 ranks on 2 cores: the master shares core 0 with slave 2, so each of the 3 rounds waits at
  // least one tick for the one of them not holding it: 12 ms or more per frame.
  CHECK(ticks >= 12.0);
  CHECK(ticks > 4 * blocked);
  // 3 ranks on 3 cores: every rank has its core, and the ticks cost nothing.
  CHECK(cores_ticks == Approx(cores_blocked).epsilon(1e-9));
}

TEST_CASE("bad oversubscription blocks are refused with the key and what is allowed") {
  const std::string dir = test::scratch_directory("oversubscription_bad");
  auto refused = [&](const std::string& text, const std::string& expected) {
    test::write_file(dir + "/bad.json", text);
    test::write_file(dir + "/scenario.json",
                     test::worst_case_scenario("bad", dir + "/bad.json", "[1]", "[100]", 1, 1, dir + "/out"));
    for (const char* verb : {"validate", "run"}) {
      const auto r = test::run_command(test::gisim_binary() + " " + verb + " " + dir + "/scenario.json");
      INFO(verb << ": " << r.output);
      CHECK(r.exit_code == 2);
      CHECK(r.output.find(expected) != std::string::npos);
    }
  };
  refused(cluster_json(block(2, 3, 0.5)), "oversubscription.poll_slice");
  refused(cluster_json(block(2, 3, 0.5)), "[0, 0.1]");
  refused(cluster_json(block(1.5, 3, 1e-3)), "oversubscription.cores_per_host.value: must be a whole number");
  refused(cluster_json(tick_block(2, 3, 0.004, 1e-3)),
          "oversubscription.poll_slice.value: must be 0 where scheduler_tick is above 0");
  refused(cluster_json(tick_block(2, 3, 0.5)), "oversubscription.scheduler_tick");
  refused(cluster_json(tick_block(2, 3, 0.5)), "[0, 0.1]");
  refused(cluster_json(parameter("cores_per_host", 2, "cores") + ", " + parameter("poll_slice", 1e-3, "s")),
          "ranks_per_host");
  std::string listed = test::read_file(test::source_path("platforms/gigabit_beowulf.json"));
  listed.insert(listed.rfind('}'), ", \"oversubscription\": {" + block(1, 2, 1e-3) + "}");
  refused(
      listed,
      "oversubscription.ranks_per_host.value: more than 1 rank per host needs a switched_cluster with a homogeneous");
}

TEST_CASE("the paper-table fit takes at most five parameters") {
  CalibrationOptions o;
  o.platform_file = test::source_path("platforms/vm_alpha_polling.json");
  o.table6_file = test::source_path("scenarios/paper/table6_ms.csv");
  o.fitted = {"master_message_overhead", "bridge_latency", "bridge_bandwidth",
              "master_element_cost",     "poll_slice",     "slave_element_cost"};
  CHECK_THROWS_WITH(calibrate_platform(o), Catch::Contains("fit between 1 and 5 parameters, got 6"));
  o.fitted = {"no_such_parameter"};
  CHECK_THROWS_WITH(calibrate_platform(o), Catch::Contains("\"no_such_parameter\" is not a parameter"));
}
