// Moving objects (issue 10 item 5): an animated sphere is reallocated between slaves exactly when
// its bounds cross a k-d leaf boundary, with the bytes charged and recorded; every slave count gives
// the photon map of one slave hit for hit at the moved positions; bad motion keys are refused.
#include <catch2/catch.hpp>

#include "design_run.hpp"
#include "launcher.hpp"
#include "photon_map_file.hpp"
#include "scene_loader.hpp"
#include "sim_test_support.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

using namespace gisim;

namespace {

const char* kMovingScene = "scenes/cornell_moving_sphere.json";

using MotionRun = test::DesignRun;  // maps: the last frame's

// `scene` is relative to scenarios/; two frames (0: as loaded, 1: moved once).
// `design`: "blocking" or "async" (the master's variants) or another cycle.distribution.
MotionRun run_scene(const std::string& name, const std::string& scene, const std::string& design,
                    const std::vector<Cell>& cells, Backend backend = Backend::Smpi) {
  const bool master = design == "blocking" || design == "async";
  const Scenario s = test::physical_scenario(
      name, scene, master ? R"(, "distribution": "master", "variant": ")" + design + "\"" : R"(, "distribution": ")" + design + "\"");
  return test::run_cells(name, s, cells, backend);
}

// The moving scene with the glass sphere's velocity replaced, written into a scratch folder; the
// path returned is relative to scenarios/, as run_scene wants.
std::string scene_with_velocity(const std::string& name, const std::string& velocity) {
  nlohmann::json doc = nlohmann::json::parse(test::read_file(test::source_path(std::string("scenarios/") + kMovingScene)));
  for (auto& shape : doc["shapes"])
    if (shape.contains("motion")) shape["motion"]["velocity"] = nlohmann::json::parse(velocity);
  const std::string file = test::scratch_directory(name) + "/scene.json";
  test::write_file(file, doc.dump(1));
  return std::filesystem::relative(file, test::source_path("scenarios")).string();
}

void check_conserved(const std::vector<FrameRecord>& frames) {
  for (const auto& f : frames) {
    INFO("cell " << f.cell << " frame " << f.frame);
    CHECK(f.budget.emitted == std::uint64_t(f.photons));
    CHECK(f.budget.terminated() == f.budget.emitted);
    CHECK(f.budget.hits_stored == f.hits_returned);
  }
}

}  // namespace

TEST_CASE("a moving sphere is reallocated with charged bytes exactly when it crosses a leaf boundary") {
  const MotionRun crossing = run_scene("motion_cross", kMovingScene, "blocking", {{1, 1000}, {8, 1000}});
  REQUIRE(crossing.frames.size() == 4);
  check_conserved(crossing.frames);
  CHECK(crossing.frames[0].reallocation_bytes == 0);  // one slave: its leaf is the whole scene
  CHECK(crossing.frames[1].reallocation_bytes == 0);
  CHECK(crossing.frames[2].reallocation_bytes == 0);  // frame 0: the spheres are where the partition put them
  CHECK(crossing.frames[3].reallocation_bytes > 0);   // 80 mm up, across a leaf boundary at eight slaves
  CHECK(crossing.frames[3].spheres_reallocated > 0);
  CHECK(to_json(crossing.frames[3]).contains("reallocation_bytes"));
  CHECK_FALSE(to_json(crossing.frames[2]).contains("reallocation_bytes"));  // written only when non-zero

  // A hundredth of a millimetre stays inside its leaves: nothing is sent.
  const MotionRun within =
      run_scene("motion_within", scene_with_velocity("motion_within_scene", "[-0.01, 0, 0]"), "blocking", {{8, 1000}});
  REQUIRE(within.frames.size() == 2);
  check_conserved(within.frames);
  CHECK(within.frames[1].reallocation_bytes == 0);
  CHECK(within.frames[1].spheres_reallocated == 0);
}

TEST_CASE("an animated scene gives the photon map of one slave hit for hit, with master_blocking, master_async, peer_to_peer and image_space") {
  const MotionRun reference = run_scene("motion_ref", kMovingScene, "blocking", {{1, 3000}});
  const auto expected = test::sorted_photon_map(reference.maps + "/cell0.hits");
  REQUIRE(expected.size() > 1000);
  // The map is frame 1's, with the sphere moved: it differs from the static scene's.
  const MotionRun still = run_scene("motion_still", "scenes/cornell_mirror_glass.json", "blocking", {{1, 3000}});
  CHECK_FALSE(test::same_hits(expected, test::sorted_photon_map(still.maps + "/cell0.hits")));
  for (const char* variant : {"blocking", "async", "peer_to_peer", "image_space"}) {
    INFO("design " << variant);
    const MotionRun run = run_scene(std::string("motion_") + variant, kMovingScene, variant, {{3, 3000}, {8, 3000}});
    check_conserved(run.frames);
    // image_space: every slave holds the whole scene and moves the spheres itself.
    if (std::string(variant) == "image_space") CHECK(run.frames[3].reallocation_bytes == 0);
    else CHECK(run.frames[3].reallocation_bytes > 0);
    for (int cell = 0; cell < 2; ++cell) {
      INFO("cell " << cell);
      CHECK(test::same_hits(expected, test::sorted_photon_map(run.maps + "/cell" + std::to_string(cell) + ".hits")));
    }
  }
}

TEST_CASE("an animated scene under MPICH gives the same photon map and reallocations as under SMPI") {
  for (const char* design : {"blocking", "peer_to_peer"}) {
    INFO(design);
    const MotionRun smpi = run_scene(std::string("motion_smpi_") + design, kMovingScene, design, {{3, 2000}});
    const MotionRun mpich =
        run_scene(std::string("motion_mpich_") + design, kMovingScene, design, {{3, 2000}}, Backend::Mpich);
    REQUIRE(mpich.frames.size() == 2);
    CHECK(mpich.frames[1].clock == "wall");
    check_conserved(mpich.frames);
    CHECK(mpich.frames[1].reallocation_bytes == smpi.frames[1].reallocation_bytes);
    CHECK(test::same_hits(read_photon_map(smpi.maps + "/cell0.hits"), read_photon_map(mpich.maps + "/cell0.hits")));
  }
}

TEST_CASE("bad motion keys fail naming the key path and the allowed range, in validate too") {
  const std::string base = test::read_file(test::source_path(std::string("scenarios/") + kMovingScene));
  const std::pair<std::string, std::string> cases[] = {
      {R"("motion": {"velocity": [0, 80, 0]})", R"("motion": {"velocity": [2e12, 0, 0]})"},
      {R"("motion": {"velocity": [0, 80, 0]})", R"("motion": {"velocity": [1, 2]})"},
      {R"("motion": {"velocity": [0, 80, 0]})", R"("motion": {"velocity": [1, 2, 3], "spin": 1})"},
  };
  for (const auto& c : cases) {
    std::string text = base;
    text.replace(text.find(c.first), c.first.size(), c.second);
    INFO(c.second);
    CHECK_THROWS_WITH(scene_from_json(nlohmann::json::parse(text), "scene.json"), Catch::Contains("shapes[6].motion"));
  }
  // Only spheres move.
  std::string on_box = base;
  on_box.replace(on_box.find(R"("type": "mesh")"), 14, R"("type": "mesh", "motion": {"velocity": [1, 0, 0]})");
  CHECK_THROWS_WITH(scene_from_json(nlohmann::json::parse(on_box), "scene.json"),
                    Catch::Contains("motion") && Catch::Contains("only \"sphere\" shapes move"));

  // validate refuses what run would: exit status 2, naming the key.
  const std::string bad_scene = scene_with_velocity("motion_bad_scene", "[0, 0, 1e13]");
  const Scenario s = test::physical_scenario("motion_bad", "scenes/cornell_box.json");
  std::string scenario = test::read_file(s.file);
  scenario.replace(scenario.find(test::source_path("scenarios/scenes/cornell_box.json")),
                   test::source_path("scenarios/scenes/cornell_box.json").size(), test::source_path("scenarios/" + bad_scene));
  test::write_file(s.file, scenario);
  const auto r = test::run_command(test::gisim_binary() + " validate " + s.file);
  INFO(r.output);
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("motion.velocity") != std::string::npos);

  // replicated does not move spheres: refused, not run static.
  CHECK_THROWS_WITH(test::physical_scenario("motion_refused_replicated", kMovingScene, R"(, "distribution": "replicated")"),
                    Catch::Contains("moving spheres") && Catch::Contains("peer_to_peer"));
}
