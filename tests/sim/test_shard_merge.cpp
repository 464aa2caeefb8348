// Issue 11: `gisim run --shard i/n` runs a deterministic subset of the cells; `gisim merge` joins
// the shard folders into the results one unsharded run writes.
#include <catch2/catch.hpp>

#include "sim_test_support.hpp"

#include <filesystem>
#include <sstream>

using namespace gisim;

namespace {

// frames.jsonl with every frame time cut to 12 significant digits: a cell's frame time is the
// difference of two absolute times on SimGrid's one double clock, so its last bits depend on when
// the cell began, i.e. on which cells ran before it in the same launch.
std::string frames_to_12_digits(const std::string& text) {
  std::istringstream in(text);
  std::ostringstream out;
  for (std::string line; std::getline(in, line);) {
    auto j = nlohmann::json::parse(line);
    char v[32];
    std::snprintf(v, sizeof v, "%.12g", j.at("frame_s").get<double>());
    j["frame_s"] = v;
    out << j.dump() << "\n";
  }
  return out.str();
}

}  // namespace

TEST_CASE("merged shards give the unsharded results, byte for byte where deterministic") {
  namespace fs = std::filesystem;
  const std::string dir = test::scratch_directory("shard_merge");
  test::write_file(dir + "/s.json", test::worst_case_scenario("shard_merge", test::source_path("platforms/gigabit_cluster.json"),
                                                              "[1, 2, 3, 8]", "[1000, 5000]", 2, 3, "whole"));
  const std::string g = test::gisim_binary();
  auto r = test::run_command(g + " run " + dir + "/s.json");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  for (int i = 1; i <= 3; ++i) {
    r = test::run_command(g + " run " + dir + "/s.json --shard " + std::to_string(i) + "/3");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    REQUIRE(fs::exists(dir + "/whole.shard-" + std::to_string(i) + "-of-3/shard.json"));
  }
  // Any order of the folders.
  r = test::run_command(g + " merge " + dir + "/s.json " + dir + "/whole.shard-3-of-3 " + dir + "/whole.shard-1-of-3 " +
                        dir + "/whole.shard-2-of-3 --output " + dir + "/merged");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  std::size_t compared = 0;
  for (const auto& entry : fs::directory_iterator(dir + "/whole")) {
    const std::string name = entry.path().filename().string();
    INFO(name);
    REQUIRE(fs::exists(dir + "/merged/" + name));
    const std::string whole = test::read_file(entry.path().string()), merged = test::read_file(dir + "/merged/" + name);
    if (name == "wall_clock.json" || name == "cells_wall.csv") continue;  // wall clock: differs run to run
    if (name == "frames.jsonl") {
      CHECK(frames_to_12_digits(merged) == frames_to_12_digits(whole));
    } else if (name == "summary.json") {
      auto w = nlohmann::json::parse(whole), m = nlohmann::json::parse(merged);
      CHECK(m.at("frames_clock_total_s").get<double>() == Approx(w.at("frames_clock_total_s").get<double>()).epsilon(1e-12));
      w.erase("frames_clock_total_s");
      m.erase("frames_clock_total_s");
      CHECK(m == w);
    } else {
      CHECK(merged == whole);  // cells.csv, scaling*.csv, scaling.svg, table*.csv: byte for byte
    }
    ++compared;
  }
  CHECK(compared >= 8);

  SECTION("a missing or repeated shard is refused, naming it") {
    r = test::run_command(g + " merge " + dir + "/s.json " + dir + "/whole.shard-1-of-3 " + dir + "/whole.shard-2-of-3");
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("give all of them") != std::string::npos);
    r = test::run_command(g + " merge " + dir + "/s.json " + dir + "/whole.shard-1-of-3 " + dir + "/whole.shard-1-of-3 " +
                          dir + "/whole.shard-2-of-3");
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("was also run by") != std::string::npos);
  }
  SECTION("each shard runs its own cells: k mod n") {
    const std::string shard2 = test::read_file(dir + "/whole.shard-2-of-3/shard.json");
    const auto j = nlohmann::json::parse(shard2);
    CHECK(j.at("cells") == nlohmann::json::array({1, 4, 7}));
  }
}

TEST_CASE("a malformed shard is refused by validate and run before anything runs") {
  const std::string dir = test::scratch_directory("shard_bad");
  test::write_file(dir + "/s.json", test::worst_case_scenario("shard_bad", test::source_path("platforms/gigabit_cluster.json"),
                                                              "[1, 2]", "[1000]", 1, 3, "out"));
  for (const char* shard : {"0/3", "4/3", "2", "1/0", "a/b", "1/3x"})
    for (const char* verb : {"validate", "run"}) {
      const auto r = test::run_command(test::gisim_binary() + " " + verb + " " + dir + "/s.json --shard " + shard);
      INFO(verb << " --shard " << shard << ": " << r.output);
      CHECK(r.exit_code == 2);
      CHECK(r.output.find("--shard") != std::string::npos);
      CHECK(r.output.find("1 <= I <= N") != std::string::npos);
      CHECK_FALSE(std::filesystem::exists(dir + "/out.shard-4-of-3"));
    }
}
