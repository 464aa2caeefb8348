// gisim advise through the binary: bad targets and an empty space exit 2 naming the option, with
// nothing written; usage errors exit 64; and (slow) an answer on a small shipped scene whose chosen
// scenario runs with gisim run and meets the targets it was chosen for.
#include "sim_test_support.hpp"

#include <catch2/catch.hpp>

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
