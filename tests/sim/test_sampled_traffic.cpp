// cycle.traffic "sampled": a design's own frame on a fraction of the photons, bounced for real, with
// the full counts' traffic and compute (sim/rank/traffic/photon_sample.hpp), against the physical
// cycle it stands in for. The conformance suite checks it for every design; these cases check the
// blocking master's bound, its counts and its scenario rules.
#include <catch2/catch.hpp>

#include "frontend/input/scenario.hpp"
#include "frontend/launch/launcher.hpp"
#include "sim_test_support.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>

using namespace gisim;
using test::physical_scenario;

namespace {

std::vector<FrameRecord> run(const RunPlan& plan, const Scenario& s, const std::string& name) {
  return launch_cycle(plan, s.platform, test::scratch_directory(name + "_run"), Backend::Smpi).frames;
}

RunPlan sampled(RunPlan plan, double fraction) {
  plan.cycle.traffic = "sampled";
  plan.cycle.sample_fraction = fraction;
  return plan;
}

// A sampled scenario's JSON with `cycle_extra` inside "cycle" and `root_extra` at the root.
std::string sampled_json(const std::string& cycle_extra, const std::string& root_extra = "") {
  return R"({"name": "sampled_input", "platform": ")" + test::source_path("platforms/vm_alpha_calibrated.json") +
         R"(", "scene": ")" + test::source_path("scenarios/scenes/cornell_box.json") + R"(", "devices": {"master": ")" +
         test::source_path("platforms/devices/cpu_core.json") + R"(", "slave": ")" +
         test::source_path("platforms/devices/gtx680.json") + R"("}, "cycle": {"bounce_limit": 4, "frames": 1)" +
         cycle_extra + R"(}, "sweep": {"machines": [2], "photons": [1000]})" + root_extra + "}";
}

std::string refusal(const std::string& json) {
  const std::string dir = test::scratch_directory("sampled_input");
  test::write_file(dir + "/s.json", json);
  try {
    load_scenario(dir + "/s.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

}  // namespace

TEST_CASE(
    "sampled traffic at fraction 1 gives the physical cycle's frame times, rounds and bytes with the compact wire "
    "format") {
  const Scenario s =
      physical_scenario("sampled_exact_compact", "scenes/cornell_mirror_glass.json", R"(, "wire_format": "compact")");
  RunPlan plan = s.run_plan();
  plan.cells = {{1, 3000}, {4, 3000}};
  const auto physical = run(plan, s, "sampled_exact_physical");
  const auto model = run(sampled(plan, 1.0), s, "sampled_exact_sampled");
  REQUIRE(physical.size() == model.size());
  for (std::size_t i = 0; i < physical.size(); ++i) {
    INFO("cell " << physical[i].cell << " frame " << physical[i].frame);
    CHECK(model[i].frame_s == Approx(physical[i].frame_s).epsilon(1e-12));
    CHECK(model[i].rounds == physical[i].rounds);
    CHECK(model[i].master_bytes_sent == physical[i].master_bytes_sent);
    CHECK(model[i].hits_returned == physical[i].hits_returned);
  }
  CHECK(physical[2].rounds > physical[0].rounds);  // 4 slaves hand photons over: the rounds are not trivial
}

TEST_CASE("a sampled payload goes out at its full count's size and arrives as the sample's bytes") {
  const Scenario s = physical_scenario("sampled_bytes", "scenes/cornell_mirror_glass.json");
  RunPlan plan = s.run_plan();
  plan.cycle.frames = 1;
  plan.cells = {{4, 40000}};
  const auto physical = run(plan, s, "sampled_bytes_physical");
  const auto model = run(sampled(plan, 0.1), s, "sampled_bytes_sampled");
  REQUIRE(model.size() == 1);
  CHECK(model[0].sampled_photons == 4000);
  // The photons the master sends are 36 bytes each at the full count, within the sample's noise.
  CHECK(double(model[0].master_bytes_sent) == Approx(double(physical[0].master_bytes_sent)).epsilon(0.05));
  CHECK(double(model[0].photons_sent) == Approx(double(physical[0].photons_sent)).epsilon(0.05));
  CHECK(double(model[0].hits_returned) == Approx(double(physical[0].hits_returned)).epsilon(0.05));
  CHECK(model[0].master_bytes_sent > 9 * model[0].sampled_photons * 36);
}

namespace {

// The bound of the sampled model at fraction 0.1 on one scene. What the sample misses: (round, slave)
// steps with fewer photons than one sampled photon stands for (10 here), so a few late rounds (a
// photon crossing many leaves) and sparse messages; the model under-predicts, more so with more
// slaves (more hand-offs) and less so with more photons (bigger rounds). Measured at seeds 1-3
// (results/accuracy/README.md): the worst is the specular room, -16.4 % (20,000 photons, 8 slaves,
// one or two rounds of 10-12 missed) and -9.4 % (80,000).
void check_sample_bound(const std::string& scene) {
  INFO(scene);
  // Scratch folders named by scene: ctest runs the fast and the slow case side by side.
  const std::string name = "sampled_bound_" + std::filesystem::path(scene).stem().string();
  const Scenario s = physical_scenario(name, scene);
  RunPlan plan = s.run_plan();
  plan.cycle.frames = 1;
  plan.cells = {{1, 20000}, {4, 20000}, {8, 20000}, {8, 80000}};
  const auto physical = run(plan, s, name + "_physical");
  const auto model = run(sampled(plan, 0.1), s, name + "_sampled");
  REQUIRE(physical.size() == model.size());
  std::vector<double> errors;
  for (std::size_t i = 0; i < physical.size(); ++i) {
    errors.push_back(model[i].frame_s / physical[i].frame_s - 1);
    INFO(physical[i].machines << " slaves x " << physical[i].photons << " photons: physical "
                              << physical[i].frame_s * 1e3 << " ms, sampled " << model[i].frame_s * 1e3
                              << " ms (simulated clock), error " << errors.back());
    CHECK(std::abs(errors.back()) < (physical[i].photons == 80000 ? 0.10 : 0.17));
    CHECK(errors.back() < 0.01);                     // under-predicts, never over by more than 1 %
    CHECK(model[i].frame_s != physical[i].frame_s);  // a sample, not a copy of the physical run
  }
  CHECK(std::abs(errors[3]) < std::abs(errors[2]));  // more photons, a better sample
}

}  // namespace

TEST_CASE(
    "sampled traffic at fraction 0.1 predicts the physical frame time within 17% at 20,000 photons, 10% at 80,000") {
  check_sample_bound("scenes/cornell_box.json");
}

// The same bound on the two other scenes (3 s of wall clock): with the slow entries.
TEST_CASE("sampled traffic at fraction 0.1 keeps its bound on the mirror-glass box and the specular room", "[slow]") {
  for (const char* scene : {"scenes/cornell_mirror_glass.json", "scenes/specular_spheres_room.json"})
    check_sample_bound(scene);
}

TEST_CASE("sampled traffic conserves the modelled counts, and a sample that loses photons is caught") {
  const Scenario s = physical_scenario("sampled_conservation", "scenes/cornell_mirror_glass.json");
  RunPlan plan = s.run_plan();
  plan.cells = {{1, 7001}, {4, 7001}};
  for (double fraction : {0.1, 0.37}) {
    INFO("fraction " << fraction);
    for (const auto& f : run(sampled(plan, fraction), s, "sampled_conservation")) {
      const auto& b = f.budget;
      CHECK(b.emitted == 7001);
      CHECK(b.terminated() == b.emitted);
      CHECK(b.hits_stored == f.hits_returned);
      // Every photon a slave got came back or ended there: exact on the sample, and within rounding
      // (each scaled count is within one photon of the sample's times the weight) at the frame's counts.
      CHECK(std::abs(double(f.photons_sent) - double(f.photons_returned + b.absorbed + b.cut_at_limit + b.numerical)) <=
            5.0);
      CHECK(b.escaped > 0);
    }
  }
  plan.physical.test_drop_every = 7;
  CHECK_THROWS_WITH(run(sampled(plan, 0.5), s, "sampled_lossy"), Catch::Contains("frame-cycle program failed"));
}

TEST_CASE("sampled traffic: the scenario keys it does not take are refused, naming the key and what is allowed") {
  CHECK(refusal(sampled_json(R"(, "traffic": "sampled", "sample_fraction": 0.25)")) == "accepted");
  CHECK_THAT(refusal(sampled_json(R"(, "traffic": "sampled", "sample_fraction": 0)")),
             Catch::Contains("cycle.sample_fraction") && Catch::Contains("0.0001"));
  CHECK_THAT(refusal(sampled_json(R"(, "traffic": "sampled", "sample_fraction": 1.5)")),
             Catch::Contains("cycle.sample_fraction"));
  CHECK_THAT(refusal(sampled_json(R"(, "traffic": "physical", "sample_fraction": 0.5)")),
             Catch::Contains("cycle.sample_fraction") && Catch::Contains("only for traffic \"sampled\""));
  CHECK(refusal(sampled_json(R"(, "traffic": "sampled", "variant": "async")")) == "accepted");
  CHECK(refusal(sampled_json(R"(, "traffic": "sampled", "distribution": "peer_to_peer")")) == "accepted");
  CHECK_THAT(refusal(sampled_json(R"(, "traffic": "sampled")", R"(, "outputs": {"photon_maps": true})")),
             Catch::Contains("outputs") && Catch::Contains("holds only the sampled photons"));
  CHECK_THAT(refusal(sampled_json(R"(, "traffic": "sampled")", R"(, "memory_limit_per_rank_MiB": 64)")),
             Catch::Contains("memory_limit_per_rank_MiB") && Catch::Contains("buffers of the sample"));
  CHECK_THAT(refusal(sampled_json(R"(, "traffic": "sampled", "distribution": "replicated", "replication": )"
                                  R"({"replicas": 2, "reply_deadline_s": 1})")),
             Catch::Contains("cycle.replication") && Catch::Contains("reply_deadline_s is only for"));
  std::string moving = sampled_json(R"(, "traffic": "sampled")");
  moving.replace(moving.find("cornell_box.json"), std::strlen("cornell_box.json"), "cornell_moving_sphere.json");
  CHECK_THAT(refusal(moving), Catch::Contains("scene") && Catch::Contains("has moving spheres"));
  const std::string dir = test::scratch_directory("sampled_validate");
  test::write_file(dir + "/s.json", sampled_json(R"(, "traffic": "sampled", "sample_fraction": 2)"));
  const auto r = test::run_command(test::gisim_binary() + " validate " + dir + "/s.json");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.output, Catch::Contains("cycle.sample_fraction"));
}
