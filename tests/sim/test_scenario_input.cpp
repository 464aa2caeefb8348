// Bad scenarios and platforms: gisim exits non-zero with a message naming the file, the key path
// and what is allowed, and leaves no result folder behind.
#include <catch2/catch.hpp>

#include "sim_test_support.hpp"

#include "scene_loader.hpp"

#include <filesystem>

using namespace gisim;

namespace {

const char* kGoodScenario = R"({
  "name": "bad_input_case",
  "platform": "PLATFORM",
  "cycle": {"traffic": "worst_case", "bounce_limit": 3, "frames": 2},
  "sweep": {"machines": [1, 2], "photons": [1000]},
  "output": "out"
})";

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  REQUIRE(at != std::string::npos);
  return s.replace(at, from.size(), to);
}

struct Case {
  const char* what;
  std::string from, to;
  std::vector<std::string> expected;  // fragments the message must contain
};

}  // namespace

TEST_CASE("bad scenarios fail before anything runs, naming file, key and allowed values") {
  const std::string platform = test::source_path("platforms/vm_alpha.json");
  const std::string good = replace(kGoodScenario, "PLATFORM", platform);
  const std::vector<Case> cases = {
      {"malformed JSON", "\"sweep\":", "\"sweep\" ", {"malformed JSON"}},
      {"unknown key", "\"frames\": 2", "\"frames\": 2, \"photon_count\": 5", {"cycle.photon_count", "unknown key"}},
      {"wrong type", "\"frames\": 2", "\"frames\": \"ten\"", {"cycle.frames", "expected an integer"}},
      {"zero machines", "[1, 2]", "[0, 2]", {"sweep.machines[0]", "[1, "}},
      {"negative photons", "[1000]", "[-1000]", {"sweep.photons[0]", "[1, "}},
      {"bounce depth below 1", "\"bounce_limit\": 3", "\"bounce_limit\": 0", {"cycle.bounce_limit", "[1, 64]"}},
      {"more slaves than hosts", "[1, 2]", "[1, 9]", {"sweep.machines", "holds at most 8", "allowed [1, 8]"}},
      {"missing platform file", platform, "/nonexistent/platform.json", {"/nonexistent/platform.json", "cannot open"}},
      {"unknown traffic mode", "\"worst_case\"", "\"best_case\"", {"cycle.traffic", "\"worst_case\""}},
      {"missing key", "\"bounce_limit\": 3, ", "", {"cycle.bounce_limit", "required key is missing"}},
  };
  const std::string dir = test::scratch_directory("bad_scenarios");
  for (const auto& c : cases) {
    INFO(c.what);
    const std::string file = dir + "/scenario.json";
    test::write_file(file, replace(good, c.from, c.to));
    for (const char* verb : {"validate", "run"}) {
      const auto r = test::run_command(test::gisim_binary() + " " + verb + " " + file);
      INFO(verb << ": " << r.output);
      CHECK(r.exit_code != 0);
      CHECK((r.output.find(file) != std::string::npos || r.output.find("/nonexistent/") != std::string::npos));
      for (const auto& fragment : c.expected) CHECK(r.output.find(fragment) != std::string::npos);
      CHECK_FALSE(std::filesystem::exists(dir + "/out"));
      CHECK_FALSE(std::filesystem::exists(dir + "/out.partial"));
    }
  }
  SECTION("the unchanged scenario is valid, so each case above fails for its own reason") {
    test::write_file(dir + "/scenario.json", good);
    const auto r = test::run_command(test::gisim_binary() + " validate " + dir + "/scenario.json");
    INFO(r.output);
    CHECK(r.exit_code == 0);
  }
}

TEST_CASE("bad platform models are rejected with the parameter and its range") {
  const std::string dir = test::scratch_directory("bad_platforms");
  const std::string platform = test::read_file(test::source_path("platforms/vm_alpha.json"));
  const std::vector<Case> cases = {
      {"bandwidth out of range",
       "\"value\": 1.0e8",
       "\"value\": -5",
       {"parameters.bridge_bandwidth.value", "allowed [1000, 1e+12]"}},
      {"wrong unit", "\"unit\": \"B/s\"", "\"unit\": \"MB/s\"", {"parameters.bridge_bandwidth.unit", "\"B/s\""}},
      {"unknown kind", "\"vm_host\"", "\"mainframe\"", {"kind", "\"vm_host\", \"switched_cluster\""}},
  };
  for (const auto& c : cases) {
    INFO(c.what);
    test::write_file(dir + "/platform.json", replace(platform, c.from, c.to));
    test::write_file(dir + "/scenario.json", replace(kGoodScenario, "PLATFORM", dir + "/platform.json"));
    const auto r = test::run_command(test::gisim_binary() + " validate " + dir + "/scenario.json");
    INFO(r.output);
    CHECK(r.exit_code != 0);
    CHECK(r.output.find(dir + "/platform.json") != std::string::npos);
    for (const auto& fragment : c.expected) CHECK(r.output.find(fragment) != std::string::npos);
  }
}

// Issue 14's data loss: "output": "", "." or ".." and --output . once passed validation and the run
// then deleted the scenario's folder, its parent or the current folder.
TEST_CASE("an output folder that gisim did not make is refused and nothing is deleted") {
  namespace fs = std::filesystem;
  const std::string root = test::scratch_directory("output_safety");
  const std::string dir = root + "/scenarios";
  fs::create_directories(dir);
  const std::string platform = dir + "/platform.json";
  fs::copy_file(test::source_path("platforms/vm_alpha.json"), platform);
  const std::string keep = root + "/keep.txt";  // a user file beside the scenario's folder
  test::write_file(keep, "the user's own file\n");
  const std::string users_folder = root + "/users_folder";
  fs::create_directories(users_folder);
  test::write_file(users_folder + "/notes.txt", "not a gisim result\n");
  const std::string scenario = dir + "/scenario.json";
  const std::string good = replace(kGoodScenario, "PLATFORM", "platform.json");
  const std::string cd = "cd " + dir + " && ";
  struct OutputCase {
    const char* what;
    std::string output_value;  // the scenario's "output", or empty to keep "out"
    std::string cli;           // extra arguments for run
    std::string expected;
  };
  const std::vector<OutputCase> cases = {
      {"empty output", "\"\"", "", "names no folder of its own"},
      {"output .", "\".\"", "", "names no folder of its own"},
      {"output ..", "\"..\"", "", "names no folder of its own"},
      {"output /", "\"/\"", "", "names no folder of its own"},
      {"output holding the scenario", "\"../scenarios\"", "", "an input of this command"},
      {"output above the scenario", "\"../\"", "", "names no folder of its own"},
      {"output a user's folder", "\"../users_folder\"", "", "holds no .gisim-result marker"},
      {"output the platform file", "\"platform.json\"", "", "an input of this command"},
      {"--output .", "", "--output .", "names no folder of its own"},
      {"--output ..", "", "--output ..", "names no folder of its own"},
      {"--output the current folder by name", "", "--output ../scenarios", "is the current folder or one above it"},
      {"--output a user's folder", "", "--output ../users_folder", "holds no .gisim-result marker"},
  };
  for (const auto& c : cases) {
    INFO(c.what);
    std::string text = good;
    if (!c.output_value.empty()) text = replace(text, "\"out\"", c.output_value);
    test::write_file(scenario, text);
    for (const char* verb : {"validate", "run"}) {
      const std::string args = std::string(verb) == "run" ? " " + c.cli : "";
      if (std::string(verb) == "validate" && !c.cli.empty()) continue;  // validate has no --output
      // Scenario outputs are tried from the folder above; --output from the scenario's own folder.
      const std::string where = c.cli.empty() ? "cd " + root + " && " : cd;
      const std::string file = c.cli.empty() ? "scenarios/scenario.json" : "scenario.json";
      const auto r = test::run_command(where + test::gisim_binary() + " " + verb + " " + file + args);
      INFO(verb << args << ": " << r.output);
      CHECK(r.exit_code == 2);
      CHECK(r.output.find(c.expected) != std::string::npos);
      CHECK(fs::exists(scenario));
      CHECK(fs::exists(platform));
      CHECK(fs::exists(keep));
      CHECK(fs::exists(users_folder + "/notes.txt"));
    }
  }
  SECTION("a previous gisim result is replaced only by a complete new one") {
    test::write_file(scenario, good);
    auto r = test::run_command(cd + test::gisim_binary() + " run scenario.json");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK(fs::exists(dir + "/out/.gisim-result"));
    CHECK(fs::exists(dir + "/out/cells.csv"));
    CHECK_FALSE(fs::exists(dir + "/out.partial"));
    CHECK_FALSE(fs::exists(dir + "/out.work"));
    CHECK_FALSE(fs::exists(dir + "/out.previous"));
    r = test::run_command(cd + test::gisim_binary() + " run scenario.json");
    INFO(r.output);
    CHECK(r.exit_code == 0);
    CHECK(fs::exists(dir + "/out/cells.csv"));
    CHECK_FALSE(fs::exists(dir + "/out.previous"));
  }
}

// Issue 13: an unknown key's error lists the keys allowed in that object, not the ones already read:
// each place names an optional key absent from (or taken out of) the file, which the list must hold.
// Every JSON input gisim reads: scenario (test_docs), platform, device model and scene.
TEST_CASE("every loader's unknown-key error lists the keys allowed in that object") {
  struct Place {
    const char* file;      // under the source tree
    const char* pointer;   // the object that gets the unknown key
    const char* optional;  // a key allowed there that the file does not give (erased when it does)
  };
  const std::string dir = test::scratch_directory("unknown_keys");
  const std::vector<Place> places = {
      {"platforms/vm_alpha.json", "", "message_size_factors"},
      {"platforms/gigabit_cluster.json", "/nodes", "origin"},
      {"platforms/devices/gtx680.json", "", "description"},
      {"scenarios/scenes/cornell_box.json", "/shapes/0", "transform"},
      {"scenarios/scenes/cornell_box.json", "/camera", "width"},
      {"scenarios/scenes/cornell_box.json", "/camera", "up"},
  };
  for (const Place& p : places) {
    INFO(p.file << " at \"" << p.pointer << "\"");
    nlohmann::json j = nlohmann::json::parse(test::read_file(test::source_path(p.file)));
    nlohmann::json& object = j[nlohmann::json::json_pointer(p.pointer)];
    object.erase(p.optional);
    object["zz_not_a_key"] = 1;
    const std::string file = dir + "/" + std::filesystem::path(p.file).filename().string();
    test::write_file(file, j.dump());
    std::string message;
    try {
      const std::string f = p.file;
      if (f.find("devices/") != std::string::npos) kernels::load_device_model(file);
      else if (f.find("platforms/") != std::string::npos) load_platform_model(file);
      else load_scene(file);
    } catch (const InputError& e) {
      message = e.what();
    }
    INFO(message);
    CHECK(message.rfind(file + ": ", 0) == 0);
    const auto at = message.find("zz_not_a_key: unknown key; allowed keys here: ");
    REQUIRE(at != std::string::npos);
    CHECK(message.find(p.optional, at) != std::string::npos);
  }
}

TEST_CASE("validate and run warn when the compact wire format cannot resolve a light's beam") {
  const std::string dir = test::scratch_directory("narrow_light");
  const auto scene = [&](const char* half_angle_deg) {
    test::write_file(dir + "/spot.json", std::string(R"({
    "materials": [{"name": "grey", "type": "diffuse", "albedo": [0.5, 0.5, 0.5]}],
    "shapes": [{"type": "quad", "material": "grey", "corner": [-2, 0, -2], "edge_u": [0, 0, 4], "edge_v": [4, 0, 0]}],
    "lights": [{"type": "point", "position": [0, 2, 0], "power": [1, 1, 1]},
               {"type": "spot", "position": [0, 1, 0], "direction": [0, -1, 0], "half_angle_deg": )") +
                                             half_angle_deg + R"(, "power": [1, 1, 1]}],
    "camera": {"position": [0, 1, -3], "look_at": [0, 0, 0], "vertical_fov_deg": 60}})");
  };
  const auto scenario = [&](const char* wire) {
    test::write_file(dir + "/scenario.json",
                     std::string(R"({"name": "narrow_light", "platform": ")") +
                         test::source_path("platforms/vm_alpha_calibrated.json") +
                         R"(", "scene": "spot.json", "devices": {"master": ")" +
                         test::source_path("platforms/devices/cpu_core.json") + R"(", "slave": ")" +
                         test::source_path("platforms/devices/gtx680.json") +
                         R"("}, "cycle": {"traffic": "physical", "bounce_limit": 1, "frames": 1, "wire_format": ")" +
                         wire + R"("}, "sweep": {"machines": [1], "photons": [1000]}, "output": "out"})");
  };
  const std::string validate = test::gisim_binary() + " validate " + dir + "/scenario.json";
  scene("0.5");
  scenario("compact");
  auto r = test::run_command(validate);
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(r.output.find("warning: ") != std::string::npos);
  CHECK(r.output.find("lights[1] is a spot light of half-angle 0.5 degrees") != std::string::npos);
  CHECK(r.output.find("up to 1.58 degrees off") != std::string::npos);
  CHECK(r.output.find("cm per metre of flight") != std::string::npos);
  CHECK(r.output.find("lights[0]") == std::string::npos);  // a point light is as wide as can be
  // run: the same warning among the run's warnings, printed and in the summary
  r = test::run_command("cd " + dir + " && " + test::gisim_binary() + " run scenario.json");
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(r.output.find("warning: " + dir) != std::string::npos);
  CHECK(r.output.find("lights[1] is a spot light of half-angle 0.5 degrees") != std::string::npos);
  const std::string summary = test::read_file(dir + "/out/summary.json");
  CHECK(summary.find("lights[1] is a spot light of half-angle 0.5 degrees") != std::string::npos);
  // No warning with the float format, or for a cone wider than the bound.
  scenario("float");
  r = test::run_command(validate);
  CHECK(r.exit_code == 0);
  CHECK(r.output.find("warning: ") == std::string::npos);
  scene("5");
  scenario("compact");
  r = test::run_command(validate);
  CHECK(r.exit_code == 0);
  CHECK(r.output.find("warning: ") == std::string::npos);
}
