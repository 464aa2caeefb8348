// gisim advise through the binary: bad targets and an empty space exit 2 naming the option, with
// nothing written; usage errors exit 64; and (slow) an answer on a small shipped scene whose chosen
// scenario runs with gisim run and meets the targets it was chosen for, an infeasible target, and the
// reference map traced once.
#include "sim_test_support.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

using namespace gisim;
using namespace gisim::test;

namespace {

std::string advise_command(const std::string& output, const std::string& options) {
  return gisim_binary() + " advise " + source_path("scenarios/physical_cornell_gigabit.json") + " --output " + output +
         " " + options;
}

}  // namespace

TEST_CASE("gisim advise refuses bad targets and an empty space with exit 2 naming the option") {
  const std::string dir = scratch_directory("advise_bad_targets");
  const std::string output = dir + "/advice";
  const std::pair<const char*, const char*> cases[] = {
      {"--fps=-1 --max-error 0.1", "--fps: -1"},
      {"--fps 0 --max-error 0.1", "--fps: 0"},
      {"--fps 30 --max-error 1", "--max-error: 1"},
      {"--fps 30 --max-error 0", "--max-error: 0"},
      {"--fps 30 --max-error=-0.5", "--max-error: -0.5"},
      {"--fps 30 --max-error 0.1 --photons 5:1", "--photons: 5:1 is an empty space"},
      {"--fps 30 --max-error 0.1 --photons lots", "--photons: \"lots\" is not MIN:MAX"},
      {"--fps 30 --max-error 0.1 --photons 1000,1000,4000", "--photons: 1000,1000,4000: the counts must be distinct"},
      {"--fps 30 --max-error 0.1 --photons 5000,2000",
       "--photons: 5000,2000: the counts must be distinct and ascending"},
      {"--fps 30 --max-error 0.1 --photons 1000,1500", "--photons: 1000,1500 is outside the range"},
      {"--fps 30 --max-error 0.1 --photons 1000,x", "--photons: \"1000,x\" is not MIN:MAX"},
      {"--fps 30 --max-error 0.1 --max-slaves 0", "--max-slaves: 0"},
      {"--fps 30 --max-error 0.1 --designs master_blocking,no_such_design", "--designs: \"no_such_design\""},
      {"--fps 30 --max-error 0.1 --platforms no_such_platform", "--platforms: \"no_such_platform\""},
      {"--fps 30 --max-error 0.1 --minimize speed", "--minimize: \"speed\""},
  };
  for (const auto& [options, named] : cases) {
    const CommandResult r = run_command(advise_command(output, options) + " 2>&1");
    INFO(options << "\n" << r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find(named) != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(output));
    CHECK_FALSE(std::filesystem::exists(output + ".work"));
  }
}

TEST_CASE("gisim advise exits 64 for usage errors") {
  const std::string dir = scratch_directory("advise_usage");
  for (const char* options : {"--max-error 0.1", "--fps 30", "--fps 30 --max-error 0.1 --no-such-option"}) {
    const CommandResult r = run_command(advise_command(dir + "/advice", options) + " 2>&1");
    INFO(options << "\n" << r.output);
    CHECK(r.exit_code == 64);
  }
}

TEST_CASE("gisim advise answers on the Cornell box and the scenario it writes meets the targets under gisim run",
          "[slow]") {
  const std::string dir = scratch_directory("advise_end_to_end");
  const std::string output = dir + "/advice";
  // 1-2 slaves of two designs, 1,000-8,000 photons: a few seconds of simulator runs.
  const CommandResult r = run_command(advise_command(output,
                                                     "--fps 150 --max-error 0.17 --designs master_blocking,image_space "
                                                     "--max-slaves 2 --photons 1000:8000 --reference-photons 80000 "
                                                     "--verify 2") +
                                      " 2>&1");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(r.output.find("Answer: ") != std::string::npos);
  CHECK(r.output.find("frame-time evaluations against a grid of") != std::string::npos);
  for (const char* file : {"advise.md", "advise.csv", "chosen.json", "accuracy.json"})
    CHECK(std::filesystem::exists(output + "/" + file));
  // accuracy.json is the accuracy object the chosen scenario is judged with, its density rule aside.
  const auto accuracy = nlohmann::json::parse(read_file(output + "/accuracy.json"));
  const auto chosen = nlohmann::json::parse(read_file(output + "/chosen.json"));
  CHECK_FALSE(accuracy.contains("density"));
  REQUIRE(chosen.contains("accuracy"));  // the run below measures its map
  CHECK(accuracy.at("points") == chosen.at("accuracy").at("points"));
  CHECK(accuracy.at("reference") == chosen.at("accuracy").at("reference"));
  CHECK_FALSE(std::filesystem::exists(output + ".work"));
  const auto rows = csv_table(read_file(output + "/advise.csv"));
  int answers = 0;
  for (const auto& row : rows) {
    if (row.at("answer") != "yes") continue;
    ++answers;
    CHECK(std::stod(row.at("verified_fps")) >= 150);
    CHECK(std::stod(row.at("verified_error")) <= 0.17);
  }
  CHECK(answers == 1);

  const CommandResult run =
      run_command(gisim_binary() + " run " + output + "/chosen.json --output " + dir + "/run 2>&1");
  INFO(run.output);
  REQUIRE(run.exit_code == 0);
  const auto cells = csv_table(read_file(dir + "/run/cells.csv"));
  REQUIRE(cells.size() == 1);
  CHECK(1000.0 / std::stod(cells[0].at("mean_frame_ms")) >= 150);
  CHECK(std::stod(cells[0].at("rms_rel_error")) <= 0.17);
}

TEST_CASE(
    "gisim advise reports an infeasible frame rate with the nearest configurations and an --output relative to the "
    "working folder traces the reference map once",
    "[slow]") {
  const std::string dir = scratch_directory("advise_infeasible");
  const CommandResult r = run_command("cd " + dir + " && " +
                                      advise_command("advice",
                                                     "--fps 100000 --max-error 0.3 --designs master_blocking "
                                                     "--max-slaves 2 --photons 1000:4000 --reference-photons 40000") +
                                      " 2>&1");
  INFO(r.output);
  CHECK(r.exit_code == 0);
  // every accuracy run after the first reads the first's reference map (the variants' paths are
  // read against their own folder, so a relative work folder once made each run trace it again)
  CHECK(r.output.find(" in all (1 tracing the reference map)") != std::string::npos);
  CHECK(r.output.find("Infeasible: no configuration in the space meets both targets") != std::string::npos);
  CHECK(r.output.find("FPS (simulated clock) < 100000; bound: ") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir + "/advice/chosen.json"));
}

TEST_CASE("gisim advise under a per-rank memory limit no share fits reports memory as the bound", "[slow]") {
  const std::string dir = scratch_directory("advise_memory_limit");
  const CommandResult r = run_command(advise_command(dir + "/advice",
                                                     "--fps 10 --max-error 0.3 --designs master_blocking,image_space "
                                                     "--max-slaves 2 --photons 1000:4000 --reference-photons 40000 "
                                                     "--memory-limit 0.001") +
                                      " 2>&1");
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(r.output.find("Infeasible: no configuration in the space meets both targets") != std::string::npos);
  CHECK(r.output.find("memory_limit_per_rank_MiB") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir + "/advice/chosen.json"));
  const auto rows = csv_table(read_file(dir + "/advice/advise.csv"));
  REQUIRE_FALSE(rows.empty());
  for (const auto& row : rows) CHECK(row.at("answer") != "yes");
}
