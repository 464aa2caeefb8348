// The gisim command line: --version (the version, the commit, the build), the subcommands, and one exit status per
// class (README.md): 0 done, 1 the run failed, 2 bad input, 64 usage error.
#include <catch2/catch.hpp>

#include "sim_test_support.hpp"

#include <filesystem>
#include <sstream>

using namespace gisim;

namespace {

test::CommandResult run_gisim(const std::string& arguments) {
  return test::run_command(test::gisim_binary() + " " + arguments);
}

// The first line of a command's output, trailing newline removed; "" when it printed nothing.
std::string first_line(const std::string& command) {
  const auto r = test::run_command(command);
  return r.exit_code == 0 ? r.output.substr(0, r.output.find('\n')) : "";
}

// A variable of the build's CMakeCache.txt ("" when absent).
std::string cmake_cache_value(const std::string& name) {
  std::istringstream in(test::read_file(GISIM_BINARY_DIR "/CMakeCache.txt"));
  for (std::string line; std::getline(in, line);)
    if (line.rfind(name + ":", 0) == 0) return line.substr(line.find('=') + 1);
  return "";
}

}  // namespace

TEST_CASE("gisim --version names the version and commit and build type and the libraries built with") {
  const auto r = run_gisim("--version");
  CHECK(r.exit_code == 0);
  // Each figure from its own source (git, mpichversion, the CMake cache, nvcc, pkg-config), not from
  // the header gisim's build generates.
  const std::string commit = first_line("git -C " GISIM_SOURCE_DIR " rev-parse --short=12 HEAD 2>/dev/null");
  const std::string mpich = first_line("mpichversion 2>/dev/null");  // "MPICH Version:    \t4.0.2"
  const bool mpich_built = std::filesystem::exists(GISIM_BINARY_DIR "/sim/gisim_cycle_mpich");
  const std::string nvcc = cmake_cache_value("CMAKE_CUDA_COMPILER");
  const bool cuda_built = cmake_cache_value("GISIM_WITH_CUDA") != "OFF" && !nvcc.empty();
  std::string cuda = "not built";
  if (cuda_built) {
    const auto v = test::run_command(nvcc + " --version").output;  // "... release 13.0, V13.0.88"
    const auto at = v.rfind(", V") + 3;
    cuda = v.substr(at, v.find('\n', at) - at);
  }
  const std::string expected = "gisim " GISIM_PROJECT_VERSION "\ncommit: " + (commit.empty() ? "unknown" : commit) +
                               "\nbuild type: " + cmake_cache_value("CMAKE_BUILD_TYPE") +
                               "\nSimGrid: " + first_line("pkg-config --modversion simgrid") +
                               "\nMPICH: " + (mpich_built ? mpich.substr(mpich.find_last_of(" \t") + 1) : "not built") +
                               "\nCUDA: " + cuda + "\n";
  CHECK(r.output == expected);
}

TEST_CASE("usage errors exit 64 and say what is wrong") {
  for (const char* arguments : {"", "frobnicate", "run --backend nowhere x.json", "run x.json --no-such-option",
                                "kernels-info tpu", "calibrate --iterations 0"}) {
    INFO("gisim " << arguments);
    const auto r = run_gisim(arguments);
    CHECK(r.exit_code == 64);
    CHECK_FALSE(r.output.empty());
  }
  CHECK(run_gisim("--help").exit_code == 0);
  CHECK(run_gisim("run --help").exit_code == 0);
}

TEST_CASE("a mistyped command is named with the commands there are") {
  const auto r = run_gisim("rnu x");
  INFO(r.output);
  CHECK(r.exit_code == 64);
  CHECK(r.output.find("unknown command \"rnu\"; the commands: run, validate") != std::string::npos);
}

TEST_CASE("validate takes the default job as run does, reports a shard's own cells and finds shipped scenarios") {
  const auto whole = run_gisim("validate");
  INFO(whole.output);
  CHECK(whole.exit_code == 0);
  CHECK(whole.output.find("valid scenario \"paper_vm_sweep\"") != std::string::npos);
  const auto shard = run_gisim("validate --shard 2/4");
  INFO(shard.output);
  CHECK(shard.exit_code == 0);
  CHECK(shard.output.find("shard 2/4 runs 40 of those 160 cells (cell k when k mod 4 = 1)") != std::string::npos);
  // A relative scenario path that is not under the current folder is looked up in gisim's data.
  const std::string dir = test::scratch_directory("scenario_from_data");
  const auto shipped =
      test::run_command("cd '" + dir + "' && " + test::gisim_binary() + " validate scenarios/analytic_caustic.json");
  INFO(shipped.output);
  CHECK(shipped.exit_code == 0);
  CHECK(shipped.output.find("valid scenario \"analytic_caustic\"") != std::string::npos);
  const auto missing =
      test::run_command("cd '" + dir + "' && " + test::gisim_binary() + " validate scenarios/nowhere.json");
  CHECK(missing.exit_code == 2);
  CHECK(missing.output.find("scenarios/nowhere.json") != std::string::npos);
}

TEST_CASE("validate --print-output names the folder run writes: --output or the shard folder or the output key") {
  const std::string dir = std::filesystem::canonical(test::scratch_directory("print_output")).string();
  std::filesystem::create_directories(dir + "/scen/sub");
  std::filesystem::create_directories(dir + "/cwd");
  const std::string body = "\"platform\": \"" + test::source_path("platforms/vm_alpha_calibrated.json") +
                           "\", \"cycle\": {\"traffic\": \"worst_case\", \"variant\": \"blocking\", \"bounce_limit\": "
                           "3, \"frames\": 1}, \"sweep\": {\"machines\": [1, 2], \"photons\": [1000]}";
  test::write_file(dir + "/scen/plain.json", "{\"name\": \"plain\", " + body + "}");
  test::write_file(dir + "/scen/sub/keyed.json", "{\"name\": \"keyed\", \"output\": \"../out/keyed\", " + body + "}");
  const auto printed = [&](const std::string& arguments) {
    const auto r = test::run_command("cd '" + dir + "/cwd' && " + test::gisim_binary() + " validate " + arguments +
                                     " --print-output 2>/dev/null");
    INFO("validate " << arguments << " --print-output: exit " << r.exit_code << ": " << r.output);
    CHECK(r.exit_code == 0);
    return r.output;
  };
  // Without an output key: results/runs/NAME under the current folder, not beside the scenario.
  CHECK(printed("../scen/plain.json") == dir + "/cwd/results/runs/plain\n");
  CHECK(printed("../scen/plain.json --shard 2/4") == dir + "/cwd/results/runs/plain.shard-2-of-4\n");
  CHECK(printed("../scen/plain.json --shard 2/4 --output mine/../here") == dir + "/cwd/here\n");
  // The output key is relative to the scenario file.
  CHECK(printed("../scen/sub/keyed.json") == dir + "/scen/out/keyed\n");
  CHECK(printed(dir + "/scen/sub/keyed.json --shard 1/2") == dir + "/scen/out/keyed.shard-1-of-2\n");
  // And run writes exactly there.
  const auto run =
      test::run_command("cd '" + dir + "/cwd' && " + test::gisim_binary() + " run ../scen/plain.json --shard 2/2");
  INFO(run.output);
  CHECK(run.exit_code == 0);
  CHECK(std::filesystem::is_directory(dir + "/cwd/results/runs/plain.shard-2-of-2"));
  // A folder run would refuse is refused here too, naming it.
  const auto refused = test::run_command("cd '" + dir + "/cwd' && " + test::gisim_binary() +
                                         " validate ../scen/plain.json --output / --print-output");
  CHECK(refused.exit_code == 2);
  CHECK(refused.output.find("--output") != std::string::npos);
}

TEST_CASE("bad input exits 2 naming the file") {
  const std::string dir = test::scratch_directory("exit_bad_input");
  test::write_file(dir + "/malformed.json", "{\"name\": ");
  for (const std::string& file : {dir + "/malformed.json", dir + "/missing.json"})
    for (const char* command : {"validate ", "run "}) {
      INFO(command << file);
      const auto r = run_gisim(command + file);
      CHECK(r.exit_code == 2);
      CHECK(r.output.find(file) != std::string::npos);
    }
  const auto r = run_gisim("calibrate-device " + dir + "/missing.json --out " + dir + "/model.json");
  CHECK(r.exit_code == 2);
}

TEST_CASE("a run that fails once started exits 1") {
  const std::string dir = test::scratch_directory("exit_run_failed");
  const auto r = test::run_command("GISIM_CYCLE_SMPI=" + dir + "/no_such_program.so " + test::gisim_binary() + " run " +
                                   test::source_path("scenarios/paper_vm_sweep.json") + " --output " + dir + "/run");
  CHECK(r.exit_code == 1);
  CHECK(r.output.find("no_such_program.so") != std::string::npos);
}

TEST_CASE("gisim kernels-info says which back end a device choice picks") {
  const auto cpu = run_gisim("kernels-info cpu");
  CHECK(cpu.exit_code == 0);
  CHECK(cpu.output.find("device \"cpu\" selects: cpu-twin") != std::string::npos);
  const auto automatic = run_gisim("kernels-info");
  CHECK(automatic.exit_code == 0);
  CHECK(automatic.output.find("device \"auto\" selects: ") != std::string::npos);
  // "cuda" either finds a usable device or fails as a run failure, saying why.
  const auto cuda = run_gisim("kernels-info cuda");
  if (automatic.output.find("selects: cuda") != std::string::npos) CHECK(cuda.exit_code == 0);
  else CHECK(cuda.exit_code == 1);
}

TEST_CASE("the comparison with the paper names the clock of the backend that ran") {
  const std::string dir = test::scratch_directory("comparison_clock");
  test::write_file(dir + "/table6.csv", "photons,machines_1\n1000,10\n");
  test::write_file(dir + "/scenario.json", R"({"name": "clock_label", "platform": ")" +
                                               test::source_path("platforms/vm_alpha_calibrated.json") + R"(",
    "cycle": {"traffic": "worst_case", "bounce_limit": 3, "frames": 1},
    "sweep": {"machines": [1], "photons": [1000]}, "compare": {"table6_ms": "table6.csv"}})");
  for (const auto& [backend, clock] : {std::pair{"smpi", "(simulated clock)"}, std::pair{"mpich", "(wall clock)"}}) {
    INFO(backend);
    if (std::string(backend) == "mpich" &&
        !std::filesystem::exists(std::string(GISIM_BINARY_DIR) + "/sim/gisim_cycle_mpich"))
      continue;  // built without MPICH
    const std::string out = dir + "/" + backend;
    const auto r = run_gisim(std::string("run ") + dir + "/scenario.json --backend " + backend + " --output " + out);
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const std::string md = test::read_file(out + "/comparison.md");
    CHECK(md.find(std::string("Table 6: mean time per frame, ms ") + clock) != std::string::npos);
  }
}

TEST_CASE("gisim calibrate writes under results/runs of the current folder, never over the committed model", "[slow]") {
  const std::string dir = test::scratch_directory("calibrate_default_out");
  const std::string committed = test::source_path("platforms/vm_alpha_calibrated.json");
  const std::string before = test::read_file(committed);
  const auto r = test::run_command("cd " + dir + " && " + test::gisim_binary() +
                                   " calibrate --fit bridge_latency --iterations 1 --polish-median 0");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const std::string model = test::read_file(dir + "/results/runs/calibration/vm_alpha_calibrated.json");
  CHECK(model.find("prior 5e-05 from vm_alpha.json") != std::string::npos);  // not "prior 0.000050"
  CHECK(std::filesystem::exists(dir + "/results/runs/calibration/vm_alpha_fit.md"));
  CHECK(test::read_file(committed) == before);
}
