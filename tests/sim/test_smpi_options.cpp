// Issue 11: smpirun options a scenario ("smpi") or `--smpi-cfg` sets, validated before anything
// runs, and the collectives gisim chooses for scale on the what-if clusters.
#include <catch2/catch.hpp>

#include "frontend/input/smpi_options.hpp"
#include "frontend/launch/launcher.hpp"
#include "sim_test_support.hpp"

#include <cstdlib>
#include <filesystem>

using namespace gisim;

namespace {

std::string scenario_text(const std::string& platform, const std::string& smpi) {
  return test::worst_case_scenario("smpi_cfg", platform, "[1, 2]", "[200]", 1, 1, "out", smpi);
}

}  // namespace

TEST_CASE("bad smpirun options fail in validate and run, naming where, the key and what is allowed") {
  const std::string dir = test::scratch_directory("smpi_cfg_bad");
  const std::string platform = test::source_path("platforms/gigabit_cluster.json");
  struct Case {
    const char* what;
    std::string smpi;  // scenario key
    std::string cli;   // or command line
    std::vector<std::string> expected;
  };
  const std::vector<Case> cases = {
      {"unknown algorithm in the scenario",
       R"(, "smpi": {"smpi/barrier": "fastest"})",
       "",
       {"smpi.smpi/barrier", "\"fastest\" is not allowed", "ompi_tree"}},
      {"unknown key in the scenario", R"(, "smpi": {"smpi/turbo": "yes"})", "", {"smpi.smpi/turbo", "allowed keys"}},
      {"a key gisim sets itself", R"(, "smpi": {"smpi/simulate-computation": "yes"})", "", {"gisim sets"}},
      {"a number out of range", R"(, "smpi": {"contexts/nthreads": 0})", "", {"contexts/nthreads", "[1, 256]"}},
      {"not a string", R"(, "smpi": {"smpi/barrier": [1]})", "", {"smpi.smpi/barrier", "a string or a number"}},
      {"unknown algorithm on the command line", "", "--smpi-cfg smpi/gather:fastest", {"--smpi-cfg", "ompi_binomial"}},
      {"no colon on the command line", "", "--smpi-cfg smpi/barrier", {"--smpi-cfg", "KEY:VALUE"}},
      {"smpirun options with MPICH", "", "--backend mpich --smpi-cfg smpi/barrier:ompi_tree", {"--backend smpi only"}},
  };
  for (const auto& c : cases) {
    INFO(c.what);
    test::write_file(dir + "/s.json", scenario_text(platform, c.smpi));
    for (const char* verb : {"validate", "run"}) {
      const auto r = test::run_command(test::gisim_binary() + " " + verb + " " + dir + "/s.json " + c.cli);
      INFO(verb << ": " << r.output);
      CHECK(r.exit_code == 2);
      if (c.cli.empty()) CHECK(r.output.find(dir + "/s.json") != std::string::npos);
      for (const auto& f : c.expected) CHECK(r.output.find(f) != std::string::npos);
      CHECK_FALSE(std::filesystem::exists(dir + "/out"));
    }
  }
}

TEST_CASE("the scenario's and the command line's smpirun options reach smpirun, the command line last") {
  const std::string dir = test::scratch_directory("smpi_cfg_good");
  test::write_file(dir + "/s.json",
                   scenario_text(test::source_path("platforms/gigabit_cluster.json"),
                                 R"(, "smpi": {"smpi/barrier": "ompi_bruck", "smpi/gather": "ompi_binomial"})"));
  const auto r = test::run_command(test::gisim_binary() + " run " + dir +
                                   "/s.json --smpi-cfg smpi/barrier:mpich --output " + dir + "/out");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  const std::string summary = test::read_file(dir + "/out/summary.json");
  CHECK(summary.find("\"smpi/barrier\": \"mpich\"") != std::string::npos);
  CHECK(summary.find("\"smpi/gather\": \"ompi_binomial\"") != std::string::npos);
  CHECK(summary.find("ompi_bruck") == std::string::npos);
  CHECK(summary.find("\"network/model\": \"CM02\"") != std::string::npos);
}

TEST_CASE("an SMPI launch starts smpimain itself and through smpirun where smpimain is not found alike") {
  const SmpiOptions cfg = {{"network/model", "CM02"}};
  setenv("GISIM_SMPI_ALLOCATOR", "system", 1);  // the preload's own test: test_smpi_allocator.cpp
  unsetenv("GISIM_SMPIMAIN");
  const std::string direct = smpi_command("p.xml", "hosts", 3, cfg, "/x/prog.so", "plan.json");
  INFO(direct);
  CHECK(direct.rfind("SMPI_GLOBAL_SIZE=3 exec '", 0) == 0);
  CHECK(direct.find("/simgrid/smpimain' '/x/prog.so' --cfg=smpi/privatization:no --cfg=smpi/np:3 "
                    "--cfg=smpi/hostfile:'hosts' --cfg=surf/precision:1e-9 --cfg=network/model:SMPI") !=
        std::string::npos);
  CHECK(direct.find("--cfg='network/model:CM02' --log=root.thres:warning 'p.xml' plan.json") != std::string::npos);
  setenv("GISIM_SMPIMAIN", "/nonexistent/smpimain", 1);
  const std::string wrapped = smpi_command("p.xml", "hosts", 3, cfg, "/x/prog.so", "plan.json");
  unsetenv("GISIM_SMPIMAIN");
  unsetenv("GISIM_SMPI_ALLOCATOR");
  INFO(wrapped);
  CHECK(wrapped.rfind("smpirun -platform 'p.xml' -hostfile 'hosts' -np 3 -no-privatize ", 0) == 0);
  CHECK(wrapped.find("--log=root.thres:warning '/x/prog.so' plan.json") != std::string::npos);

  // Both run the frames to the same simulated figures.
  const std::string dir = test::scratch_directory("smpi_launch_alike");
  test::write_file(dir + "/s.json", scenario_text(test::source_path("platforms/gigabit_cluster.json"), ""));
  std::string cells[2];
  for (int through_smpirun = 0; through_smpirun < 2; ++through_smpirun) {
    const std::string out = dir + "/out" + std::to_string(through_smpirun);
    const auto r = test::run_command(std::string(through_smpirun ? "GISIM_SMPIMAIN=/nonexistent/smpimain " : "") +
                                     test::gisim_binary() + " run " + dir + "/s.json --output " + out);
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    cells[through_smpirun] = test::read_file(out + "/cells.csv");
  }
  CHECK(cells[0].find("simulated") != std::string::npos);
  CHECK(cells[0] == cells[1]);
}

TEST_CASE("what-if clusters get the tree barrier by default, the paper's platforms SimGrid's default") {
  CHECK(scale_smpi_defaults(load_platform_model(test::source_path("platforms/gigabit_cluster.json"))).at(0).value ==
        "ompi_tree");
  CHECK(scale_smpi_defaults(load_platform_model(test::source_path("platforms/infiniband_fat_tree.json"))).size() == 1);
  CHECK(scale_smpi_defaults(load_platform_model(test::source_path("platforms/gigabit_beowulf.json"))).empty());
  CHECK(scale_smpi_defaults(load_platform_model(test::source_path("platforms/vm_alpha_calibrated.json"))).empty());
  const SmpiOptions merged = merge_smpi_options({{"a", "1"}, {"b", "2"}}, {{"b", "3"}, {"c", "4"}});
  REQUIRE(merged.size() == 3);
  CHECK(merged[1].value == "3");
  CHECK(merged[2].key == "c");
}
