// The sweep's tables in the paper's layout are named after the paper's Tables 5 and 6 only where
// they are those tables; elsewhere (an analytic scene's sweep) their names say what they hold.
#include "frontend/analysis/paper_table.hpp"
#include "sim_test_support.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>

using namespace gisim;

TEST_CASE("the paper's grid in the code is the grid of the shipped Tables 5 and 6") {
  for (const char* file : {"scenarios/paper/table5_fps.csv", "scenarios/paper/table6_ms.csv"}) {
    INFO(file);
    const PaperTable t = load_paper_table(test::source_path(file));
    CHECK(on_paper_grid(t.machines, t.photons));
    CHECK(t.machines.size() == std::size_t(kPaperMaxMachines));
    CHECK(t.machines.back() == kPaperMaxMachines);
    CHECK(t.photons.front() == kPaperPhotonStep);
    CHECK(t.photons.back() == kPaperMaxPhotons);
    CHECK(t.photons.size() == std::size_t(kPaperMaxPhotons / kPaperPhotonStep));
  }
  CHECK_FALSE(on_paper_grid({1, 9}, {1000}));
  CHECK_FALSE(on_paper_grid({1}, {40000}));
  CHECK_FALSE(on_paper_grid({1}, {1500}));
  CHECK_FALSE(on_paper_grid({0}, {1000}));
}

namespace {

// The scene and devices of a physical run, for csv_files_of_run.
std::string physical_keys() {
  return R"("scene": ")" + test::source_path("scenarios/scenes/analytic_point_plane.json") +
         R"(", "devices": {"master": ")" + test::source_path("platforms/devices/cpu_core.json") + R"(", "slave": ")" +
         test::source_path("platforms/devices/gtx680.json") + R"("}, )";
}

// Runs a one-frame sweep (`keys`: the scenario's keys after name and platform) and returns the names
// of the CSV files it wrote.
std::vector<std::string> csv_files_of_run(const std::string& name, const std::string& keys) {
  const std::string dir = test::scratch_directory("table_names_" + name);
  test::write_file(dir + "/s.json", R"({"name": ")" + name + R"(", "platform": ")" +
                                        test::source_path("platforms/gigabit_cluster.json") + R"(", )" + keys + "}");
  const auto r = test::run_command(test::gisim_binary() + " run " + dir + "/s.json --output " + dir + "/out");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir + "/out"))
    if (entry.path().extension() == ".csv") files.push_back(entry.path().filename().string());
  std::sort(files.begin(), files.end());
  return files;
}

bool has(const std::vector<std::string>& files, const std::string& name) {
  return std::find(files.begin(), files.end(), name) != files.end();
}

}  // namespace

TEST_CASE("an analytic sweep off the paper's grid names its tables by what they hold") {
  const auto files = csv_files_of_run(
      "off_grid", physical_keys() + R"("cycle": {"traffic": "physical", "bounce_limit": 1, "frames": 1}, )"
                                    R"("sweep": {"machines": [1], "photons": [500]})");
  INFO(Catch::Detail::stringify(files));
  CHECK(has(files, "fps_by_photons_and_machines.csv"));
  CHECK(has(files, "mean_frame_ms_by_photons_and_machines.csv"));
  CHECK_FALSE(has(files, "table5_fps.csv"));
  CHECK_FALSE(has(files, "table6_ms.csv"));
}

TEST_CASE("a sweep on the paper's grid or on its worst-case cycle keeps table5_fps.csv and table6_ms.csv") {
  const std::vector<std::pair<std::string, std::string>> runs{
      {"on_grid", physical_keys() + R"("cycle": {"traffic": "physical", "bounce_limit": 1, "frames": 1}, )"
                                    R"("sweep": {"machines": [1], "photons": [1000]})"},
      {"worst_case", R"("cycle": {"traffic": "worst_case", "bounce_limit": 3, "frames": 1}, )"
                     R"("sweep": {"machines": [16], "photons": [500]})"}};
  for (const auto& [name, cycle_and_sweep] : runs) {
    INFO(cycle_and_sweep);
    const auto files = csv_files_of_run(name, cycle_and_sweep);
    INFO(Catch::Detail::stringify(files));
    CHECK(has(files, "table5_fps.csv"));
    CHECK(has(files, "table6_ms.csv"));
    CHECK_FALSE(has(files, "fps_by_photons_and_machines.csv"));
  }
  CHECK(sweep_table_names("physical", true, {1}, {40000}).fps == "table5_fps.csv");  // compared with a table
}
