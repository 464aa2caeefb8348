// The frame-cycle designs beyond the paper's master (sim/rank/designs/): each gives the photon map of one
// slave of the master design, hit for hit with the float wire format, accounts for every photon each
// frame, and gives the same map under MPICH as under SMPI.
#include <catch2/catch.hpp>

#include "common/photon_map_file.hpp"
#include "design_run.hpp"
#include "frontend/launch/launcher.hpp"
#include "sim_test_support.hpp"

#include <algorithm>
#include <filesystem>
#include <tuple>
#include <utility>

using namespace gisim;

namespace {

using test::DesignRun;

DesignRun run_design(const std::string& name, const std::string& scene, const std::string& distribution,
                     const std::vector<Cell>& cells, Backend backend = Backend::Smpi) {
  return test::run_cells(name, test::physical_scenario(name, scene, R"(, "distribution": ")" + distribution + "\""),
                         cells, backend);
}

}  // namespace

TEST_CASE("image_space and peer_to_peer give the photon map of one master slave hit for hit, with no photon lost") {
  for (const char* scene : {"scenes/cornell_mirror_glass.json", "scenes/specular_spheres_room.json"}) {
    const DesignRun reference = run_design("designs_ref", scene, "master", {{1, 3000}});
    const auto expected = test::sorted_photon_map(reference.maps + "/cell0.hits");
    REQUIRE(expected.size() > 1000);
    for (const char* design : {"image_space", "peer_to_peer"}) {
      INFO(scene << ", design " << design);
      const DesignRun run =
          run_design(std::string("designs_") + design, scene, design, {{1, 3000}, {3, 3000}, {8, 3000}});
      for (int cell = 0; cell < 3; ++cell) {
        INFO("cell " << cell);
        CHECK(test::same_hits(expected, test::sorted_photon_map(run.maps + "/cell" + std::to_string(cell) + ".hits")));
      }
      REQUIRE(run.frames.size() == 6);
      for (const auto& f : run.frames) {
        INFO("cell " << f.cell << " frame " << f.frame);
        CHECK(f.budget.emitted == 3000);
        CHECK(f.budget.terminated() == f.budget.emitted);
        CHECK(f.budget.escaped == reference.frames[std::size_t(f.frame)].budget.escaped);
        CHECK(f.budget.hits_stored == f.hits_returned);
        CHECK(f.photons_returned == 0);  // nothing comes back to the master
      }
      if (std::string(design) == "image_space") {
        CHECK(run.frames[4].photons_sent == 0);  // no hand-offs: the trade is memory for traffic
        CHECK(run.frames[4].rounds == 1);
      } else {
        // Eight leaves: photons cross partitions slave to slave, in more than one round.
        CHECK(run.frames[4].photons_handed_between_slaves > 0);
        CHECK(run.frames[4].rounds > 1);
        CHECK(run.frames[0].photons_handed_between_slaves == 0);  // one slave: no peer
      }
    }
  }
}

TEST_CASE("peer_to_peer with routed counts gives the map and the photons of the alltoall run hit for hit") {
  // 4, 14 and 65 ranks: none a power of two. Under the area light of 64 slaves the master sends to
  // so many slaves that a routing step hands on more counts than its first message carries, so
  // the second message runs too (checked by hand: it fails with the second message's counts dropped).
  const std::pair<const char*, std::vector<Cell>> runs[] = {
      {"scenes/cornell_mirror_glass.json", {{3, 3000}, {13, 3000}}},
      {"scenes/analytic_area_light.json", {{64, 3000}}},
  };
  for (const auto& [scene, cells] : runs) {
    INFO(scene);
    const DesignRun alltoall = run_design("p2p_alltoall", scene, "peer_to_peer", cells);
    const DesignRun routed = test::run_cells(
        "p2p_routed",
        test::physical_scenario("p2p_routed", scene, R"(, "distribution": "peer_to_peer", "peer_counts": "routed")"),
        cells);
    REQUIRE(routed.frames.size() == alltoall.frames.size());
    for (std::size_t cell = 0; cell < cells.size(); ++cell) {
      INFO("cell " << cell);
      const std::string map = "/cell" + std::to_string(cell) + ".hits";
      CHECK(test::same_hits(read_photon_map(alltoall.maps + map), read_photon_map(routed.maps + map)));
    }
    for (std::size_t i = 0; i < routed.frames.size(); ++i) {
      const FrameRecord &a = alltoall.frames[i], &r = routed.frames[i];
      INFO("cell " << r.cell << " frame " << r.frame);
      CHECK(r.budget.terminated() == r.budget.emitted);
      CHECK(r.budget.escaped == a.budget.escaped);
      CHECK(r.budget.hits_stored == a.budget.hits_stored);
      CHECK(r.photons_handed_between_slaves == a.photons_handed_between_slaves);
      CHECK(r.rounds == a.rounds);
      // The counts go as the master's own messages now, where the alltoall was one collective.
      CHECK(r.master_messages_sent > a.master_messages_sent);
    }
  }
}

TEST_CASE("a lossy peer_to_peer slave is caught by the conservation check") {
  const Scenario s =
      test::physical_scenario("p2p_lossy", "scenes/cornell_box.json", R"(, "distribution": "peer_to_peer")");
  RunPlan plan = s.run_plan();
  plan.cells = {{4, 2000}};
  plan.physical.test_drop_every = 7;
  CHECK_THROWS_WITH(launch_cycle(plan, s.platform, test::scratch_directory("p2p_lossy_run"), Backend::Smpi),
                    Catch::Contains("frame-cycle program failed"));
}

TEST_CASE("image_space and peer_to_peer under MPICH give the same photon map as under SMPI") {
  const char* scene = "scenes/cornell_mirror_glass.json";
  for (const char* design : {"image_space", "peer_to_peer"}) {
    INFO(design);
    const DesignRun smpi = run_design(std::string("smpi_") + design, scene, design, {{3, 2000}});
    const DesignRun mpich = run_design(std::string("mpich_") + design, scene, design, {{3, 2000}}, Backend::Mpich);
    CHECK(mpich.frames.front().clock == "wall");
    CHECK(mpich.frames.front().budget.terminated() == 2000);
    CHECK(test::same_hits(read_photon_map(smpi.maps + "/cell0.hits"), read_photon_map(mpich.maps + "/cell0.hits")));
  }
  const DesignRun routed =
      test::run_cells("mpich_p2p_routed",
                      test::physical_scenario("mpich_p2p_routed", scene,
                                              R"(, "distribution": "peer_to_peer", "peer_counts": "routed")"),
                      {{3, 2000}}, Backend::Mpich);
  const DesignRun smpi = run_design("smpi_p2p_for_routed", scene, "peer_to_peer", {{3, 2000}});
  CHECK(test::same_hits(read_photon_map(smpi.maps + "/cell0.hits"), read_photon_map(routed.maps + "/cell0.hits")));
}

TEST_CASE("image_space is refused by validate and run when the scene does not fit a slave's memory limit") {
  // 12,000 triangles with their BVH: about 4 MiB, over a 1 MiB limit.
  const std::string sphere = test::write_sphere_mesh_scene(test::scratch_directory("image_space_limit_scene"), 61, 100);
  const Scenario s = test::physical_scenario("image_space_limit", sphere, R"(, "distribution": "image_space")");
  std::string text = test::read_file(s.file);
  text.replace(text.rfind('}'), 1, R"(, "memory_limit_per_rank_MiB": 1})");
  test::write_file(s.file, text);
  for (const char* command : {" validate ", " run "}) {
    INFO(command);
    const auto r = test::run_command(test::gisim_binary() + command + s.file);
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("memory_limit_per_rank_MiB") != std::string::npos);
    CHECK(r.output.find("image_space") != std::string::npos);
    CHECK(r.output.find("whole scene") != std::string::npos);
  }
  // The run itself refuses too (a plan made without validation), before any frame.
  RunPlan plan = s.run_plan();
  plan.physical.memory_limit_bytes = 1.0 * 1024 * 1024;
  plan.physical.memory_limit_source = "scenario.json: memory_limit_per_rank_MiB";
  CHECK_THROWS(launch_cycle(plan, s.platform, test::scratch_directory("image_space_limit_run"), Backend::Smpi));
}

TEST_CASE("every design scenario validates, and bad design keys fail naming the key and the allowed values") {
  std::size_t checked = 0;
  for (const auto& entry : std::filesystem::directory_iterator(test::source_path("scenarios/designs"))) {
    const std::string file = entry.path().string();
    INFO(file);
    const auto r = test::run_command(test::gisim_binary() + " validate " + file);
    INFO(r.output);
    // The one scenario that is refused on purpose says so in its name.
    CHECK(r.exit_code == (file.find("_limited_") != std::string::npos ? 2 : 0));
    ++checked;
  }
  CHECK(checked >= 5);
  const std::string base = R"(, "distribution": "peer_to_peer")";
  const std::pair<std::string, std::string> bad[] = {
      {R"(, "distribution": "token_ring")", "\"master\", \"peer_to_peer\", \"replicated\", \"image_space\""},
      {base + R"(, "variant": "async")", "cycle.variant"},
      {R"(, "device": {"slave": "gpu"})", "cycle.device.slave"},
      {R"(, "distribution": "image_space", "gather_map": true)", "cycle.gather_map"},
      {R"(, "distribution": "master", "peer_counts": "routed")", "only for distribution \"peer_to_peer\""},
      {base + R"(, "peer_counts": "sparse")", "\"alltoall\", \"routed\""},
      {R"(, "device": {"master": "cpu", "host": "cpu"})", "cycle.device.host"},
  };
  for (const auto& [extra, expected] : bad) {
    INFO(extra);
    CHECK_THROWS_WITH(test::physical_scenario("bad_design_keys", "scenes/cornell_box.json", extra),
                      Catch::Contains(expected));
  }
}

TEST_CASE("hierarchical gives the one-slave map with one group and a group per slave and groups of two sizes") {
  const char* scene = "scenes/cornell_mirror_glass.json";
  const DesignRun reference = run_design("hierarchical_ref", scene, "master", {{1, 3000}});
  const auto expected = test::sorted_photon_map(reference.maps + "/cell0.hits");
  REQUIRE(expected.size() > 1000);
  // (slaves, groups): every slave in one group under one group master; every slave a group of its
  // own (every photon that leaves a leaf goes up through the master); groups of 2, 2 and 1 slaves.
  for (const auto& [slaves, groups] : {std::pair{8, 1}, std::pair{8, 8}, std::pair{5, 3}}) {
    INFO(slaves << " slaves in " << groups << " groups");
    const std::string name = "hierarchical_" + std::to_string(slaves) + "_" + std::to_string(groups);
    Scenario s = test::physical_scenario(name, scene, R"(, "distribution": "hierarchical")");
    s.physical.hierarchy_groups = groups;  // the scenario's sweep has one slave, so the key allows one group
    const DesignRun run = test::run_cells(name, s, {{slaves, 3000}});
    CHECK(test::same_hits(expected, test::sorted_photon_map(run.maps + "/cell0.hits")));
    REQUIRE(run.frames.size() == 2);
    for (const auto& f : run.frames) {
      INFO("frame " << f.frame);
      CHECK(f.budget.terminated() == f.budget.emitted);
      CHECK(f.budget.escaped == reference.frames[std::size_t(f.frame)].budget.escaped);
      CHECK(f.budget.hits_stored == f.hits_returned);
      std::uint64_t left = 0;
      for (std::uint64_t l : f.photons_left_partition) left += l;
      // Every photon that left a leaf was re-binned inside its group, sent up or escaped.
      REQUIRE(left >= f.photons_handed_between_slaves + f.photons_returned);
      CHECK(left - f.photons_handed_between_slaves - f.photons_returned <= f.budget.escaped);
      // What the master sends down is what it emitted into the scene and what came up to it.
      CHECK(f.photons_sent - f.photons_returned <= f.budget.emitted);
      CHECK(f.rounds > 1);
      if (groups == 1) CHECK(f.photons_returned == 0);  // nothing crosses groups: the master emits and collects
      else CHECK(f.photons_returned > 0);
      if (groups == slaves) CHECK(f.photons_handed_between_slaves == 0);
      else CHECK(f.photons_handed_between_slaves > 0);
    }
  }
}

TEST_CASE("cycle.hierarchy.groups is refused out of its range and above the fewest slaves and for other designs") {
  const std::pair<std::string, std::string> bad[] = {
      {R"(, "distribution": "hierarchical", "hierarchy": {"groups": 0})", "cycle.hierarchy.groups"},
      {R"(, "distribution": "hierarchical", "hierarchy": {"groups": 2})", "at most the fewest slaves"},
      {R"(, "distribution": "hierarchical", "hierarchy": {"groups": 1, "levels": 2})", "levels"},
      {R"(, "distribution": "peer_to_peer", "hierarchy": {"groups": 1})", "only for distribution \"hierarchical\""},
  };
  for (const auto& [extra, expected] : bad) {
    INFO(extra);
    CHECK_THROWS_WITH(test::physical_scenario("bad_hierarchy_keys", "scenes/cornell_box.json", extra),
                      Catch::Contains(expected));
  }
  const Scenario s = test::physical_scenario("hierarchy_one_group", "scenes/cornell_box.json",
                                             R"(, "distribution": "hierarchical", "hierarchy": {"groups": 1})");
  CHECK(s.physical.hierarchy_groups == 1);
  CHECK(s.run_plan().physical.hierarchy_groups == 1);
}
