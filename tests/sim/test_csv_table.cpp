// The one CSV writer: integers exact, floating point at its shortest round trip, text quoted where
// it must be, and a table gisim writes whose byte counts read back as the frame records' integers.
#include "frontend/analysis/csv_table.hpp"
#include "sim_test_support.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <map>
#include <sstream>

using namespace gisim;

namespace {

double read_back(const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  REQUIRE(*end == '\0');
  return v;
}

}  // namespace

TEST_CASE("csv integers are written whole up to 64 bits and beyond 2^53") {
  CHECK(csv_integer(std::int64_t(0)) == "0");
  CHECK(csv_integer(std::int64_t(-42)) == "-42");
  CHECK(csv_integer(std::uint64_t(1959360)) == "1959360");
  CHECK(csv_integer((std::uint64_t(1) << 53) + 1) == "9007199254740993");  // no double holds it
  CHECK(csv_integer(std::numeric_limits<std::uint64_t>::max()) == "18446744073709551615");
  CHECK(csv_integer(std::numeric_limits<std::int64_t>::min()) == "-9223372036854775808");
}

TEST_CASE("csv doubles read back to the same bits in the fewest of 15 to 17 digits") {
  const std::vector<double> values{0.1,        1.0 / 3.0,
                                   0.1 + 0.2,  2.0 / 3.0 * 1e-300,
                                   1959360.0,  123456789012345.0,
                                   1e300,      -7.25,
                                   5e-324,     std::numeric_limits<double>::max(),
                                   8.17117552, std::nextafter(1.0, 2.0)};
  for (double v : values) {
    const std::string text = csv_number(v);
    INFO(text);
    CHECK(read_back(text) == v);
  }
  CHECK(csv_number(0.1) == "0.1");
  CHECK(csv_number(1959360.0) == "1959360");  // an integral value stays an integer's digits, no exponent
  CHECK(csv_number(123456789012345.0) == "123456789012345");
  CHECK(csv_number(0.1 + 0.2) == "0.30000000000000004");  // 17 digits: 15 and 16 read back as another double
  CHECK(csv_number(1.0 / 3.0) == "0.3333333333333333");   // 16 digits
  CHECK(csv_number(1e300) == "1e+300");
  CHECK(csv_number(std::numeric_limits<double>::infinity()) == "inf");
  CHECK(csv_number(-std::numeric_limits<double>::infinity()) == "-inf");
  CHECK(csv_number(std::nan("")) == "nan");
}

TEST_CASE("csv floats are written at a float's own round trip and not a widened double's") {
  CHECK(csv_number(0.1f) == "0.1");
  CHECK(csv_number(1.0f / 3.0f) == "0.33333334");  // 8 digits
  for (float v : {0.1f, 1.0f / 3.0f, 16777217.0f, 1e-40f, 3.4e38f}) {
    const std::string text = csv_number(v);
    INFO(text);
    CHECK(std::strtof(text.c_str(), nullptr) == v);
  }
}

TEST_CASE("csv text is quoted only where a comma or quote or line break or edge space needs it") {
  CHECK(csv_text("fixed_k(50)") == "fixed_k(50)");
  CHECK(csv_text("") == "");
  CHECK(csv_text("a,b") == "\"a,b\"");
  CHECK(csv_text("say \"hi\"") == "\"say \"\"hi\"\"\"");
  CHECK(csv_text("two\nlines") == "\"two\nlines\"");
  CHECK(csv_text("cr\r") == "\"cr\r\"");
  CHECK(csv_text(" padded") == "\" padded\"");
}

TEST_CASE("a csv table has a header and one field per column in every row") {
  CsvTable t({"name", "count", "mean", "note"});
  t.add("a,b").add(std::uint64_t(18446744073709551615u)).add(0.5).add_empty().end_row();
  t.add(std::string("c")).add(-3).add_or_empty(std::nan("")).add_or_empty(2.0).end_row();
  CHECK(t.str() == "name,count,mean,note\n\"a,b\",18446744073709551615,0.5,\nc,-3,,2\n");
  CsvTable short_row({"x", "y"});
  short_row.add(1);
  CHECK_THROWS_WITH(short_row.str(), Catch::Contains("unfinished"));
  CHECK_THROWS_WITH(short_row.end_row(), Catch::Contains("1 fields, the table 2 columns"));
  CsvTable long_row({"x"});
  long_row.add(1);
  CHECK_THROWS_WITH(long_row.add(2), Catch::Contains("more fields than the 1 columns"));
}

TEST_CASE("physical_cells.csv's memory columns read back as the frame records' byte counts") {
  const std::string dir = test::scratch_directory("csv_integer_columns");
  // 20,000 photons: the master holds over a million bytes, which six significant digits cannot write.
  test::write_file(dir + "/s.json", R"({"name": "csv_integer_columns", "platform": ")" +
                                        test::source_path("platforms/gigabit_beowulf.json") + R"(", "scene": ")" +
                                        test::source_path("scenarios/scenes/cornell_box.json") +
                                        R"(", "devices": {"master": ")" +
                                        test::source_path("platforms/devices/cpu_core.json") + R"(", "slave": ")" +
                                        test::source_path("platforms/devices/gtx680.json") +
                                        R"("}, "cycle": {"traffic": "physical", "bounce_limit": 2, "frames": 2},)"
                                        R"( "sweep": {"machines": [1, 2], "photons": [20000]}})");
  const auto r = test::run_command(test::gisim_binary() + " run " + dir + "/s.json --output " + dir + "/out");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  // The largest per rank role over each cell's frames, from frames.jsonl.
  std::map<int, std::pair<std::uint64_t, std::uint64_t>> expected;  // machines -> (master, largest slave)
  std::istringstream frames(test::read_file(dir + "/out/frames.jsonl"));
  for (std::string line; std::getline(frames, line);) {
    const auto j = nlohmann::json::parse(line);
    const auto bytes = j.at("rank_memory_bytes").get<std::vector<std::uint64_t>>();
    auto& [master, slave] = expected[j.at("machines").get<int>()];
    master = std::max(master, bytes.at(0));
    for (std::size_t i = 1; i < bytes.size(); ++i) slave = std::max(slave, bytes[i]);
  }
  const auto rows = test::csv_table(test::read_file(dir + "/out/physical_cells.csv"));
  REQUIRE(rows.size() == 2);
  for (const auto& row : rows) {
    const int machines = std::stoi(row.at("machines"));
    INFO(machines << " machines: " << row.at("master_memory_bytes") << ", " << row.at("max_slave_memory_bytes"));
    REQUIRE(expected.count(machines));
    CHECK(expected[machines].first > 1000000);
    CHECK(row.at("master_memory_bytes") == std::to_string(expected[machines].first));
    CHECK(row.at("max_slave_memory_bytes") == std::to_string(expected[machines].second));
  }
}
