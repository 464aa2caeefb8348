// Issue 11: `gisim run --shard i/n` runs a deterministic subset of the cells; `gisim merge` joins
// the shard folders into the results one unsharded run writes.
#include <catch2/catch.hpp>

#include "sim_test_support.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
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

// A CSV with every number cut to 12 significant digits, for the same reason: the tables print each
// double at its round-trip precision, so they show the frame times' last bits.
std::string csv_to_12_digits(const std::string& text) {
  std::istringstream in(text);
  std::string out;
  for (std::string line; std::getline(in, line);) {
    std::istringstream fields(line);
    std::string sep;
    for (std::string f; std::getline(fields, f, ',');) {
      char* end = nullptr;
      const double x = std::strtod(f.c_str(), &end);
      char v[32];
      if (!f.empty() && *end == '\0') std::snprintf(v, sizeof v, "%.12g", x), f = v;
      out += sep + f;
      sep = ",";
    }
    out += "\n";
  }
  return out;
}

}  // namespace

TEST_CASE("merged shards give the unsharded results, byte for byte where deterministic") {
  namespace fs = std::filesystem;
  const std::string dir = test::scratch_directory("shard_merge");
  test::write_file(dir + "/s.json",
                   test::worst_case_scenario("shard_merge", test::source_path("platforms/gigabit_cluster.json"),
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
      CHECK(m.at("frames_clock_total_s").get<double>() ==
            Approx(w.at("frames_clock_total_s").get<double>()).epsilon(1e-12));
      w.erase("frames_clock_total_s");
      m.erase("frames_clock_total_s");
      CHECK(m == w);
    } else if (entry.path().extension() == ".csv") {
      CHECK(csv_to_12_digits(merged) == csv_to_12_digits(whole));  // cells.csv, scaling*.csv, table*.csv
    } else {
      CHECK(merged == whole);  // scaling.svg: byte for byte
    }
    ++compared;
  }
  CHECK(compared >= 8);

  SECTION("a missing or repeated shard is refused, naming it") {
    r = test::run_command(g + " merge " + dir + "/s.json " + dir + "/whole.shard-1-of-3 " + dir +
                          "/whole.shard-2-of-3");
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("give all of them") != std::string::npos);
    r = test::run_command(g + " merge " + dir + "/s.json " + dir + "/whole.shard-1-of-3 " + dir +
                          "/whole.shard-1-of-3 " + dir + "/whole.shard-2-of-3");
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
  test::write_file(dir + "/s.json",
                   test::worst_case_scenario("shard_bad", test::source_path("platforms/gigabit_cluster.json"), "[1, 2]",
                                             "[1000]", 1, 3, "out"));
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

namespace {

// Copies `from` to `to` without cell `cell`: dropped from shard.json's list and its frame records
// from frames.jsonl, or (keep_listed) still listed but without its frame records.
void copy_shard_without_cell(const std::string& from, const std::string& to, int cell, bool keep_listed) {
  namespace fs = std::filesystem;
  fs::copy(from, to, fs::copy_options::recursive);
  if (!keep_listed) {
    auto j = nlohmann::json::parse(test::read_file(to + "/shard.json"));
    auto& cells = j.at("cells");
    cells.erase(std::remove(cells.begin(), cells.end(), cell), cells.end());
    test::write_file(to + "/shard.json", j.dump(2) + "\n");
  }
  std::istringstream in(test::read_file(to + "/frames.jsonl"));
  std::string kept;
  for (std::string line; std::getline(in, line);)
    if (nlohmann::json::parse(line).at("cell").get<int>() != cell) kept += line + "\n";
  test::write_file(to + "/frames.jsonl", kept);
}

}  // namespace

TEST_CASE("merge refuses shards that miss a cell although every shard folder is there: first, middle or last") {
  namespace fs = std::filesystem;
  const std::string dir = test::scratch_directory("shard_missing_cell");
  // 6 cells in 2 shards: shard 1 runs cells 0, 2, 4 and shard 2 cells 1, 3, 5.
  test::write_file(dir + "/s.json",
                   test::worst_case_scenario("shard_missing", test::source_path("platforms/gigabit_cluster.json"),
                                             "[1, 2, 3]", "[1000, 2000]", 1, 3, "whole"));
  const std::string g = test::gisim_binary();
  for (int i = 1; i <= 2; ++i) {
    const auto r = test::run_command(g + " run " + dir + "/s.json --shard " + std::to_string(i) + "/2");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
  }
  struct Case {
    int cell;
    bool keep_listed;
    const char* says;
  };
  for (const Case& c : {Case{0, false, "no shard folder ran cell 0"}, Case{3, false, "no shard folder ran cell 3"},
                        Case{5, false, "no shard folder ran cell 5"}, Case{5, true, "cell 5 has 0 frame records"}}) {
    INFO("cell " << c.cell << (c.keep_listed ? ", listed without its frames" : ", not listed"));
    const std::string owner = c.cell % 2 == 0 ? "whole.shard-1-of-2" : "whole.shard-2-of-2";
    const std::string other = c.cell % 2 == 0 ? "whole.shard-2-of-2" : "whole.shard-1-of-2";
    const std::string cut = dir + "/cut_" + std::to_string(c.cell) + (c.keep_listed ? "_listed" : "");
    copy_shard_without_cell(dir + "/" + owner, cut, c.cell, c.keep_listed);
    const auto r = test::run_command(g + " merge " + dir + "/s.json " + cut + " " + dir + "/" + other + " --output " +
                                     cut + "_merged");
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find(c.says) != std::string::npos);
    CHECK_FALSE(fs::exists(cut + "_merged"));
  }
  const auto whole = test::run_command(g + " merge " + dir + "/s.json " + dir + "/whole.shard-1-of-2 " + dir +
                                       "/whole.shard-2-of-2 --output " + dir + "/merged");
  INFO(whole.output);
  CHECK(whole.exit_code == 0);
}

TEST_CASE("merge names an interrupted shard's .partial folder as a partial result, not a missing file") {
  const std::string dir = test::scratch_directory("shard_partial");
  test::write_file(dir + "/s.json",
                   test::worst_case_scenario("shard_partial", test::source_path("platforms/gigabit_cluster.json"),
                                             "[1, 2]", "[1000]", 1, 3, "whole"));
  const std::string g = test::gisim_binary();
  for (int i = 1; i <= 2; ++i)
    REQUIRE(test::run_command(g + " run " + dir + "/s.json --shard " + std::to_string(i) + "/2").exit_code == 0);
  // What an interrupt leaves: the folder's records as <folder>.partial with PARTIAL.md, no shard.json.
  std::filesystem::rename(dir + "/whole.shard-2-of-2", dir + "/whole.shard-2-of-2.partial");
  std::filesystem::remove(dir + "/whole.shard-2-of-2.partial/shard.json");
  test::write_file(dir + "/whole.shard-2-of-2.partial/PARTIAL.md", "interrupted\n");
  const auto r = test::run_command(g + " merge " + dir + "/s.json " + dir + "/whole.shard-1-of-2 " + dir +
                                   "/whole.shard-2-of-2.partial --output " + dir + "/merged");
  INFO(r.output);
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("whole.shard-2-of-2.partial: the partial result of an interrupted shard") != std::string::npos);
}
