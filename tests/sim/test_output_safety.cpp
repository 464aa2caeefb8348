// Where gisim writes: no command writes over one of its inputs (output_guard.hpp), two runs never
// share a results folder (output_lock.hpp), and an output path is resolved and checked before the
// first cell runs. Each refusal exits 2, names both paths and leaves every input byte for byte.
#include <catch2/catch.hpp>

#include "common/photon_map_file.hpp"
#include "common/whole_scene_map.hpp"
#include "scene_loader.hpp"
#include "sim_test_support.hpp"

#include <filesystem>

using namespace gisim;
namespace fs = std::filesystem;

namespace {

std::string gisim_in(const std::string& dir, const std::string& arguments) {
  return "cd '" + dir + "' && " + test::gisim_binary() + " " + arguments;
}

void copy_source(const std::string& relative, const std::string& to) {
  fs::copy_file(test::source_path(relative), to, fs::copy_options::overwrite_existing);
}

// A folder holding one of each input a command reads: a scene, a photon map traced on it, a physical
// scenario on that scene, a platform, a ping-pong measurement and kernel figures.
std::string inputs_folder(const std::string& name) {
  const std::string dir = test::scratch_directory(name);
  copy_source("scenarios/scenes/analytic_point_plane.json", dir + "/scene.json");
  copy_source("platforms/vm_alpha.json", dir + "/platform.json");
  copy_source("results/fidelity/pingpong_localhost.json", dir + "/m.json");
  copy_source("results/kernels/cpu_twin_figures.json", dir + "/figures.json");
  write_photon_map(trace_whole_scene_map(load_scene(dir + "/scene.json"), 2000, 1, 0, 4), dir + "/map.hits", 2000);
  test::write_file(dir + "/s.json", R"({"name": "guard", "platform": ")" +
                                        test::source_path("platforms/gigabit_beowulf.json") +
                                        R"(", "scene": "scene.json", "devices": {"master": ")" +
                                        test::source_path("platforms/devices/cpu_core.json") + R"(", "slave": ")" +
                                        test::source_path("platforms/devices/gtx680.json") +
                                        R"("}, "cycle": {"traffic": "physical", "bounce_limit": 2, "frames": 1},
                                        "sweep": {"machines": [1], "photons": [1000]}, "output": "out"})");
  return dir;
}

}  // namespace

TEST_CASE("no command writes over one of its inputs: exit 2, both paths named, the input unchanged") {
  const std::string dir = inputs_folder("guard_inputs");
  fs::create_hard_link(dir + "/map.hits", dir + "/map_link.hits");
  fs::create_directory_symlink(dir, dir + "/here");
  struct Case {
    const char* arguments;
    const char* input;  // the file aimed at, which must keep its bytes
  };
  const Case cases[] = {
      {"render map.hits --scene scene.json --out map.hits", "map.hits"},
      {"render map.hits --scene scene.json --out scene.json", "scene.json"},
      {"render map.hits --scene scene.json --out map_link.hits", "map.hits"},  // a hard link of the map
      {"render map.hits --scene scene.json --out here/map.hits", "map.hits"},  // through a symbolic link
      {"render s.json --photons 1000 --out s.json", "s.json"},
      {"render s.json --photons 1000 --out scene.json", "scene.json"},  // an input the scenario names
      {"calibrate-network --from-measurement m.json --out m.json", "m.json"},
      {"calibrate-network --from-measurement m.json --out p.json --report m.json", "m.json"},
      {"calibrate --platform platform.json --out platform.json", "platform.json"},
      {"calibrate --platform platform.json --report platform.json", "platform.json"},
      {"calibrate-device figures.json --out figures.json", "figures.json"},
  };
  for (const auto& c : cases) {
    INFO("gisim " << c.arguments);
    const std::string before = test::read_file(dir + "/" + c.input);
    const auto r = test::run_command(gisim_in(dir, c.arguments));
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("an input of this command") != std::string::npos);
    CHECK(r.output.find(c.input) != std::string::npos);
    CHECK(test::read_file(dir + "/" + c.input) == before);
  }
  CHECK_FALSE(fs::exists(dir + "/p.json"));
}

TEST_CASE("two outputs of one command that touch each other are refused before anything is written") {
  const std::string dir = inputs_folder("guard_outputs");
  for (const char* arguments : {"calibrate-network --from-measurement m.json --out p.json --report p.json",
                                "calibrate --platform platform.json --out p.json --report p.json.work/x.md"}) {
    INFO("gisim " << arguments);
    const auto r = test::run_command(gisim_in(dir, arguments));
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("another output of this command") != std::string::npos);
    CHECK_FALSE(fs::exists(dir + "/p.json"));
  }
}

TEST_CASE("merge refuses an output that is, or lies inside, one of its shards, which stay whole") {
  const std::string dir = test::scratch_directory("guard_merge");
  test::write_file(dir + "/s.json",
                   test::worst_case_scenario("guard_merge", test::source_path("platforms/gigabit_cluster.json"),
                                             "[1, 2, 3]", "[1000]", 1, 3, "out"));
  for (int i = 1; i <= 3; ++i) {
    const auto r = test::run_command(gisim_in(dir, "run s.json --shard " + std::to_string(i) + "/3"));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
  }
  const std::string shards = " out.shard-1-of-3 out.shard-2-of-3 out.shard-3-of-3";
  const std::string shard_json = test::read_file(dir + "/out.shard-1-of-3/shard.json");
  for (const char* output : {"out.shard-1-of-3", "out.shard-1-of-3/inner", "out.shard-2-of-3/../out.shard-2-of-3"}) {
    INFO(output);
    const auto r = test::run_command(gisim_in(dir, "merge s.json" + shards + " --output " + output));
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("an input of this command") != std::string::npos);
  }
  CHECK(test::read_file(dir + "/out.shard-1-of-3/shard.json") == shard_json);
  CHECK_FALSE(fs::exists(dir + "/out.shard-1-of-3/inner"));
  const auto merged = test::run_command(gisim_in(dir, "merge s.json" + shards + " --output merged"));
  INFO(merged.output);
  CHECK(merged.exit_code == 0);
}

TEST_CASE("an output named with .. is resolved before the first cell: the run completes, nothing stray is left") {
  const std::string dir = test::scratch_directory("guard_dotdot");
  test::write_file(dir + "/s.json",
                   test::worst_case_scenario("guard_dotdot", test::source_path("platforms/gigabit_cluster.json"),
                                             "[1, 2]", "[1000]", 1, 3, "unused"));
  const auto r = test::run_command(gisim_in(dir, "run s.json --output res/../res"));
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(fs::exists(dir + "/res/.gisim-result"));
  CHECK(fs::exists(dir + "/res/cells.csv"));
  for (const char* stray : {"res.work", "res.partial", "res.lock", "unused"})
    CHECK_FALSE(fs::exists(dir + "/" + stray));
}

TEST_CASE(
    "a second run into a folder another run is writing is refused at once, naming its pid, and the first goes on") {
  const std::string dir = test::scratch_directory("guard_two_runs");
  test::write_file(dir + "/s.json", R"({"name": "two_runs", "platform": ")" +
                                        test::source_path("platforms/vm_alpha.json") +
                                        R"(", "cycle": {"traffic": "worst_case", "bounce_limit": 3, "frames": 50},
    "sweep": {"machines": {"from": 1, "to": 8}, "photons": {"from": 1000, "to": 20000, "step": 1000}}, "output": "out"})");
  // The first run is interrupted once it has recorded a cell, after the second has tried: an
  // undisturbed first run keeps its completed cells (exit 130), a reset one would fail.
  const auto r = test::run_command(
      "cd '" + dir + "' && { " + test::gisim_binary() +
      " run s.json > first.log 2>&1 & p=$!; for i in $(seq 1 600); do [ -s out.work/frames.jsonl.cells ] && break; "
      "sleep 0.1; done; " +
      test::gisim_binary() +
      " run s.json; echo \"second=$? first_pid=$p\"; "
      "kill -0 $p && echo first_still_running; kill -INT $p; wait $p; echo \"first=$?\"; }");
  INFO(r.output);
  INFO(test::read_file(dir + "/first.log"));
  const auto pid_at = r.output.find("first_pid=");
  REQUIRE(pid_at != std::string::npos);
  const std::string pid =
      r.output.substr(pid_at + 10, r.output.find_first_not_of("0123456789", pid_at + 10) - pid_at - 10);
  CHECK(r.output.find("second=2") != std::string::npos);
  CHECK(r.output.find("another gisim (pid " + pid + ") is writing these results") != std::string::npos);
  CHECK(r.output.find("first_still_running") != std::string::npos);
  CHECK(r.output.find("first=130") != std::string::npos);
  CHECK(fs::exists(dir + "/out.partial/PARTIAL.md"));
  CHECK_FALSE(fs::exists(dir + "/out.lock"));
}

TEST_CASE("a lock a killed run left is taken over, and a file of the user's at the lock's path is never replaced") {
  const std::string dir = test::scratch_directory("guard_stale_lock");
  test::write_file(dir + "/s.json",
                   test::worst_case_scenario("guard_stale_lock", test::source_path("platforms/gigabit_cluster.json"),
                                             "[1]", "[1000]", 1, 3, "out"));
  test::write_file(dir + "/out.lock", "4194999\n");  // no process holds it: its run was killed
  auto r = test::run_command(gisim_in(dir, "run s.json"));
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(r.output.find("taking over the lock a stopped run (pid 4194999) left") != std::string::npos);
  CHECK_FALSE(fs::exists(dir + "/out.lock"));

  test::write_file(dir + "/out.lock", "my own notes\n");
  r = test::run_command(gisim_in(dir, "run s.json"));
  INFO(r.output);
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("is not a lock gisim wrote") != std::string::npos);
  CHECK(test::read_file(dir + "/out.lock") == "my own notes\n");
}
