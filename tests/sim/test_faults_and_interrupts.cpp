// Issue 14's faults: a failed run leaves no <out>.work unless --keep-work, and a space in a path does
// not break the SMPI backend. (An interrupted run: tests/sim/test_run_progress.cpp.)
#include <catch2/catch.hpp>

#include "sim_test_support.hpp"

#include <sys/stat.h>

#include <filesystem>

using namespace gisim;
namespace fs = std::filesystem;

namespace {

std::string worst_case_scenario(const std::string& photons, int frames) {
  return R"({"name": "fault_case", "platform": ")" + test::source_path("platforms/vm_alpha.json") + R"(",
    "cycle": {"traffic": "worst_case", "bounce_limit": 3, "frames": )" + std::to_string(frames) + R"(},
    "sweep": {"machines": {"from": 1, "to": 8}, "photons": )" + photons + R"(}, "output": "out"})";
}

// Processes still running in (a folder below) `dir`: none may outlive gisim.

}  // namespace

TEST_CASE("a failed run removes out.work unless --keep-work, which says where it is") {
  const std::string dir = test::scratch_directory("fault_keep_work");
  test::write_file(dir + "/scenario.json", worst_case_scenario("[1000]", 1));
  // A frame-cycle program that fails at once stands in for any failing run.
  test::write_file(dir + "/fail.sh", "#!/bin/sh\necho 'rank failure for the test' >&2\nexit 3\n");
  fs::permissions(dir + "/fail.sh", fs::perms::owner_all);
  const std::string env = "cd " + dir + " && GISIM_CYCLE_MPICH=" + dir + "/fail.sh ";
  auto r = test::run_command(env + test::gisim_binary() + " run scenario.json --backend mpich");
  INFO(r.output);
  CHECK(r.exit_code == 1);
  CHECK_FALSE(fs::exists(dir + "/out.work"));
  r = test::run_command(env + test::gisim_binary() + " run scenario.json --backend mpich --keep-work");
  INFO(r.output);
  CHECK(r.exit_code == 1);
  CHECK(fs::exists(dir + "/out.work/run_plan.json"));
  CHECK(r.output.find("scratch folder is kept (--keep-work): out.work") != std::string::npos);
  CHECK_FALSE(fs::exists(dir + "/out"));
}

TEST_CASE("a space in the scenario and output paths does not break the SMPI backend") {
  const std::string dir = test::scratch_directory("fault_space") + "/with space";
  fs::create_directories(dir);
  std::string text = worst_case_scenario("[1000]", 1);
  text.replace(text.find("\"out\""), 5, "\"out folder\"");
  test::write_file(dir + "/a scenario.json", text);
  const auto r = test::run_command("cd '" + dir + "' && " + test::gisim_binary() + " run 'a scenario.json'");
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(fs::exists(dir + "/out folder/cells.csv"));
}
