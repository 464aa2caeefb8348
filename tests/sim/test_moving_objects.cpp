// Moving objects (issue 10 item 5): an animated sphere is reallocated between slaves exactly when
// its bounds cross a k-d leaf boundary (in replicated: a partition boundary, to every replica), with
// the bytes charged and recorded; every slave count gives the photon map of one slave hit for hit at
// the moved positions, in replicated also while boundaries move and after a slave stops; bad motion
// keys are refused.
#include <catch2/catch.hpp>

#include "common/photon_map_file.hpp"
#include "design_run.hpp"
#include "frontend/launch/launcher.hpp"
#include "scene_loader.hpp"
#include "sim_test_support.hpp"

#include "geometry.hpp"
#include "kdtree.hpp"
#include "scene_motion.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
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
  const Scenario s = test::physical_scenario(name, scene,
                                             master ? R"(, "distribution": "master", "variant": ")" + design + "\""
                                                    : R"(, "distribution": ")" + design + "\"");
  return test::run_cells(name, s, cells, backend);
}

// The moving scene with the glass sphere's velocity replaced, written into a scratch folder; the
// path returned is relative to scenarios/, as run_scene wants.
std::string scene_with_velocity(const std::string& name, const std::string& velocity) {
  nlohmann::json doc =
      nlohmann::json::parse(test::read_file(test::source_path(std::string("scenarios/") + kMovingScene)));
  for (auto& shape : doc["shapes"])
    if (shape.contains("motion")) shape["motion"]["velocity"] = nlohmann::json::parse(velocity);
  const std::string file = test::scratch_directory(name) + "/scene.json";
  test::write_file(file, doc.dump(1));
  return std::filesystem::relative(file, test::source_path("scenarios")).string();
}

// replicated on `scene` over `frames` frames with `replication` (the scenario itself holds one replica so
// that it validates with its one-slave sweep; the cells replace that sweep).
MotionRun run_replicated(const std::string& name, const std::string& scene, const std::vector<Cell>& cells, int frames,
                         const ReplicationParameters& replication, Backend backend = Backend::Smpi) {
  Scenario s =
      test::physical_scenario(name, scene, R"(, "distribution": "replicated", "replication": {"replicas": 1})");
  s.cycle.frames = frames;
  s.physical.replication = replication;
  return test::run_cells(name, s, cells, backend);
}

ReplicationParameters replication(int replicas, int leaves_per_partition, int rebalance_every) {
  ReplicationParameters p;
  p.replicas = replicas;
  p.leaves_per_partition = leaves_per_partition;
  p.rebalance_every = rebalance_every;
  return p;
}

// One master slave's map of `scene`'s last frame of `frames`, sorted: the reference every design meets.
std::vector<Hit> one_slave_map(const std::string& name, const std::string& scene, int frames, std::int64_t photons) {
  Scenario s = test::physical_scenario(name, scene, R"(, "distribution": "master", "variant": "blocking")");
  s.cycle.frames = frames;
  return test::sorted_photon_map(test::run_cells(name, s, {{1, photons}}).maps + "/cell0.hits");
}

// The test's own account of the frames at which the moving sphere's bounds overlap another set of
// k-d leaves than the frame before (frame 0: than the partition's assignment), over a tree of
// `leaves` leaves built as replicated builds it.
std::vector<bool> leaf_set_changes(const std::string& scene_file, std::uint32_t leaves, int frames) {
  const Scene scene = load_scene(scene_file);
  const std::vector<SphereMotion> motions = load_sphere_motions(scene_file);
  REQUIRE(motions.size() == 1);
  const Partition tree = build_partition(scene, leaves);
  const std::uint32_t id = std::uint32_t(scene.triangles.size()) + motions[0].sphere;
  std::vector<std::uint32_t> before;
  for (std::uint32_t l = 0; l < leaves; ++l) {
    const auto prims = tree.primitives_of_leaf(l);
    if (std::find(prims.begin(), prims.end(), id) != prims.end()) before.push_back(l);
  }
  std::vector<bool> changes;
  for (int f = 0; f < frames; ++f) {
    const AABB b = bounds_of(sphere_at_frame(scene.spheres[motions[0].sphere], motions[0].velocity, f));
    std::vector<std::uint32_t> now;
    for (std::uint32_t l = 0; l < leaves; ++l) {
      const AABB& box = tree.leaves[l].box;
      if (b.lo.x <= box.hi.x && b.hi.x >= box.lo.x && b.lo.y <= box.hi.y && b.hi.y >= box.lo.y && b.lo.z <= box.hi.z &&
          b.hi.z >= box.lo.z)
        now.push_back(l);
    }
    changes.push_back(now != before);
    before = now;
  }
  return changes;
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

TEST_CASE(
    "an animated scene gives the photon map of one slave hit for hit, with master_blocking, master_async, peer_to_peer "
    "and image_space") {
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

// Slow (MPICH ranks busy-poll on a small machine): the fast suite checks MPICH against SMPI with
// image_space and peer_to_peer (test_designs.cpp); CI runs this one too.
TEST_CASE("an animated scene under MPICH gives the same photon map and reallocations as under SMPI", "[slow]") {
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
                   test::source_path("scenarios/scenes/cornell_box.json").size(),
                   test::source_path("scenarios/" + bad_scene));
  test::write_file(s.file, scenario);
  const auto r = test::run_command(test::gisim_binary() + " validate " + s.file);
  INFO(r.output);
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("motion.velocity") != std::string::npos);
}

TEST_CASE(
    "replicated sends a moving sphere to every replica of a partition exactly when it crosses a partition boundary") {
  // One leaf per partition, boundaries fixed: a partition boundary is a leaf boundary. The same two
  // partitions held once (2 slaves) and twice (4 slaves), and four partitions twice (8 slaves).
  const std::string scene = scene_with_velocity("motion_replicated_cross_scene", "[0, 60, 0]");
  const int frames = 5;
  const MotionRun once = run_replicated("motion_replicated_once", scene, {{2, 500}}, frames, replication(1, 1, 0));
  const MotionRun twice =
      run_replicated("motion_replicated_twice", scene, {{4, 500}, {8, 500}}, frames, replication(2, 1, 0));
  REQUIRE(once.frames.size() == std::size_t(frames));
  REQUIRE(twice.frames.size() == 2 * std::size_t(frames));
  check_conserved(once.frames);
  check_conserved(twice.frames);
  const std::string file = test::source_path("scenarios/" + scene);
  const std::vector<bool> two = leaf_set_changes(file, 2, frames), four = leaf_set_changes(file, 4, frames);
  int crossing = 0, staying = 0;
  for (int f = 0; f < frames; ++f) {
    INFO("frame " << f << ": crosses at 2 partitions " << two[std::size_t(f)] << ", at 4 " << four[std::size_t(f)]);
    const FrameRecord &a = once.frames[std::size_t(f)], &b = twice.frames[std::size_t(f)],
                      &c = twice.frames[std::size_t(frames + f)];
    CHECK((a.reallocation_bytes > 0) == two[std::size_t(f)]);
    CHECK((c.reallocation_bytes > 0) == four[std::size_t(f)]);
    CHECK((c.spheres_reallocated > 0) == four[std::size_t(f)]);
    CHECK(b.reallocation_bytes == 2 * a.reallocation_bytes);  // the same change, to each of the two replicas
    CHECK(b.spheres_reallocated == a.spheres_reallocated);
    (two[std::size_t(f)] ? crossing : staying) += 1;
    (four[std::size_t(f)] ? crossing : staying) += 1;
  }
  CHECK(crossing > 0);  // the scene tests both cases
  CHECK(staying > 0);
}

TEST_CASE(
    "replicated on an animated scene gives one slave's photon map hit for hit at every frame while boundaries move") {
  bool moved = false, reallocated = false;
  for (int frames = 1; frames <= 3; ++frames) {
    INFO("last frame " << frames - 1);
    const auto expected = one_slave_map("motion_replicated_ref" + std::to_string(frames), kMovingScene, frames, 3000);
    REQUIRE(expected.size() > 1000);
    // Four leaves per partition, re-chosen every frame.
    const MotionRun run = run_replicated("motion_replicated_maps" + std::to_string(frames), kMovingScene,
                                         {{4, 3000}, {8, 3000}}, frames, replication(2, 4, 1));
    check_conserved(run.frames);
    for (int cell = 0; cell < 2; ++cell) {
      INFO("cell " << cell);
      CHECK(test::same_hits(expected, test::sorted_photon_map(run.maps + "/cell" + std::to_string(cell) + ".hits")));
    }
    for (const auto& f : run.frames) {
      moved = moved || f.partition_bytes_moved > 0;
      reallocated = reallocated || f.reallocation_bytes > 0;
    }
  }
  CHECK(moved);  // boundaries did move with the sphere in the scene
  CHECK(reallocated);
}

TEST_CASE("a stopped replicated slave loses no photon and no moving sphere") {
  const int frames = 4;
  const auto expected = one_slave_map("motion_stop_ref", kMovingScene, frames, 3000);
  // 4 slaves, 2 partitions of 4 leaves: slaves 1 and 2 are in different partitions, so one of the
  // two runs stops a holder of the moving sphere.
  const std::vector<bool> changes =
      leaf_set_changes(test::source_path(std::string("scenarios/") + kMovingScene), 8, frames);
  CHECK((changes[2] || changes[3]));  // the sphere still crosses leaves after the stop
  for (int stopped = 1; stopped <= 2; ++stopped) {
    INFO("slave " << stopped << " stops at frame 1");
    ReplicationParameters p = replication(2, 4, 0);
    p.stop_slave = stopped;
    p.stop_at_frame = 1;
    const MotionRun run = run_replicated("motion_stop" + std::to_string(stopped), kMovingScene, {{4, 3000}}, frames, p);
    REQUIRE(run.frames.size() == std::size_t(frames));
    check_conserved(run.frames);
    CHECK(run.frames[1].photons_resent > 0);
    for (int f = 0; f < frames; ++f) {
      INFO("frame " << f);
      CHECK((run.frames[std::size_t(f)].reallocation_bytes > 0) == changes[std::size_t(f)]);  // to the live holders
    }
    CHECK(test::same_hits(expected, test::sorted_photon_map(run.maps + "/cell0.hits")));  // the last frame's
  }
}

// Slow (MPICH ranks busy-poll on a small machine): the fast suite checks MPICH against SMPI with
// image_space and peer_to_peer (test_designs.cpp); CI runs this one too.
TEST_CASE("replicated on an animated scene under MPICH gives the same photon map and reallocations as under SMPI",
          "[slow]") {
  const MotionRun smpi = run_replicated("motion_smpi_replicated", kMovingScene, {{4, 2000}}, 2, replication(2, 4, 1));
  const MotionRun mpich =
      run_replicated("motion_mpich_replicated", kMovingScene, {{4, 2000}}, 2, replication(2, 4, 1), Backend::Mpich);
  REQUIRE(mpich.frames.size() == 2);
  CHECK(mpich.frames[1].clock == "wall");
  check_conserved(mpich.frames);
  CHECK(smpi.frames[1].reallocation_bytes > 0);
  CHECK(mpich.frames[1].reallocation_bytes == smpi.frames[1].reallocation_bytes);
  CHECK(test::same_hits(read_photon_map(smpi.maps + "/cell0.hits"), read_photon_map(mpich.maps + "/cell0.hits")));
}
