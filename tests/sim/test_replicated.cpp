// The replicated design (sim/rank/designs/replicated.cpp): every partition held by r slaves, photons
// spread over the replicas, boundaries re-chosen from measured costs, a straggler and a stopped
// slave survived. With the float wire format it gives one master slave's photon map hit for hit,
// and accounts for every photon each frame (the frame cycle ends the run otherwise).
#include <catch2/catch.hpp>

#include "common/photon_map_file.hpp"
#include "frontend/launch/launcher.hpp"
#include "sim_test_support.hpp"

#include <algorithm>
#include <numeric>
#include <tuple>

using namespace gisim;

namespace {

const char* const kScene = "scenes/cornell_mirror_glass.json";

struct Run {
  std::vector<FrameRecord> frames;
  std::string maps;
};

// `replication` is applied to the plan (the scenario itself holds one replica so that it validates
// with its one-slave sweep; the cells replace that sweep).
Run run(const std::string& name, const std::string& distribution, const std::vector<Cell>& cells, int frames,
        const ReplicationParameters& replication = {}, Backend backend = Backend::Smpi) {
  const std::string extra = distribution == "replicated"
                                ? R"(, "distribution": "replicated", "replication": {"replicas": 1})"
                                : R"(, "distribution": ")" + distribution + "\"";
  const Scenario s = test::physical_scenario(name, kScene, extra);
  RunPlan plan = s.run_plan();
  plan.cells = cells;
  plan.cycle.frames = frames;
  plan.physical.replication = replication;
  Run r;
  r.maps = test::scratch_directory(name + "_maps");
  plan.physical.photon_map_directory = r.maps;
  r.frames = launch_cycle(plan, s.platform, test::scratch_directory(name + "_run"), backend).frames;
  return r;
}

ReplicationParameters replicas(int r, int rebalance_every) {
  ReplicationParameters p;
  p.replicas = r;
  p.leaves_per_partition = 4;
  p.rebalance_every = rebalance_every;
  return p;
}

void check_every_frame_accounts(const Run& r, const Run& reference, std::uint64_t photons) {
  for (const auto& f : r.frames) {
    INFO("cell " << f.cell << " frame " << f.frame);
    CHECK(f.budget.emitted == photons);
    CHECK(f.budget.terminated() == f.budget.emitted);
    CHECK(f.budget.escaped == reference.frames[std::size_t(f.frame)].budget.escaped);
    CHECK(f.budget.hits_stored == f.hits_returned);
  }
}

}  // namespace

TEST_CASE("replicated gives one master slave's photon map hit for hit while its partition boundaries move") {
  const Run reference = run("replicated_ref", "master", {{1, 3000}}, 3);
  const auto expected = test::sorted_photon_map(reference.maps + "/cell0.hits");
  REQUIRE(expected.size() > 1000);
  const Run r = run("replicated_maps", "replicated", {{2, 3000}, {4, 3000}, {8, 3000}}, 3, replicas(2, 1));
  for (int cell = 0; cell < 3; ++cell) {
    INFO("cell " << cell);
    CHECK(test::same_hits(expected, test::sorted_photon_map(r.maps + "/cell" + std::to_string(cell) + ".hits")));
  }
  REQUIRE(r.frames.size() == 9);
  check_every_frame_accounts(r, reference, 3000);
  const auto& first = r.frames[6];          // 8 slaves: 4 partitions of 4 leaves, 2 replicas each
  CHECK(first.partition_bytes_moved == 0);  // the first frame runs on the handed-out partition
  CHECK(first.photons_handed_between_slaves > 0);
  CHECK(first.rounds > 1);
  // Measured per-leaf costs differ from the reference counts the start was balanced by: leaves move.
  CHECK(r.frames[7].partition_bytes_moved + r.frames[8].partition_bytes_moved > 0);
  // Memory per slave is reported for every rank.
  REQUIRE(first.rank_memory_bytes.size() == 9);
  for (std::size_t rank = 1; rank < 9; ++rank) CHECK(first.rank_memory_bytes[rank] > 0);
  // No rebalancing asked for: nothing moves.
  const Run fixed = run("replicated_fixed", "replicated", {{4, 3000}}, 3, replicas(2, 0));
  for (const auto& f : fixed.frames) CHECK(f.partition_bytes_moved == 0);
}

TEST_CASE("a straggling replicated slave is given fewer photons, and the photons of a stopped one are lost by none") {
  const Run reference = run("replicated_fault_ref", "master", {{1, 3000}}, 2);
  const auto expected = test::sorted_photon_map(reference.maps + "/cell0.hits");
  SECTION("straggler") {
    ReplicationParameters p = replicas(2, 1);
    p.slow_slave = 1;  // partition 0's replicas are slaves 1 and 3 (2 partitions at 4 slaves)
    p.slow_from_frame = 0;
    p.slowdown = 8;
    const Run r = run("replicated_straggler", "replicated", {{4, 3000}}, 2, p);
    check_every_frame_accounts(r, reference, 3000);
    CHECK(test::same_hits(expected, test::sorted_photon_map(r.maps + "/cell0.hits")));
    // Frame 0 spreads evenly (nothing measured yet); frame 1 by measured throughput.
    const auto& even = r.frames[0].photons_left_partition;
    const auto& weighted = r.frames[1].photons_left_partition;
    INFO("frame 0 slaves 1, 3: " << even[0] << " " << even[2] << "; frame 1: " << weighted[0] << " " << weighted[2]);
    CHECK(even[0] * 2 > even[2]);
    CHECK(weighted[0] * 4 < weighted[2]);
  }
  SECTION("stop") {
    ReplicationParameters p = replicas(2, 0);
    p.stop_slave = 2;
    p.stop_at_frame = 1;
    const Run r = run("replicated_stop", "replicated", {{4, 3000}}, 2, p);
    check_every_frame_accounts(r, reference, 3000);
    CHECK(test::same_hits(expected, test::sorted_photon_map(r.maps + "/cell0.hits")));  // the stop frame's map
    CHECK(r.frames[0].photons_resent == 0);
    CHECK(r.frames[1].photons_resent > 0);
    CHECK(r.frames[1].rank_bytes_sent[2] == 0);  // it never answered
    CHECK(r.frames[1].photons_left_partition[1] == 0);
  }
}

// Slow (MPICH ranks busy-poll on a small machine): the fast suite checks MPICH against SMPI with
// image_space and peer_to_peer (test_designs.cpp); CI runs this one too.
TEST_CASE("replicated under MPICH gives the same photon map as under SMPI", "[slow]") {
  const Run smpi = run("smpi_replicated", "replicated", {{4, 2000}}, 2, replicas(2, 1));
  const Run mpich = run("mpich_replicated", "replicated", {{4, 2000}}, 2, replicas(2, 1), Backend::Mpich);
  CHECK(mpich.frames.front().clock == "wall");
  CHECK(mpich.frames.back().budget.terminated() == 2000);
  CHECK(test::same_hits(test::sorted_photon_map(smpi.maps + "/cell0.hits"),
                        test::sorted_photon_map(mpich.maps + "/cell0.hits")));
}

TEST_CASE("bad replication keys fail naming the key and what is allowed") {
  const std::pair<std::string, std::string> bad[] = {
      {R"(, "distribution": "replicated", "replication": {"replicas": 3})", "cycle.replication.replicas"},
      {R"(, "distribution": "replicated")", "cycle.replication"},  // default 2 replicas, one slave
      {R"(, "distribution": "peer_to_peer", "replication": {"replicas": 1})", "only for distribution \"replicated\""},
      {R"(, "distribution": "replicated", "replication": {"replicas": 1, "stop": {"slave": 1, "at_frame": 1}})",
       "cycle.replication.stop"},
      {R"(, "distribution": "replicated", "replication": {"replicas": 1, "straggler": {"slave": 2, "slowdown": 2}})",
       "cycle.replication.straggler.slave"},
      {R"(, "distribution": "replicated", "replication": {"replicas": 1, "stop": {"slave": 1, "at_frame": 5}})",
       "cycle.replication.stop.at_frame"},
      {R"(, "distribution": "replicated", "replication": {"replicas": 1, "copies": 2})", "cycle.replication.copies"},
      {R"(, "distribution": "replicated", "replication": {"replicas": 1, "reply_deadline_s": 1})",
       "cycle.replication.reply_deadline_s: needs replicas >= 2"},
      {R"(, "distribution": "replicated", "replication": {"replicas": 1, "reply_deadline_s": 0})",
       "cycle.replication.reply_deadline_s"},
  };
  for (const auto& [extra, expected] : bad) {
    INFO(extra);
    CHECK_THROWS_WITH(test::physical_scenario("bad_replication_keys", kScene, extra), Catch::Contains(expected));
  }
  // Moving spheres' states go by collectives, which a stopped slave would hold up.
  CHECK_THROWS_WITH(
      test::physical_scenario("bad_replication_keys", "scenes/cornell_moving_sphere.json",
                              R"(, "distribution": "replicated", "replication": {"reply_deadline_s": 1})"),
      Catch::Contains("cycle.replication.reply_deadline_s: not with a scene whose spheres move"));
}
