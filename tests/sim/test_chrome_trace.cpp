// The merge of the ranks' trace fragments into trace.json, on fragments made by hand: idle fills the
// master's frame window around a rank's busy spans (and splits where a round begins), a message's
// flow joins the n-th send and the n-th receive of one sender, receiver and tag, and the counters
// follow the master's link bytes and each rank's memory.
#include "frontend/analysis/chrome_trace.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

using namespace gisim;

namespace {

ChromeTraceFacts facts(int machines) { return {"simulated", "hand-made", "smpi", 0, machines, 1000, 1}; }

nlohmann::json merged(const std::vector<TraceFragment>& fragments, int machines) {
  return nlohmann::json::parse(chrome_trace_json(fragments, facts(machines)));
}

// Microseconds of each kind of complete event of one rank (pid = rank + 1).
std::map<std::string, double> durations_us(const nlohmann::json& trace, int rank) {
  std::map<std::string, double> out;
  for (const auto& e : trace["traceEvents"])
    if (e["ph"] == "X" && e["pid"] == rank + 1) out[e["name"].get<std::string>()] += e["dur"].get<double>();
  return out;
}

// A master (window 0..10 s) and one slave whose spans leave gaps.
std::vector<TraceFragment> two_ranks() {
  TraceFragment master, slave;
  master.rank = 0;
  master.frames = {{0, 0.0, 10.0, 100, 200}};
  master.spans = {{SpanKind::Compute, 0, 0.0, 2.0}, {SpanKind::Send, 0, 2.0, 3.0}, {SpanKind::Receive, 0, 3.0, 9.0}};
  master.messages = {{true, 1, 7, 64, 0, 3.0}, {false, 1, 8, 32, 0, 8.5}};
  master.rounds = {{0, 1, 2.0}};
  slave.rank = 1;
  slave.frames = {{0, 0.5, 10.0, 50, 60}};
  slave.spans = {{SpanKind::Receive, 0, 1.0, 4.0}, {SpanKind::Compute, 0, 4.0, 5.0}, {SpanKind::Send, 0, 5.0, 6.0}};
  slave.messages = {{false, 0, 7, 64, 0, 3.9}, {true, 0, 8, 32, 0, 6.0}};
  return {master, slave};
}

}  // namespace

TEST_CASE("chrome trace idle fills the master's frame window around each rank's busy spans") {
  const auto trace = merged(two_ranks(), 1);
  auto master = durations_us(trace, 0), slave = durations_us(trace, 1);
  CHECK(master["compute"] == Approx(2e6));
  CHECK(master["idle"] == Approx(1e6));  // 9..10 s
  CHECK(slave["receive"] == Approx(3e6));
  CHECK(slave["idle"] == Approx(5e6));  // 0..1 s and 6..10 s of the master's window
  CHECK(trace["otherData"]["clock"] == "simulated");
  CHECK(trace["otherData"]["origin_s"] == 0.0);
}

TEST_CASE("chrome trace idle is split where a round begins and carries its round") {
  auto fragments = two_ranks();
  fragments[0].rounds.push_back({0, 2, 7.0});
  const auto trace = merged(fragments, 1);
  std::vector<std::pair<double, int>> idle;  // the slave's: start (us), round
  for (const auto& e : trace["traceEvents"])
    if (e["ph"] == "X" && e["pid"] == 2 && e["name"] == "idle")
      idle.emplace_back(e["ts"].get<double>(), e["args"]["round"].get<int>());
  REQUIRE(idle.size() == 3);  // 0..1 (round 0), 6..7 (round 1), 7..10 (round 2)
  CHECK(idle[0].second == 0);
  CHECK(idle[1].second == 1);
  CHECK(idle[2].first == Approx(7e6));
  CHECK(idle[2].second == 2);
}

TEST_CASE("chrome trace flows join the nth send and receive of one sender receiver and tag") {
  auto fragments = two_ranks();
  fragments[1].messages.push_back({false, 0, 9, 16, 0, 4.0});  // a receive with no send: unmatched
  const auto trace = merged(fragments, 1);
  std::map<int, std::map<std::string, nlohmann::json>> flows;
  for (const auto& e : trace["traceEvents"])
    if (e["ph"] == "s" || e["ph"] == "f") flows[e["id"].get<int>()][e["ph"].get<std::string>()] = e;
  REQUIRE(flows.size() == 2);
  for (auto& [id, ends] : flows) {
    REQUIRE(ends.count("s") == 1);
    REQUIRE(ends.count("f") == 1);
    CHECK(ends["s"]["args"]["bytes"] == ends["f"]["args"]["bytes"]);
    CHECK(ends["s"]["pid"] != ends["f"]["pid"]);
    CHECK(ends["f"]["bp"] == "e");
  }
  CHECK(trace["otherData"]["unmatched_messages"] == 1);
}

TEST_CASE("chrome trace pairs two messages of one tag in their order") {
  auto fragments = two_ranks();
  fragments[0].messages.push_back({true, 1, 7, 128, 0, 3.0});
  fragments[1].messages.push_back({false, 0, 7, 128, 0, 4.0});
  const auto trace = merged(fragments, 1);
  std::map<int, std::vector<std::uint64_t>> bytes;
  for (const auto& e : trace["traceEvents"])
    if (e["ph"] == "s" || e["ph"] == "f") bytes[e["id"].get<int>()].push_back(e["args"]["bytes"].get<std::uint64_t>());
  REQUIRE(bytes.size() == 3);
  for (const auto& [id, ends] : bytes) CHECK(ends[0] == ends[1]);
  CHECK(trace["otherData"]["unmatched_messages"] == 0);
}

TEST_CASE("chrome trace counters follow the master's link bytes and each rank's held memory") {
  const auto trace = merged(two_ranks(), 1);
  std::vector<double> link;
  std::map<int, std::vector<double>> memory;
  for (const auto& e : trace["traceEvents"]) {
    if (e["ph"] != "C") continue;
    if (e["name"] == "link bytes") link.push_back(e["args"]["slave 1"].get<double>());
    if (e["name"] == "held memory") memory[e["pid"].get<int>()].push_back(e["args"]["bytes"].get<double>());
  }
  CHECK(link == std::vector<double>{0, 64, 96});
  CHECK(memory[1] == std::vector<double>{100, 200});
  CHECK(memory[2] == std::vector<double>{50, 60});
}

TEST_CASE("chrome trace names a design's own roles on their tracks") {
  auto fragments = two_ranks();
  fragments[1].role = "group master 1";
  const auto trace = merged(fragments, 1);
  std::map<int, std::string> names;
  for (const auto& e : trace["traceEvents"])
    if (e["ph"] == "M" && e["name"] == "process_name") names[e["pid"].get<int>()] = e["args"]["name"];
  CHECK(names[1] == "rank 0: master");
  CHECK(names[2] == "rank 1: group master 1");
}
