// The physical frame cycle: the real photon core inside SMPI ranks.
#include <catch2/catch.hpp>

#include "common/photon_map_file.hpp"
#include "emission.hpp"
#include "frontend/input/scenario.hpp"
#include "frontend/launch/launcher.hpp"
#include "scene_loader.hpp"
#include "sim_test_support.hpp"
#include "wire_format.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>

using namespace gisim;
using test::physical_scenario;
using test::same_hits;

namespace {

std::vector<FrameRecord> run(RunPlan plan, const std::string& name, Backend backend = Backend::Smpi,
                             const PlatformModel* platform = nullptr, const Scenario* scenario = nullptr) {
  return launch_cycle(plan, platform ? *platform : scenario->platform, test::scratch_directory(name + "_run"), backend)
      .frames;
}

}  // namespace

TEST_CASE("same seed: the photon map of 1 slave equals that of 2, 3 and 8 slaves, hit for hit") {
  for (const char* scene : {"scenes/cornell_mirror_glass.json", "scenes/specular_spheres_room.json"}) {
    INFO(scene);
    const Scenario s = physical_scenario("map_equal", scene);
    RunPlan plan = s.run_plan();
    plan.cells = {{1, 3000}, {2, 3000}, {3, 3000}, {8, 3000}};
    plan.physical.photon_map_directory = test::scratch_directory("map_equal_maps");
    const auto frames = run(plan, "map_equal", Backend::Smpi, nullptr, &s);
    REQUIRE(frames.size() == 8);
    const auto reference = read_photon_map(plan.physical.photon_map_directory + "/cell0.hits");
    REQUIRE(reference.size() > 1000);
    for (int cell = 1; cell < 4; ++cell) {
      INFO("cell " << cell << " (" << plan.cells[std::size_t(cell)].machines << " slaves)");
      const auto other = read_photon_map(plan.physical.photon_map_directory + "/cell" + std::to_string(cell) + ".hits");
      CHECK(same_hits(reference, other));
    }
    // More slaves, more hand-offs: the partitioning really happened.
    CHECK(frames[6].rounds > frames[0].rounds);
  }
}

TEST_CASE("every emitted photon reaches exactly one terminal state, and a lossy slave is caught") {
  const Scenario s = physical_scenario("conservation", "scenes/cornell_box.json");
  RunPlan plan = s.run_plan();
  plan.cells = {{1, 2000}, {4, 2000}};
  for (const auto& f : run(plan, "conservation", Backend::Smpi, nullptr, &s)) {
    CHECK(f.budget.emitted == 2000);
    CHECK(f.budget.terminated() == f.budget.emitted);
    CHECK(f.budget.escaped > 0);  // the Cornell box is open towards the camera
    CHECK(f.budget.hits_stored == f.hits_returned);
  }
  // The same cells with a slave that silently loses every 7th photon it hands back: the master's
  // check ends the run (its message, "frame 0 lost photons: ...", goes to stderr).
  plan.physical.test_drop_every = 7;
  CHECK_THROWS_WITH(run(plan, "lossy", Backend::Smpi, nullptr, &s), Catch::Contains("frame-cycle program failed"));
}

TEST_CASE("a perfectly absorbing scene needs one round, and the specular room reaches the bounce limit") {
  const std::string dir = test::scratch_directory("absorbing_scene");
  test::write_file(dir + "/black_box.json", R"({
    "materials": [{"name": "black", "type": "diffuse", "albedo": [0, 0, 0]}],
    "shapes": [{"type": "box", "material": "black", "min": [-1, -1, -1], "max": [1, 1, 1]}],
    "lights": [{"type": "point", "position": [0.1, 0.2, 0.3], "power": [1, 1, 1]}],
    "camera": {"position": [0, 0, -0.9], "look_at": [0, 0, 0], "vertical_fov_deg": 60}})");
  Scenario s = physical_scenario("absorbing", "scenes/cornell_box.json");
  RunPlan plan = s.run_plan();
  plan.physical.scene_file = dir + "/black_box.json";
  plan.cells = {{1, 2000}};
  for (const auto& f : run(plan, "absorbing", Backend::Smpi, nullptr, &s)) {
    CHECK(f.rounds == 1);
    CHECK(f.budget.absorbed == 2000);  // every photon stores one hit and is absorbed there
    CHECK(f.budget.hits_stored == 2000);
    CHECK(f.budget.cut_at_limit == 0);
  }
  const Scenario room = physical_scenario("specular", "scenes/specular_spheres_room.json");
  RunPlan room_plan = room.run_plan();
  room_plan.cells = {{4, 3000}};
  room_plan.physical.photon_map_directory = test::scratch_directory("specular_maps");
  for (const auto& f : run(room_plan, "specular", Backend::Smpi, nullptr, &room)) CHECK(f.budget.cut_at_limit > 0);
  const auto hits = read_photon_map(room_plan.physical.photon_map_directory + "/cell0.hits");
  std::uint16_t deepest = 0;
  for (const auto& h : hits) deepest = std::max(deepest, h.bounce);
  CHECK(deepest == room_plan.cycle.bounce_limit);
}

TEST_CASE("a slave holds the photons it was sent and the master the hits it got, not the bounds") {
  // The bounds a receive must offer: a slave may be sent every photon of a frame, a batch may store
  // one hit per bounce of every photon. Held memory follows what arrived instead: 8 slaves together
  // hold less than 1 slave holds for the same photons plus 6 frames' worth of photon buffers (buffers
  // sized by the bound would add 7 to the 1 slave's), and the master far less than the hit bound at
  // bounce limit 32.
  const Scenario s = physical_scenario("held_memory", "scenes/cornell_box.json");
  RunPlan plan = s.run_plan();
  plan.cycle.bounce_limit = 32;
  plan.cycle.frames = 1;
  const std::int64_t photons = 20000;
  plan.cells = {{1, photons}, {8, photons}};
  const auto frames = run(plan, "held_memory", Backend::Smpi, nullptr, &s);
  REQUIRE(frames.size() == 2);
  const auto& one = frames[0].rank_memory_bytes;
  const auto& eight = frames[1].rank_memory_bytes;
  REQUIRE(one.size() == 2);
  REQUIRE(eight.size() == 9);
  double eight_slaves = 0;
  for (std::size_t r = 1; r < eight.size(); ++r) eight_slaves += double(eight[r]);
  const double frame_photons_bytes = double(photons) * double(photon_bytes(WireFormat::Float));
  INFO("1 slave holds " << one[1] << " B, 8 slaves " << eight_slaves << " B together; a frame's photons "
                        << frame_photons_bytes << " B");
  CHECK(eight_slaves < double(one[1]) + 6 * frame_photons_bytes);
  const double hit_bound_bytes = double(photons) * 32.0 * double(hit_bytes(WireFormat::Float));
  for (const auto& f : frames) {
    INFO(f.machines << " slaves: master " << f.rank_memory_bytes[0] << " B; bound of the hits " << hit_bound_bytes
                    << " B");
    CHECK(double(f.rank_memory_bytes[0]) < hit_bound_bytes / 2);
  }
}

TEST_CASE("more photons never take less simulated time on the same platform") {
  const Scenario s = physical_scenario("monotone", "scenes/cornell_mirror_glass.json");
  RunPlan plan = s.run_plan();
  plan.cycle.frames = 1;
  plan.cells.clear();
  for (int m : {1, 4})
    for (std::int64_t n : {500, 1000, 2000, 4000, 8000}) plan.cells.push_back({m, n});
  const auto frames = run(plan, "monotone", Backend::Smpi, nullptr, &s);
  for (std::size_t i = 1; i < frames.size(); ++i)
    if (frames[i].machines == frames[i - 1].machines) {
      INFO(frames[i].machines << " slaves, " << frames[i].photons << " photons");
      CHECK(frames[i].frame_s >= frames[i - 1].frame_s);
    }
}

namespace {

// Async against blocking on one scene, over 2 and 8 slaves and 5,000-20,000 photons.
void check_async_never_slower(const std::string& scene) {
  double blocking_total = 0, async_total = 0;
  for (const char* variant : {"blocking", "async"}) {
    // Scratch folders named by scene: ctest runs the fast and the slow case side by side.
    const std::string name = std::string("variant_") + variant + "_" + std::filesystem::path(scene).stem().string();
    const Scenario s = physical_scenario(name, scene, std::string(R"(, "variant": ")") + variant + "\"");
    RunPlan plan = s.run_plan();
    plan.cells = {{2, 5000}, {8, 5000}, {8, 20000}};
    const auto frames = run(plan, name, Backend::Smpi, nullptr, &s);
    for (const auto& f : frames) (std::string(variant) == "async" ? async_total : blocking_total) += f.frame_s;
  }
  INFO(scene);
  WARN(scene << ": blocking " << blocking_total * 1e3 << " ms, async " << async_total * 1e3
             << " ms (simulated, 6 frames); async saves " << (1 - async_total / blocking_total) * 100 << "%");
  CHECK(async_total <= blocking_total);
}

}  // namespace

TEST_CASE("the asynchronous variant is never slower than the blocking one") {
  check_async_never_slower("scenes/cornell_mirror_glass.json");
}

// The same on a second scene (1 s of wall clock): with the slow entries.
TEST_CASE("the asynchronous variant is never slower than the blocking one in the specular room", "[slow]") {
  check_async_never_slower("scenes/specular_spheres_room.json");
}

TEST_CASE("the MPICH build runs the physical mode for real and produces the same photon map as SMPI") {
  const Scenario s = physical_scenario("mpich_physical", "scenes/cornell_mirror_glass.json");
  RunPlan plan = s.run_plan();
  plan.cells = {{2, 2000}};
  plan.cycle.frames = 1;
  plan.physical.photon_map_directory = test::scratch_directory("mpich_maps_smpi");
  run(plan, "mpich_physical_smpi", Backend::Smpi, nullptr, &s);
  const auto simulated = read_photon_map(plan.physical.photon_map_directory + "/cell0.hits");
  plan.physical.photon_map_directory = test::scratch_directory("mpich_maps_real");
  const auto frames = run(plan, "mpich_physical_real", Backend::Mpich, nullptr, &s);
  REQUIRE(frames.size() == 1);
  CHECK(frames[0].clock == "wall");
  CHECK(frames[0].budget.terminated() == frames[0].budget.emitted);
  const auto real = read_photon_map(plan.physical.photon_map_directory + "/cell0.hits");
  CHECK(real.size() == simulated.size());
  CHECK(same_hits(real, simulated));
}

TEST_CASE("bad device models and memory limits fail clearly") {
  // A scenario naming a broken device model fails before anything runs, naming that file and key
  // (kernels' own tests cover each kind of bad device file).
  const std::string dir = test::scratch_directory("bad_devices");
  std::string device = test::read_file(test::source_path("platforms/devices/gtx680.json"));
  const std::string from = "\"bounce_bvh_nodes_per_s\": {\"value\": ";
  const auto at = device.find(from);
  REQUIRE(at != std::string::npos);
  device.insert(at + from.size(), "-");
  test::write_file(dir + "/gtx680.json", device);
  std::string bad_scenario = test::read_file(physical_scenario("bad_devices_scenario", "scenes/cornell_box.json").file);
  const std::string good_device = test::source_path("platforms/devices/gtx680.json");
  bad_scenario.replace(bad_scenario.find(good_device), good_device.size(), dir + "/gtx680.json");
  test::write_file(dir + "/scenario.json", bad_scenario);
  const auto bad = test::run_command(test::gisim_binary() + " validate " + dir + "/scenario.json");
  INFO(bad.output);
  CHECK(bad.exit_code != 0);
  CHECK(bad.output.find(dir + "/gtx680.json") != std::string::npos);
  CHECK(bad.output.find("bounce_bvh_nodes_per_s") != std::string::npos);
  // A 12,000-triangle scene (4.2 MiB with its BVH and buffers) on one slave that may hold 1 MiB: the
  // run itself refuses before any frame (a plan made without validation), naming the key.
  const std::string sphere = test::write_sphere_mesh_scene(test::scratch_directory("memory_limit_scene"), 61, 100);
  const Scenario s = physical_scenario("memory_limit", sphere);
  RunPlan plan = s.run_plan();
  plan.physical.memory_limit_bytes = 1.0 * 1024 * 1024;
  plan.physical.memory_limit_source = "scenario.json: memory_limit_per_rank_MiB";
  CHECK_THROWS(run(plan, "memory_limit", Backend::Smpi, nullptr, &s));
  // Through the front end validation refuses it first: bad input, naming the scenario key and the need.
  const std::string scenario = test::scratch_directory("memory_limit_cli") + "/scenario.json";
  std::string text = test::read_file(s.file);
  text.replace(text.rfind('}'), 1, R"(, "memory_limit_per_rank_MiB": 1})");
  test::write_file(scenario, text);
  const auto r = test::run_command(test::gisim_binary() + " run " + scenario + " --output " +
                                   test::scratch_directory("memory_limit_cli_out") + "/run");
  INFO(r.output);
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("memory_limit_per_rank_MiB") != std::string::npos);
  CHECK(r.output.find("more than the limit of 1.0 MiB") != std::string::npos);
}

namespace {

// How many of frame `frame`'s photons meet analytic_point_plane's floor (y = 0, |x|, |z| <= 10 m)
// along their ray as the slave unpacks it from `format`: what the map must hold, bounce limit 1 or
// more, since the floor is black. Also how many of them differ from the float rays' verdict.
struct PlaneCount {
  std::uint64_t hits = 0, differ_from_float = 0;
};
PlaneCount plane_hits(const Scene& scene, std::uint32_t seed, int frame, std::uint32_t photons, WireFormat format) {
  const auto meets = [](const Photon& p) {
    if (!(p.direction.y < 0.f)) return false;
    const double t = -double(p.origin.y) / double(p.direction.y);
    const double x = p.origin.x + t * p.direction.x, z = p.origin.z + t * p.direction.z;
    return std::fabs(x) <= 10.0 && std::fabs(z) <= 10.0;
  };
  std::vector<Photon> emitted;
  WorkCounters counters;
  emit_photons(build_light_table(scene.lights, photons), seed, std::uint32_t(frame), 0, photons, emitted, counters);
  PlaneCount c;
  for (const Photon& p : emitted) {
    const bool received = meets(as_received(p, format));
    c.hits += received;
    c.differ_from_float += received != meets(p);
  }
  return c;
}

}  // namespace

TEST_CASE("compact wire format: each photon goes to the slave whose leaf its decoded ray enters and none is lost") {
  // A point light 1 m over a black plane: every photon whose ray meets the plane stores one hit in
  // the leaf it enters first. Binned by the float ray, a compact photon whose decoded ray meets the
  // plane but whose float ray does not was counted escaped (fewer hits than the decoded rays that
  // meet it), and one whose decoded ray misses the leaf it was sent to came back.
  const std::string scene_file = test::source_path("scenarios/scenes/analytic_point_plane.json");
  const Scene scene = load_scene(scene_file);
  const std::uint32_t photons = 100000;
  const std::vector<std::pair<std::string, std::string>> designs = {
      {"blocking master", R"(, "variant": "blocking")"},
      {"async master", R"(, "variant": "async")"},
      {"peer_to_peer", R"(, "distribution": "peer_to_peer")"},
      {"replicated", R"(, "distribution": "replicated", "replication": {"replicas": 1})"}};
  for (const auto& [design, keys] : designs) {
    INFO(design);
    const std::string name = "compact_routing_" + std::to_string(&design - &designs.front().first);
    const Scenario s = physical_scenario(name, scene_file, keys + R"(, "wire_format": "compact")");
    RunPlan plan = s.run_plan();
    plan.cells = {{1, photons}, {8, photons}};
    plan.cycle.bounce_limit = 1;
    if (design == "replicated") {
      plan.physical.replication.replicas = 2;
      plan.physical.replication.leaves_per_partition = 2;
      plan.cells = {{2, photons}, {8, photons}};
    }
    const auto frames = run(plan, name, Backend::Smpi, nullptr, &s);
    REQUIRE(frames.size() == 4);
    for (const auto& f : frames) {
      INFO(f.machines << " slaves, frame " << f.frame);
      const PlaneCount expected = plane_hits(scene, s.physical.seed, f.frame, photons, WireFormat::Compact);
      CHECK(f.budget.emitted == photons);
      CHECK(f.budget.terminated() == f.budget.emitted);  // nothing dropped
      CHECK(f.budget.hits_stored == expected.hits);      // nothing lost at a leaf boundary
      std::uint64_t left = 0;
      for (auto v : f.photons_left_partition) left += v;
      CHECK(left == 0);  // no photon was sent to a slave whose leaf its ray does not enter
    }
  }
  // Against the float format's run: the two differ only by the photons whose quantised ray falls on
  // the other side of the plane's edge, each one way or the other, so by about their square root.
  const Scenario compact = physical_scenario("compact_routing_c", scene_file, R"(, "wire_format": "compact")");
  const Scenario floats = physical_scenario("compact_routing_f", scene_file, R"(, "wire_format": "float")");
  std::vector<std::vector<FrameRecord>> runs;
  for (const Scenario* sc : {&compact, &floats}) {
    RunPlan plan = sc->run_plan();
    plan.cells = {{8, photons}};
    plan.cycle.bounce_limit = 1;
    runs.push_back(run(plan, sc->name, Backend::Smpi, nullptr, sc));
    REQUIRE(runs.back().size() == 2);
  }
  for (int frame = 0; frame < 2; ++frame) {
    const std::uint64_t c = runs[0][std::size_t(frame)].budget.hits_stored,
                        f = runs[1][std::size_t(frame)].budget.hits_stored;
    const PlaneCount quantised = plane_hits(scene, compact.physical.seed, frame, photons, WireFormat::Compact);
    INFO("frame " << frame << ": compact " << c << " hits, float " << f << ", " << quantised.differ_from_float
                  << " photons whose quantised ray changes sides of the edge");
    CHECK(f == plane_hits(scene, floats.physical.seed, frame, photons, WireFormat::Float).hits);
    CHECK(quantised.differ_from_float > 0);
    CHECK(std::fabs(double(c) - double(f)) <= 3.0 * std::sqrt(double(quantised.differ_from_float)));
  }
}
