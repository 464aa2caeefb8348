// What a run reports beyond its CSVs (issue 23): warnings alike but for their figures shown once with
// their count (terminal, summary.json's warning_groups, report.html), a sweep compared with nothing
// printed as an FPS / ms table, and no progress line written twice.
#include <catch2/catch.hpp>

#include "frontend/analysis/run_warnings.hpp"
#include "json_reader.hpp"
#include "sim_test_support.hpp"

#include <set>
#include <sstream>
#include <string>
#include <vector>

using namespace gisim;

TEST_CASE("warnings alike but for their figures are one group counted in the order each first appears") {
  const auto groups = group_warnings({
      "1000 photons: 8 slaves take 21.956 ms per frame", "bounce limit 4 cut up to 9.6 % of the emitted photons",
      "2000 photons: 8 slaves take 28.4 ms per frame", "2000 photons: 16 slaves take 3 ms per frame",
      "bounce limit 4 cut up to 9.6 % of the photons",  // other words: a group of its own
  });
  REQUIRE(groups.size() == 3);
  CHECK(groups[0].first == "1000 photons: 8 slaves take 21.956 ms per frame");
  CHECK(groups[0].count == 3);
  CHECK(groups[1].first == "bounce limit 4 cut up to 9.6 % of the emitted photons");
  CHECK(groups[1].count == 1);
  CHECK(groups[2].count == 1);
  CHECK(group_warnings({}).empty());
}

namespace {

std::size_t occurrences(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

}  // namespace

TEST_CASE("a physical run prints its FPS / ms table and each group of alike warnings once") {
  const std::string dir = test::scratch_directory("run_report");
  const auto src = [](const char* p) { return test::source_path(p); };
  // 8 slaves are slower than 1 at both photon counts: two warnings alike but for their figures.
  test::write_file(dir + "/s.json", R"({"name": "run_report", "platform": ")" + src("platforms/gigabit_beowulf.json") +
                                        R"(", "scene": ")" + src("scenarios/scenes/cornell_box.json") +
                                        R"(", "devices": {"master": ")" + src("platforms/devices/cpu_core.json") +
                                        R"(", "slave": ")" + src("platforms/devices/gtx680.json") +
                                        R"("}, "cycle": {"traffic": "physical", "bounce_limit": 4, "frames": 2},
    "sweep": {"machines": [1, 8], "photons": [1000, 2000]}})");
  const auto r = test::run_command(test::gisim_binary() + " run " + dir + "/s.json --output " + dir + "/out");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  // The sweep's own table: a row per photon count, a column per slave count.
  CHECK(r.output.find("### Frames per second / mean time per frame in ms (simulated clock)") != std::string::npos);
  CHECK(r.output.find("| photons | 1 | 8 |") != std::string::npos);
  CHECK(r.output.find("\n| 1000 | ") != std::string::npos);
  CHECK(r.output.find("\n| 2000 | ") != std::string::npos);
  // The two slave warnings: one line with the count; the second's text is not printed.
  CHECK(occurrences(r.output,
                    "warning (2 alike, the first shown; all in summary.json and report.html): 1000 "
                    "photons: 8 slaves take ") == 1);
  CHECK(occurrences(r.output, "more slaves than this scene needs") == 1);
  CHECK(r.output.find("2000 photons: 8 slaves take") == std::string::npos);
  // Off a terminal the log ends on the final state, once, and no line is written twice.
  CHECK(occurrences(r.output, "cell 4/4 (8 slaves x 2000 photons): frame 2/2 done, 8/8 frames in all") == 1);
  std::set<std::string> seen;
  std::istringstream lines(r.output);
  for (std::string line; std::getline(lines, line);) {
    if (line.empty() || line.rfind("|", 0) == 0) continue;  // table rows and blank lines may repeat
    INFO(line);
    CHECK(seen.insert(line).second);
  }
  // summary.json keeps every warning and the groups with their counts.
  const auto summary = nlohmann::json::parse(test::read_file(dir + "/out/summary.json"));
  std::size_t slave_warnings = 0;
  for (const auto& w : summary.at("warnings"))
    slave_warnings += w.get<std::string>().find("more slaves than this scene needs") != std::string::npos;
  CHECK(slave_warnings == 2);
  bool grouped = false;
  for (const auto& g : summary.at("warning_groups"))
    if (g.at("first").get<std::string>().find("more slaves than this scene needs") != std::string::npos)
      grouped = g.at("count").get<int>() == 2;
  CHECK(grouped);
  // report.html (gisim's own page here: the tests turn the plots off) groups them alike.
  const std::string page = test::read_file(dir + "/out/report.html");
  CHECK(occurrences(page, "<li>2 alike, the first: 1000 photons: 8 slaves take") == 1);
  CHECK(occurrences(page, "<tr><td>") == 4);
}
