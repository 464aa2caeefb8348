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

// prefix + the stem of each folder/*.json, sorted.
std::vector<std::string> scenario_stems(const std::string& folder, const std::string& prefix) {
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(source_path(folder)))
    if (entry.path().extension() == ".json") names.push_back(prefix + entry.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

// What gisim printed with the checkout's own paths taken out, so that the expected refusal holds
// in any checkout and for the scratch copy of a scenario as for the shipped file.
std::string without_paths(std::string text, const std::string& scenario_file) {
  auto replace_all = [&](const std::string& from, const std::string& to) {
    for (auto at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
      text.replace(at, from.size(), to);
  };
  replace_all(scenario_file, "<scenario>");
  replace_all(source_path(""), "<source>/");
  return text;
}

// GISIM_UPDATE_GOLDEN=1: the expected file's folder (tests/golden/.../designs/ for a design) is made
// when missing.
void start_expected(const std::string& expected_file) {
  std::filesystem::create_directories(std::filesystem::path(expected_file).parent_path());
  WARN("updated " << expected_file);
}

}  // namespace

std::vector<std::string> shipped_scenario_names() { return scenario_stems("scenarios", ""); }

std::vector<std::string> design_scenario_names() { return scenario_stems("scenarios/designs", "designs/"); }

bool runs_physical_traffic(const std::string& name) {
  const auto j = nlohmann::json::parse(read_file(source_path("scenarios/" + name + ".json")));
  return j.contains("cycle") && j["cycle"].value("traffic", "") == "physical";
}

bool refused_on_purpose(const std::string& name) { return name.find("_limited_") != std::string::npos; }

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
  std::string flat_name = name;  // "designs/x" -> "designs_x": one scratch folder, no shared parent
  std::replace(flat_name.begin(), flat_name.end(), '/', '_');
  const std::string scratch =
      scratch_directory(std::string(extent == SweepExtent::CornerCells ? "corner_cells_" : "full_sweep_") + flat_name);
  std::string scenario = shipped;
  // A scenario refused on purpose is refused before any cell: there are no corner cells to cut, and
  // its corner-cell entry runs it as shipped.
  if (extent == SweepExtent::CornerCells && !refused_on_purpose(name)) {
    scenario = scratch + "/" + flat_name + ".json";
    write_corner_cell_scenario(shipped, scenario);
  }
  const auto r = run_command(gisim_binary() + " run " + scenario + " --output " + scratch + "/run");
  INFO(r.output);
  const std::string expected_stem = golden_directory(extent) + "/" + name;
  if (refused_on_purpose(name)) {
    REQUIRE(r.exit_code == 2);  // an InputError, not a failed run
    const std::string expected = expected_stem + ".refusal.txt";
    const std::string actual = without_paths(r.output, scenario);
    if (updating_golden()) {
      start_expected(expected);
      write_file(expected, actual);
    } else {
      INFO("expected " << expected);
      REQUIRE(std::filesystem::exists(expected));
      CHECK(actual == read_file(expected));
    }
    return ShippedRun{scratch + "/run", r.output};
  }
  REQUIRE(r.exit_code == 0);
  std::vector<std::string> files{"cells.csv"};
  // Physical traffic writes physical_cells.csv: compared whenever either side has one.
  if (std::filesystem::exists(scratch + "/run/physical_cells.csv") ||
      std::filesystem::exists(expected_stem + ".physical_cells.csv"))
    files.push_back("physical_cells.csv");
  for (const auto& file : files) {
    const std::string expected = expected_stem + "." + file;
    if (updating_golden()) {
      start_expected(expected);
      std::filesystem::copy_file(scratch + "/run/" + file, expected, std::filesystem::copy_options::overwrite_existing);
      continue;
    }
    check_csv_matches(expected, scratch + "/run/" + file, golden_tolerance(file));
  }
  return ShippedRun{scratch + "/run", r.output};
}

}  // namespace gisim::test
