// Every shipped scenario is also a regression test (in the spirit of SimGrid's examples): its
// per-cell summary must match the expected one in tests/golden/<name>.cells.csv.
// Regenerate after an intended model change with tools/update_golden.sh, and say why in the commit.
#include <catch2/catch.hpp>

#include "sim_test_support.hpp"

#include <cmath>
#include <filesystem>
#include <sstream>

using namespace gisim;

namespace {
std::vector<std::vector<std::string>> csv_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::istringstream l(line);
    std::string f;
    while (std::getline(l, f, ',')) fields.push_back(f);
    rows.push_back(fields);
  }
  return rows;
}
}  // namespace

TEST_CASE("each shipped scenario reproduces its expected summary") {
  std::size_t scenarios = 0;
  for (const auto& entry : std::filesystem::directory_iterator(test::source_path("scenarios"))) {
    if (entry.path().extension() != ".json") continue;
    const std::string name = entry.path().stem().string();
    INFO("scenario " << name);
    const std::string golden = test::source_path("tests/golden/" + name + ".cells.csv");
    REQUIRE(std::filesystem::exists(golden));
    const std::string out = test::scratch_directory("golden_" + name);
    const auto r = test::run_command(test::gisim_binary() + " run " + entry.path().string() + " --output " + out + "/run");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const auto expected = csv_rows(test::read_file(golden));
    const auto actual = csv_rows(test::read_file(out + "/run/cells.csv"));
    REQUIRE(actual.size() == expected.size());
    for (std::size_t i = 0; i < expected.size(); ++i) {
      REQUIRE(actual[i].size() == expected[i].size());
      for (std::size_t j = 0; j < expected[i].size(); ++j) {
        INFO("row " << i << " column " << expected[0][j]);
        char* end = nullptr;
        const double e = std::strtod(expected[i][j].c_str(), &end);
        if (i > 0 && !expected[i][j].empty() && end && *end == '\0') {  // empty: a figure not measured
          // Simulated times are deterministic; 1e-9 relative absorbs only the CSV's 9 printed digits.
          CHECK(std::stod(actual[i][j]) == Approx(e).epsilon(1e-8));
        } else {
          CHECK(actual[i][j] == expected[i][j]);
        }
      }
    }
    ++scenarios;
  }
  CHECK(scenarios >= 2);
}
