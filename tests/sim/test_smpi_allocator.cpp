// The allocator an SMPI simulation runs with (sim/frontend/launch/smpi_allocator.hpp): jemalloc
// preloaded by default where the build found it, glibc's when asked or when the user preloads
// something of their own, a bad choice refused before anything runs; the simulated figures the same.
#include <catch2/catch.hpp>

#include "frontend/launch/launcher.hpp"
#include "frontend/launch/smpi_allocator.hpp"
#include "json_reader.hpp"
#include "sim_test_support.hpp"

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <optional>
#include <string>

using namespace gisim;

namespace {

// Sets (or unsets, with nullopt) an environment variable for one scope.
class ScopedVariable {
 public:
  ScopedVariable(const char* name, std::optional<std::string> value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value) setenv(name, value->c_str(), 1);
    else unsetenv(name);
  }
  ~ScopedVariable() {
    if (old_) setenv(name_, old_->c_str(), 1);
    else unsetenv(name_);
  }
  ScopedVariable(const ScopedVariable&) = delete;
  ScopedVariable& operator=(const ScopedVariable&) = delete;

 private:
  const char* name_;
  std::optional<std::string> old_;
};

std::string launch_command() { return smpi_command("p.xml", "hosts", 3, {}, "/x/prog.so", "plan.json"); }

}  // namespace

TEST_CASE("the simulation preloads jemalloc by default and glibc's allocator when asked or when LD_PRELOAD is set") {
  const ScopedVariable no_choice("GISIM_SMPI_ALLOCATOR", std::nullopt);
  const ScopedVariable no_preload("LD_PRELOAD", std::nullopt);
  const SmpiAllocator chosen = smpi_allocator();
  INFO(chosen.name << " " << chosen.why);
  if (chosen.name == "system") {
    // A build without libjemalloc2 says so and launches as before.
    CHECK(chosen.why.find("libjemalloc") != std::string::npos);
    CHECK(launch_command().rfind("SMPI_GLOBAL_SIZE=3 ", 0) == 0);
    WARN("built without libjemalloc: only the glibc side is checked");
    return;
  }
  REQUIRE(chosen.name == "jemalloc");
  CHECK(chosen.why == "the default");
  CHECK(launch_command().rfind("LD_PRELOAD='" + chosen.library + "' SMPI_GLOBAL_SIZE=3 ", 0) == 0);
  {
    const ScopedVariable system("GISIM_SMPI_ALLOCATOR", std::string("system"));
    CHECK(smpi_allocator().name == "system");
    CHECK(launch_command().rfind("SMPI_GLOBAL_SIZE=3 ", 0) == 0);
  }
  {
    // The user's own preload is kept as it is; asked for explicitly, jemalloc comes after it.
    const ScopedVariable theirs("LD_PRELOAD", std::string("/their/preload.so"));
    CHECK(smpi_allocator().name == "system");
    CHECK(smpi_allocator().why.find("LD_PRELOAD is set") != std::string::npos);
    CHECK(launch_command().rfind("SMPI_GLOBAL_SIZE=3 ", 0) == 0);
    const ScopedVariable asked("GISIM_SMPI_ALLOCATOR", std::string("jemalloc"));
    CHECK(launch_command().rfind("LD_PRELOAD='/their/preload.so:" + chosen.library + "' SMPI_GLOBAL_SIZE=3 ", 0) == 0);
  }
  const ScopedVariable bad("GISIM_SMPI_ALLOCATOR", std::string("tcmalloc"));
  CHECK_THROWS_WITH(smpi_allocator(),
                    Catch::Contains("GISIM_SMPI_ALLOCATOR=tcmalloc") && Catch::Contains("allowed: jemalloc, system"));
}

TEST_CASE("both allocators give the same simulated figures and wall_clock json names the one that ran") {
  const ScopedVariable no_choice("GISIM_SMPI_ALLOCATOR", std::nullopt);
  const std::string dir = test::scratch_directory("smpi_allocator_runs");
  test::write_file(dir + "/s.json",
                   test::worst_case_scenario("allocator", test::source_path("platforms/gigabit_cluster.json"), "[1, 4]",
                                             "[500, 2000]", 2, 3, "out", ""));
  std::string cells[2];
  nlohmann::json wall[2];
  const char* choices[2] = {"system", ""};
  for (int k = 0; k < 2; ++k) {
    const std::string out = dir + "/out" + std::to_string(k);
    const std::string choice = *choices[k] ? std::string("GISIM_SMPI_ALLOCATOR=") + choices[k] + " " : "";
    const auto r = test::run_command(choice + test::gisim_binary() + " run " + dir + "/s.json --output " + out);
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    cells[k] = test::read_file(out + "/cells.csv");
    wall[k] = nlohmann::json::parse(test::read_file(out + "/wall_clock.json")).at("smpi_allocator");
  }
  CHECK(cells[0].find("simulated") != std::string::npos);
  CHECK(cells[0] == cells[1]);
  CHECK(wall[0] == nlohmann::json{{"name", "system"}, {"library", ""}, {"why", "GISIM_SMPI_ALLOCATOR=system"}});
  const SmpiAllocator chosen = smpi_allocator();
  CHECK(wall[1] == nlohmann::json{{"name", chosen.name}, {"library", chosen.library}, {"why", chosen.why}});
}

TEST_CASE("a bad GISIM_SMPI_ALLOCATOR stops validate and run with exit 2 before anything is written") {
  const std::string dir = test::scratch_directory("smpi_allocator_bad");
  test::write_file(dir + "/s.json",
                   test::worst_case_scenario("allocator", test::source_path("platforms/gigabit_cluster.json"), "[1]",
                                             "[200]", 1, 1, "out", ""));
  for (const char* command : {" validate ", " run "}) {
    const auto r = test::run_command("GISIM_SMPI_ALLOCATOR=fast " + test::gisim_binary() + command + dir +
                                     "/s.json --output " + dir + "/out");
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("GISIM_SMPI_ALLOCATOR=fast: not an allocator; allowed: jemalloc, system") != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(dir + "/out"));
    CHECK_FALSE(std::filesystem::exists(dir + "/out.partial"));
  }
}
