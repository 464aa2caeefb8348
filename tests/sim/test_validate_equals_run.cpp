// Issue 14: everything `run` would refuse, `validate` refuses first, quickly, with exit status 2 and
// a message naming the file and the key; no input makes either hang.
#include <catch2/catch.hpp>

#include "sim_test_support.hpp"

#include "dispatch.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>

using namespace gisim;

namespace {

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  REQUIRE(at != std::string::npos);
  return s.replace(at, from.size(), to);
}

// A physical scenario whose every input is an absolute path into the source tree, to be edited.
std::string physical_scenario() {
  return R"({
  "name": "validate_case",
  "platform": ")" +
         test::source_path("platforms/gigabit_beowulf.json") + R"(",
  "scene": ")" +
         test::source_path("scenarios/scenes/cornell_box.json") + R"(",
  "devices": {"master": ")" +
         test::source_path("platforms/devices/cpu_core.json") + R"(", "slave": ")" +
         test::source_path("platforms/devices/gtx680.json") + R"("},
  "cycle": {"traffic": "physical", "bounce_limit": 2, "frames": 1},
  "sweep": {"machines": [1, 2], "photons": [1000, 2000]},
  "output": "out"
})";
}

struct Expect {
  const char* what;
  std::string scenario;  // the scenario text
  std::vector<std::string> fragments;
};

// validate (and run) exit 2 within seconds, the message holding every fragment; nothing written.
void check_refused(const std::string& dir, const Expect& c, bool also_run = true) {
  INFO(c.what);
  const std::string file = dir + "/scenario.json";
  test::write_file(file, c.scenario);
  for (const char* verb : {"validate", "run"}) {
    if (!also_run && std::string(verb) == "run") continue;
    const auto start = std::chrono::steady_clock::now();
    const auto r = test::run_command("timeout 60 " + test::gisim_binary() + " " + verb + " " + file);
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    INFO(verb << " (" << wall_s << " s wall): " << r.output);
    CHECK(r.exit_code == 2);
    for (const auto& f : c.fragments) CHECK(r.output.find(f) != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(dir + "/out"));
    CHECK_FALSE(std::filesystem::exists(dir + "/out.work"));
  }
}

}  // namespace

TEST_CASE("platform host names that break the generated XML or hostfile are refused by validate") {
  const std::string dir = test::scratch_directory("validate_hosts");
  const std::string platform = test::read_file(test::source_path("platforms/gigabit_beowulf.json"));
  const std::string worst_case = R"({"name": "hosts_case", "platform": "platform.json",
    "cycle": {"traffic": "worst_case", "bounce_limit": 2, "frames": 1},
    "sweep": {"machines": [1, 2], "photons": [1000]}, "output": "out"})";
  struct HostCase {
    const char* what;
    std::string name;
    std::string fragment;
  };
  for (const HostCase& h : std::vector<HostCase>{{"quote", "sl\\\"ave", "is not allowed"},
                                                 {"less-than", "sl<ave", "is not allowed"},
                                                 {"ampersand", "a&b", "is not allowed"},
                                                 {"colon", "node:2", "is not allowed"},
                                                 {"newline", "a\\nb", "is not allowed"},
                                                 {"duplicate", "master", "duplicate host name \"master\""}}) {
    test::write_file(dir + "/platform.json", replace(platform, "\"slave-1\"", "\"" + h.name + "\""));
    check_refused(dir, {h.what, worst_case, {dir + "/platform.json", "hosts[1].name", h.fragment}});
  }
  SECTION("eager_threshold above what SimGrid reads as an int") {
    test::write_file(dir + "/platform.json", replace(platform, "\"value\": 65536", "\"value\": 3e9"));
    check_refused(dir, {"eager_threshold 3e9", worst_case, {"parameters.eager_threshold.value", "2.14748e+09"}});
  }
  SECTION("eager_threshold not a whole number of bytes (fuzz campaign, mutant 9487 of seed 14)") {
    test::write_file(dir + "/platform.json", replace(platform, "\"value\": 65536", "\"value\": 3.5"));
    check_refused(dir,
                  {"eager_threshold 3.5", worst_case, {"parameters.eager_threshold.value", "whole number of bytes"}});
  }
}

TEST_CASE("a scene that cannot be split among the slaves is refused by validate with scene and key") {
  const std::string dir = test::scratch_directory("validate_empty_scene");
  test::write_file(dir + "/flat.json", R"({"materials": [{"name": "w", "type": "diffuse", "albedo": [0.5,0.5,0.5]}],
    "shapes": [{"type": "mesh", "material": "w", "vertices": [[0,0,0],[1,0,0],[2,0,0]], "indices": [0,1,2]}],
    "lights": [{"type": "point", "position": [0,1,0], "power": [1,1,1]}],
    "camera": {"position": [0,0,-5], "look_at": [0,0,0], "vertical_fov_deg": 40}})");
  const std::string text =
      replace(physical_scenario(), test::source_path("scenarios/scenes/cornell_box.json"), dir + "/flat.json");
  check_refused(dir,
                {"zero-area triangles only", text, {dir + "/scenario.json: scene", "cannot be split among 2 slaves"}});
}

TEST_CASE("a slave share over memory_limit_per_rank_MiB is refused by validate and run with exit 2 and the figures") {
  // 12,000 triangles, 4.2 MiB with their BVH and buffers on one slave: only the partition shows that
  // a 1 MiB limit is too small (the photon and hit buffers of 1,000 photons alone need far less).
  const std::string dir = test::scratch_directory("validate_share_memory");
  const std::string sphere = test::write_sphere_mesh_scene(dir, 61, 100);
  const std::string limited =
      replace(replace(replace(physical_scenario(), test::source_path("scenarios/scenes/cornell_box.json"), sphere),
                      "\"output\"", "\"memory_limit_per_rank_MiB\": 1, \"output\""),
              "[1000, 2000]", "[1000]");
  for (const char* design : {"master", "peer_to_peer"}) {
    INFO(design);
    const std::string text = replace(limited, "\"traffic\": \"physical\"",
                                     std::string("\"traffic\": \"physical\", \"distribution\": \"") + design + "\"");
    check_refused(dir, {"share over the limit",
                        text,
                        {dir + "/scenario.json: memory_limit_per_rank_MiB: on 1 slaves (sweep.machines), slave 1 needs",
                         "triangles and 0 spheres, their BVH and photon buffers for 1000 photons",
                         "more than the limit of 1.0 MiB per rank"}});
  }
  // With room for the share it validates.
  test::write_file(dir + "/scenario.json",
                   replace(limited, "\"memory_limit_per_rank_MiB\": 1,", "\"memory_limit_per_rank_MiB\": 64,"));
  const auto r = test::run_command(test::gisim_binary() + " validate " + dir + "/scenario.json");
  INFO(r.output);
  CHECK(r.exit_code == 0);
}

TEST_CASE(
    "a hierarchical group master over memory_limit_per_rank_MiB is refused by validate and run though its share fits") {
  // At 3,000 photons a slave's share and buffers fit 1 MiB; a group master also holds the k-d tree and
  // a frame's photons in its group's bins and replies, which do not.
  const std::string dir = test::scratch_directory("validate_group_master_memory");
  const std::string limited =
      replace(replace(replace(physical_scenario(), "\"output\"", "\"memory_limit_per_rank_MiB\": 1, \"output\""),
                      "[1000, 2000]", "[3000]"),
              "[1, 2]", "[4]");
  const auto with_design = [&](const std::string& design) {
    return replace(limited, "\"traffic\": \"physical\"",
                   "\"traffic\": \"physical\", \"distribution\": \"" + design + "\"");
  };
  check_refused(dir,
                {"group master over the limit",
                 replace(with_design("hierarchical"), "\"frames\": 1", "\"frames\": 1, \"hierarchy\": {\"groups\": 2}"),
                 {dir + "/scenario.json: memory_limit_per_rank_MiB: on 4 slaves (sweep.machines), slave 1 needs",
                  "and as the group master of 2 slaves", "more than the limit of 1.0 MiB per rank"}});
  // The same shares without the role fit.
  test::write_file(dir + "/scenario.json", with_design("master"));
  const auto r = test::run_command(test::gisim_binary() + " validate " + dir + "/scenario.json");
  INFO(r.output);
  CHECK(r.exit_code == 0);
}

TEST_CASE("a cuda device choice is refused by validate and run where CUDA is not usable and accepted where it is") {
  const std::string dir = test::scratch_directory("validate_cuda_device");
  const std::string text =
      replace(physical_scenario(), "\"frames\": 1", "\"frames\": 1, \"device\": {\"slave\": \"cuda\"}");
  const kernels::CudaProbe cuda = kernels::probe_cuda();
  if (!cuda.usable()) {
    check_refused(dir,
                  {"cuda where CUDA is not usable",
                   text,
                   {dir + "/scenario.json: cycle.device.slave: \"cuda\", but CUDA is not usable on this machine (" +
                        cuda.problem + ")",
                    "allowed here: \"cpu\" or \"auto\""}});
    // Ranks a hostfile places on other machines are not checked here.
    test::write_file(dir + "/hosts", "localhost\n");
    const auto r = test::run_command(test::gisim_binary() + " validate " + dir +
                                     "/scenario.json --backend mpich --hostfile " + dir + "/hosts");
    INFO(r.output);
    CHECK(r.exit_code == 0);
  } else {
    test::write_file(dir + "/scenario.json", text);
    const auto r = test::run_command(test::gisim_binary() + " validate " + dir + "/scenario.json");
    INFO(r.output);
    CHECK(r.exit_code == 0);
  }
}

TEST_CASE("a message over MPI's int count is refused by validate and run, not found by the run") {
  // 60,000,000 photons of 36 bytes on one slave: one 2.0 GiB message, over INT_MAX bytes, while the
  // buffers (4.0 GiB in all) fit this machine's memory; the old validate let it through to the run.
  const std::string dir = test::scratch_directory("validate_message_size");
  const std::string worst_case =
      R"({"name": "message_case", "platform": ")" + test::source_path("platforms/gigabit_beowulf.json") + R"(",
    "cycle": {"traffic": "worst_case", "bounce_limit": 3, "frames": 1},
    "sweep": {"machines": [1], "photons": [60000000]}, "output": "out"})";
  std::vector<std::string> fragments{dir + "/scenario.json: sweep.photons"};
  if (double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGE_SIZE)) > 8.0 * (1 << 30))
    fragments.insert(fragments.end(), {"60000000 photons on 1 slaves need a message of 2059.9 MiB",
                                       "more than MPI's limit of 2048.0 MiB (INT_MAX bytes)"});
  check_refused(dir, {"one message over INT_MAX bytes", worst_case, fragments});
  // Two slaves halve it: accepted.
  test::write_file(dir + "/scenario.json", replace(worst_case, "[1]", "[2]"));
  const auto r = test::run_command(test::gisim_binary() + " validate " + dir + "/scenario.json");
  INFO(r.output);
  CHECK(r.exit_code == 0);
}

TEST_CASE("compare tables are read and checked against the sweep by validate") {
  const std::string dir = test::scratch_directory("validate_compare");
  std::filesystem::create_directories(dir + "/a_folder");
  test::write_file(dir + "/empty.csv", "");
  test::write_file(dir + "/header_only.csv", "photons,machines_1\n");
  test::write_file(dir + "/off_grid.csv", "photons,machines_1,machines_3\n1000,10,20\n");
  test::write_file(dir + "/off_rows.csv", "photons,machines_1\n5000,10\n");
  test::write_file(dir + "/zero.csv", "photons,machines_1\n1000,0\n");
  test::write_file(dir + "/good.csv", "photons,machines_1,machines_2\n1000,10,20\n2000,5,9\n");
  const auto with_compare = [&](const std::string& table) {
    return replace(physical_scenario(), "\"output\": \"out\"",
                   "\"compare\": {\"table6_ms\": \"" + table + "\"}, \"output\": \"out\"");
  };
  check_refused(dir, {"missing", with_compare("nope.csv"), {"scenario.json: compare.table6_ms", "cannot open"}});
  check_refused(dir, {"directory", with_compare("a_folder"), {"scenario.json: compare.table6_ms", "is a directory"}});
  check_refused(dir, {"empty", with_compare("empty.csv"), {"empty.csv: empty table"}});
  check_refused(dir, {"header only", with_compare("header_only.csv"), {"header_only.csv: no rows"}});
  check_refused(dir, {"column off the grid", with_compare("off_grid.csv"), {"compare.table6_ms", "machines_3"}});
  check_refused(dir, {"row off the grid", with_compare("off_rows.csv"), {"compare.table6_ms", "5000 photons"}});
  check_refused(dir, {"zero paper value", with_compare("zero.csv"), {"zero.csv: line 2", "positive finite"}});
  test::write_file(dir + "/scenario.json", with_compare("good.csv"));
  const auto r = test::run_command(test::gisim_binary() + " validate " + dir + "/scenario.json");
  INFO(r.output);
  CHECK(r.exit_code == 0);
}

TEST_CASE("sweeps too large to run are refused at once, with the memory figure where memory is short") {
  const std::string dir = test::scratch_directory("validate_sweep_size");
  const std::string base = physical_scenario();
  check_refused(
      dir, {"photons 2^31", replace(base, "[1000, 2000]", "[2147483648]"), {"sweep.photons", "needs at least", "MiB"}});
  check_refused(dir, {"photons range 1..1e8",
                      replace(base, "[1000, 2000]", "{\"from\": 1, \"to\": 100000000}"),
                      {"sweep.photons: the range has 100000000 entries; allowed: at most 1024"}});
  std::string long_list = "[1";
  for (int i = 0; i < 3000; ++i) long_list += ",1";
  check_refused(
      dir, {"long list", replace(base, "[1000, 2000]", long_list + "]"), {"sweep.photons: the list has 3001 entries"}});
  const std::string limited =
      replace(replace(base, "\"output\"", "\"memory_limit_per_rank_MiB\": 1, \"output\""), "[1000, 2000]", "[100000]");
  check_refused(
      dir, {"memory limit per rank", limited, {"each slave needs at least", "memory_limit_per_rank_MiB = 1.0 MiB"}});
}

TEST_CASE("validate accepts 1,024 physical slaves x 1,000,000 photons, whose slaves hold only what they are sent") {
  // Sized by their bounds (every photon of a frame, one hit per bounce), the slaves' receive buffers
  // alone would be 1,024 x 268 MB, far above this machine's memory; they hold their real share.
  const std::string dir = test::scratch_directory("validate_large_physical");
  std::string text = replace(physical_scenario(), "platforms/gigabit_beowulf.json", "platforms/gigabit_cluster.json");
  text = replace(replace(text, "[1, 2]", "[1024]"), "[1000, 2000]", "[1000000]");
  text = replace(text, "\"bounce_limit\": 2", "\"bounce_limit\": 5");
  test::write_file(dir + "/scenario.json", text);
  const auto r = test::run_command(test::gisim_binary() + " validate " + dir + "/scenario.json");
  INFO(r.output);
  CHECK(r.exit_code == 0);
}

TEST_CASE("a directory, FIFO or empty path where an input file is expected fails naming file and key") {
  const std::string dir = test::scratch_directory("validate_not_a_file");
  REQUIRE(mkfifo((dir + "/fifo.json").c_str(), 0600) == 0);
  const std::string base = physical_scenario();
  const std::string platform = test::source_path("platforms/gigabit_beowulf.json");
  check_refused(dir, {"platform /", replace(base, platform, "/"), {"scenario.json: platform: \"/\": is a directory"}});
  check_refused(dir, {"platform .", replace(base, platform, "."), {"scenario.json: platform", "is a directory"}});
  check_refused(dir, {"platform empty", replace(base, platform, ""), {"scenario.json: platform: empty path"}});
  check_refused(dir, {"platform FIFO", replace(base, platform, "fifo.json"), {"scenario.json: platform", "is a FIFO"}});
  check_refused(dir, {"scene folder",
                      replace(base, test::source_path("scenarios/scenes/cornell_box.json"), dir),
                      {"scenario.json: scene", "is a directory"}});
  check_refused(dir, {"device FIFO",
                      replace(base, test::source_path("platforms/devices/gtx680.json"), "fifo.json"),
                      {"scenario.json: devices.slave", "is a FIFO"}});
  test::write_file(dir + "/scenario.json", base);
  const auto r =
      test::run_command("timeout 60 " + test::gisim_binary() + " run " + dir + "/scenario.json --slave-device " + dir);
  INFO(r.output);
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("--slave-device: \"" + dir + "\": is a directory") != std::string::npos);
  // The irradiance points a scenario names, and the files `gisim query` and `render` read.
  const std::string with_points =
      replace(base, "\"output\": \"out\"", "\"outputs\": {\"irradiance_points\": \"fifo.json\"}, \"output\": \"out\"");
  check_refused(dir,
                {"irradiance points FIFO", with_points, {"scenario.json: outputs.irradiance_points", "is a FIFO"}});
  check_refused(dir, {"irradiance points folder",
                      replace(with_points, "fifo.json", "."),
                      {"scenario.json: outputs.irradiance_points", "is a directory"}});
  test::write_file(dir + "/points.csv", "x,y,z,nx,ny,nz\n0,0,0,0,1,0\n");
  for (const std::string& command :
       {"query " + dir + "/fifo.json --points " + dir + "/points.csv",
        "query " + dir + " --points " + dir + "/points.csv",
        "query " + dir + "/fifo.json --points " + dir + "/fifo.json",
        "render " + dir + "/fifo.json.hits --scene " + test::source_path("scenarios/scenes/cornell_box.json") +
            " --out " + dir + "/x.png"}) {
    if (command.find(".hits") != std::string::npos) REQUIRE(mkfifo((dir + "/fifo.json.hits").c_str(), 0600) == 0);
    const auto q = test::run_command("timeout 60 " + test::gisim_binary() + " " + command);
    INFO(command << ": " << q.output);
    CHECK(q.exit_code == 2);
    CHECK((q.output.find("is a FIFO") != std::string::npos || q.output.find("is a directory") != std::string::npos));
  }
}

TEST_CASE("a scenario name or output path too long for the file system is refused, not a filesystem error") {
  const std::string dir = test::scratch_directory("validate_long_names");
  const std::string base = physical_scenario();
  check_refused(dir, {"name of 300 characters",
                      replace(base, "\"validate_case\"", "\"" + std::string(300, 'a') + "\""),
                      {"scenario.json: name", "1 to 64 lower-case letters"}});
  check_refused(dir, {"output of 5000 characters",
                      replace(base, "\"out\"", "\"" + std::string(5000, 'o') + "\""),
                      {"scenario.json: output", "cannot be used as a folder"}});
}

TEST_CASE(
    "validate refuses a repeated sweep value, an unknown key among the accuracy points and a reference map too large") {
  const std::string dir = test::scratch_directory("validate_campaign_findings");
  const std::string base = physical_scenario();
  check_refused(dir, {"machines listed twice",
                      replace(base, "[1, 2]", "[1, 1, 2]"),
                      {"sweep.machines: 1 is listed twice (entries 1 and 2); allowed: each value once"}});
  check_refused(dir, {"photons listed twice",
                      replace(base, "[1000, 2000]", "[1000, 2000, 1000]"),
                      {"sweep.photons: 1000 is listed twice (entries 1 and 3)"}});
  const std::string grid =
      R"("points": {"corner": [0.1, 0.01, 0.1], "edge_u": [0.3, 0, 0], "edge_v": [0, 0, 0.3], "count": [2, 2], "normal": [0, 1, 0]})";
  const std::string with_map =
      replace(base, "\"output\"", "\"accuracy\": {\"reference\": {\"photons\": 1000}, " + grid + "}, \"output\"");
  check_refused(dir, {"unknown key in the grid form",
                      replace(with_map, "\"normal\": [0, 1, 0]", "\"normal\": [0, 1, 0], \"bogus_key\": 1"),
                      {"scenario.json: accuracy.points", "bogus_key"}});
  const std::string sphere = replace(
      replace(base, "scenarios/scenes/cornell_box.json", "scenarios/scenes/analytic_sphere_furnace.json"), "\"output\"",
      "\"accuracy\": {\"reference\": \"sphere_furnace\", \"points\": {\"on_sphere\": 8, "
      "\"bogus_key\": 1}}, \"output\"");
  check_refused(dir, {"unknown key in the sphere form", sphere, {"scenario.json: accuracy.points", "bogus_key"}});
  // 2^31 photons, the key's documented maximum: a map of hundreds of GiB; refused from a sample.
  check_refused(dir,
                {"reference map of 2^31 photons",
                 replace(with_map, "\"photons\": 1000}", "\"photons\": 2147483648}"),
                 {"accuracy.reference.photons: 2147483648 photons make about", "more than this machine's memory of"}});
}
