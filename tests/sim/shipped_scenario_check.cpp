#include "shipped_scenario_check.hpp"

#include "frontend/input/scenario.hpp"
#include "sim_test_support.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace gisim::test {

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

double golden_tolerance(const std::string& file) { return file == "physical_cells.csv" ? 1e-5 : 1e-8; }

void check_row_matches(const std::vector<std::string>& header, const std::vector<std::string>& expected,
                       const std::vector<std::string>& actual, double relative_tolerance) {
  REQUIRE(actual.size() == expected.size());
  for (std::size_t j = 0; j < expected.size(); ++j) {
    INFO("column " << (j < header.size() ? header[j] : "?"));
    char* end = nullptr;
    const double e = std::strtod(expected[j].c_str(), &end);
    const bool numeric = !expected[j].empty() && end && *end == '\0';  // an empty field (no error figure) is text
    if (numeric) CHECK(std::stod(actual[j]) == Approx(e).epsilon(relative_tolerance));
    else CHECK(actual[j] == expected[j]);
  }
}

namespace {

void check_csv_matches(const std::string& expected_file, const std::string& actual_file, double relative_tolerance) {
  INFO("expected " << expected_file << ", actual " << actual_file);
  REQUIRE(std::filesystem::exists(expected_file));
  REQUIRE(std::filesystem::exists(actual_file));
  const auto expected = csv_rows(read_file(expected_file));
  const auto actual = csv_rows(read_file(actual_file));
  REQUIRE(expected.size() >= 2);
  REQUIRE(actual.size() == expected.size());
  REQUIRE(actual[0] == expected[0]);
  for (std::size_t i = 1; i < expected.size(); ++i)
    check_row_matches(expected[0], expected[i], actual[i], relative_tolerance);
}

bool updating_golden() {
  const char* v = std::getenv("GISIM_UPDATE_GOLDEN");
  return v && std::string(v) == "1";
}

}  // namespace

std::vector<std::string> shipped_scenario_names() {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(source_path("scenarios")))
    if (entry.path().extension() == ".json") names.push_back(entry.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::string golden_directory(SweepExtent extent) {
  return source_path(extent == SweepExtent::CornerCells ? "tests/golden/corner_cells" : "tests/golden/full_sweep");
}

void write_corner_cell_scenario(const std::string& scenario_file, const std::string& out_file) {
  const Scenario shipped = load_scenario(scenario_file);
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(read_file(scenario_file));
  auto corners = [](auto values) {
    decltype(values) out{values.front()};
    if (values.back() != values.front()) out.push_back(values.back());
    return out;
  };
  j["sweep"] = {{"machines", corners(shipped.machines)}, {"photons", corners(shipped.photons)}};
  j.erase("compare");  // the paper's tables need every cell of their grid
  j.erase("output");
  auto absolute = [&](nlohmann::ordered_json& value) {
    value = std::filesystem::absolute(resolve_relative_to(scenario_file, value.get<std::string>())).string();
  };
  absolute(j["platform"]);
  if (j.contains("scene")) absolute(j["scene"]);
  if (j.contains("devices"))
    for (auto& [role, file] : j["devices"].items()) absolute(file);
  std::ofstream(out_file) << j.dump(2) << "\n";
}

ShippedRun check_shipped_scenario(const std::string& name, SweepExtent extent) {
  const std::string shipped = source_path("scenarios/" + name + ".json");
  const std::string scratch =
      scratch_directory(std::string(extent == SweepExtent::CornerCells ? "corner_cells_" : "full_sweep_") + name);
  std::string scenario = shipped;
  if (extent == SweepExtent::CornerCells) {
    scenario = scratch + "/" + name + ".json";
    write_corner_cell_scenario(shipped, scenario);
  }
  const auto r = run_command(gisim_binary() + " run " + scenario + " --output " + scratch + "/run");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const std::string golden = golden_directory(extent);
  std::vector<std::string> files{"cells.csv"};
  // Physical traffic writes physical_cells.csv: compared whenever either side has one.
  if (std::filesystem::exists(scratch + "/run/physical_cells.csv") ||
      std::filesystem::exists(golden + "/" + name + ".physical_cells.csv"))
    files.push_back("physical_cells.csv");
  for (const auto& file : files) {
    const std::string expected = golden + "/" + name + "." + file;
    if (updating_golden()) {
      std::filesystem::create_directories(golden);
      std::filesystem::copy_file(scratch + "/run/" + file, expected, std::filesystem::copy_options::overwrite_existing);
      WARN("updated " << expected);
      continue;
    }
    check_csv_matches(expected, scratch + "/run/" + file, golden_tolerance(file));
  }
  return ShippedRun{scratch + "/run", r.output};
}

}  // namespace gisim::test
