// Issue 11: cluster platforms past 8 machines. `nodes.count` counts slaves (the master's machine
// comes on top), the shipped what-if clusters hold thousands, the paper's platforms keep their
// real limits, and a fat tree of any size is one SimGrid accepts.
#include <catch2/catch.hpp>

#include "sim_test_support.hpp"

#include <filesystem>
#include <numeric>

using namespace gisim;

namespace {

std::string scenario_text(const std::string& platform, const std::string& machines) {
  return test::worst_case_scenario("cluster_count", platform, machines, "[200]", 1, 1, "out");
}

// A shipped platform with one piece of text replaced, written to `path`.
void write_edited_platform(const std::string& shipped, const std::string& from, const std::string& to,
                           const std::string& path) {
  std::string platform = test::read_file(test::source_path("platforms/" + shipped));
  const auto at = platform.find(from);
  REQUIRE(at != std::string::npos);
  test::write_file(path, platform.replace(at, from.size(), to));
}

int lines_of(const std::string& text) { return int(std::count(text.begin(), text.end(), '\n')); }

}  // namespace

TEST_CASE("nodes.count is the number of slaves, the master's machine comes on top") {
  const std::string dir = test::scratch_directory("nodes_count");
  write_edited_platform("gigabit_cluster.json", "\"count\": 16384", "\"count\": 4", dir + "/four.json");
  const PlatformModel four = load_platform_model(dir + "/four.json");
  CHECK(four.max_slaves() == 4);

  SECTION("a sweep up to count runs; the generated platform has count + 1 hosts") {
    test::write_file(dir + "/ok.json", scenario_text(dir + "/four.json", "[1, 4]"));
    const auto r = test::run_command(test::gisim_binary() + " run " + dir + "/ok.json --output " + dir + "/ok_out");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    const std::string cells = test::read_file(dir + "/ok_out/cells.csv");
    CHECK(cells.find("\n4,200,") != std::string::npos);
    const auto g = generate_simgrid_platform(four, 4, dir);
    CHECK(lines_of(test::read_file(g.hostfile_path)) == 5);
    CHECK(test::read_file(g.xml_path).find("radical=\"0-4\"") != std::string::npos);
  }
  SECTION("one slave more is refused by validate and run, naming the limit") {
    test::write_file(dir + "/over.json", scenario_text(dir + "/four.json", "[1, 5]"));
    for (const char* verb : {"validate", "run"}) {
      const auto r = test::run_command(test::gisim_binary() + " " + verb + " " + dir + "/over.json");
      INFO(verb << ": " << r.output);
      CHECK(r.exit_code == 2);
      CHECK(r.output.find("holds at most 4") != std::string::npos);
      CHECK(r.output.find("allowed [1, 4]") != std::string::npos);
    }
  }
}

TEST_CASE("shipped what-if clusters hold 16384 slaves and the paper's platforms keep their limits") {
  for (const char* file : {"gigabit_cluster.json", "ten_gbe_cluster.json", "infiniband_fat_tree.json"}) {
    INFO(file);
    CHECK(load_platform_model(test::source_path(std::string("platforms/") + file)).max_slaves() == 16384);
  }
  CHECK(load_platform_model(test::source_path("platforms/gigabit_beowulf.json")).max_slaves() == 8);
  CHECK(load_platform_model(test::source_path("platforms/vm_alpha.json")).max_slaves() == 8);
  CHECK(load_platform_model(test::source_path("platforms/vm_alpha_calibrated.json")).max_slaves() == 8);
}

TEST_CASE("the fat tree holds every host with as few levels as its switches allow") {
  for (long long hosts : {1LL, 2LL, 36LL, 37LL, 648LL, 649LL, 4097LL, 11664LL, 11665LL, 16385LL}) {
    INFO("hosts " << hosts);
    const FatTreeShape t = fat_tree_shape(hosts, 36);
    CHECK(t.nodes == std::accumulate(t.down.begin(), t.down.end(), 1LL, std::multiplies<long long>()));
    CHECK(t.nodes >= hosts);
    CHECK(t.down.back() <= 36);
    for (std::size_t i = 0; i + 1 < t.down.size(); ++i) CHECK(t.down[i] == 18);
    // One level fewer would not hold them all.
    long long capacity_below = 36;
    for (int l = 1; l < t.levels - 1; ++l) capacity_below *= 18;
    if (t.levels > 1) CHECK(capacity_below < hosts);
  }
  CHECK(fat_tree_shape(40, 36).topo_parameters() == "2;18,3;1,18;1,1");
  CHECK_THROWS(fat_tree_shape(10, 35));
}

TEST_CASE("a fat-tree cluster platform runs a sweep past one switch") {
  const std::string dir = test::scratch_directory("fat_tree_run");
  test::write_file(dir + "/ft.json", scenario_text(test::source_path("platforms/infiniband_fat_tree.json"), "[1, 40]"));
  const auto r = test::run_command(test::gisim_binary() + " run " + dir + "/ft.json --output " + dir + "/out");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(test::read_file(dir + "/out/cells.csv").find("\n40,200,") != std::string::npos);
}

TEST_CASE("a fat-tree platform with an odd port count is refused naming the parameter") {
  const std::string dir = test::scratch_directory("fat_tree_ports");
  write_edited_platform("infiniband_fat_tree.json", "\"value\": 36", "\"value\": 35", dir + "/odd.json");
  test::write_file(dir + "/s.json", scenario_text(dir + "/odd.json", "[1]"));
  const auto r = test::run_command(test::gisim_binary() + " validate " + dir + "/s.json");
  INFO(r.output);
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("parameters.switch_ports.value") != std::string::npos);
  CHECK(r.output.find("even") != std::string::npos);
}

TEST_CASE("gisim platform writes the platform, hostfile and smpirun options another SMPI program can use") {
  const std::string dir = test::scratch_directory("platform_command");
  auto r = test::run_command(test::gisim_binary() + " platform " + test::source_path("platforms/ten_gbe_cluster.json") +
                             " --slaves 100 --out " + dir + "/p --smpi-cfg smpi/gather:ompi_binomial");
  INFO(r.output);
  REQUIRE(r.exit_code == 0);
  CHECK(lines_of(test::read_file(dir + "/p/hostfile")) == 101);
  const std::string cfg = test::read_file(dir + "/p/smpirun_cfg.txt");
  CHECK(cfg.find("--cfg=smpi/barrier:ompi_tree\n") != std::string::npos);
  CHECK(cfg.find("--cfg=smpi/gather:ompi_binomial\n") != std::string::npos);
  CHECK(cfg.find("--cfg=network/model:CM02\n") != std::string::npos);
  r = test::run_command(test::gisim_binary() + " platform " + test::source_path("platforms/gigabit_beowulf.json") +
                        " --slaves 9 --out " + dir + "/q");
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("holds at most 8") != std::string::npos);
}
