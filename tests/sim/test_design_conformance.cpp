// The conformance suite: what every design in the catalogue (sim/common/design_catalogue.hpp) must do,
// checked by looping over the catalogue, so a design added to GISIM_DESIGNS is covered without
// editing this file. With the float wire format a physical design gives the one-slave master's photon
// map hit for hit; every frame of every implementation accounts for every photon (the worst case's
// elements: each photon sent returns as one hit); MPICH gives the
// SMPI map; each rank reports the memory it holds; and a design with a traffic model it does not run
// is refused by validate and by run alike, naming both.
#include <catch2/catch.hpp>

#include "common/design_catalogue.hpp"
#include "design_run.hpp"
#include "sim_test_support.hpp"

#include "scene_loader.hpp"

#include <string>

using namespace gisim;

namespace {

const char* const kScene = "scenarios/scenes/cornell_mirror_glass.json";

// A scenario selecting `facts`' design and traffic on 4 slaves x 3,000 photons, 2 frames.
std::string scenario_json(const std::string& name, const std::string& distribution, const std::string& variant,
                          const std::string& traffic) {
  const bool scene = traffic != "worst_case";
  return R"({"name": ")" + name + R"(", "platform": ")" + test::source_path("platforms/vm_alpha_calibrated.json") +
         "\"" +
         (scene ? R"(, "scene": ")" + test::source_path(kScene) + R"(", "devices": {"master": ")" +
                      test::source_path("platforms/devices/cpu_core.json") + R"(", "slave": ")" +
                      test::source_path("platforms/devices/gtx680.json") + "\"}"
                : std::string()) +
         R"(, "cycle": {"traffic": ")" + traffic + R"(", "distribution": ")" + distribution + "\"" +
         (variant.empty() ? std::string() : R"(, "variant": ")" + variant + "\"") +
         R"(, "bounce_limit": 4, "frames": 2}, "sweep": {"machines": [4], "photons": [3000]}})";
}

Scenario scenario_of(const DesignFacts& f) {
  const std::string name = "conformance_" + f.design + "_" + f.traffic;
  const std::string file = test::scratch_directory(name) + "/scenario.json";
  test::write_file(file, scenario_json(name, f.distribution, f.variant, f.traffic));
  return load_scenario(file);
}

std::string label(const DesignFacts& f) { return f.design + " with traffic " + f.traffic; }

}  // namespace

TEST_CASE("every design in the catalogue accounts for every photon in every frame") {
  for (const DesignFacts& f : design_catalogue()) {
    INFO(label(f));
    const test::DesignRun run =
        test::run_cells("conformance_budget_" + f.design + "_" + f.traffic, scenario_of(f), {{4, 3000}});
    REQUIRE(run.frames.size() == 2);
    for (const FrameRecord& r : run.frames) {
      INFO("frame " << r.frame);
      if (f.traffic == "worst_case") {  // no photons, elements: each one sent comes back as one hit
        CHECK(r.photons_sent >= 3000);
        CHECK(r.hits_returned == r.photons_sent);
      } else {
        CHECK(r.budget.emitted == 3000);
        CHECK(r.budget.terminated() == r.budget.emitted);
      }
    }
  }
}

TEST_CASE("every physical design gives the one-slave master's photon map hit for hit with the float wire format") {
  const DesignFacts* reference = find_design("master", "blocking", "physical");
  REQUIRE(reference);
  const test::DesignRun one_slave = test::run_cells("conformance_reference", scenario_of(*reference), {{1, 3000}});
  const auto expected = test::sorted_photon_map(one_slave.maps + "/cell0.hits");
  REQUIRE(expected.size() > 1000);
  const Scene scene = load_scene(test::source_path(kScene));
  const std::size_t scene_bytes = scene.triangles.size() * sizeof(Triangle) + scene.spheres.size() * sizeof(Sphere);
  int physical = 0;
  for (const DesignFacts& f : design_catalogue()) {
    if (f.traffic != "physical") continue;
    ++physical;
    INFO(label(f));
    const test::DesignRun run = test::run_cells("conformance_map_" + f.design, scenario_of(f), {{4, 3000}});
    CHECK(test::same_hits(expected, test::sorted_photon_map(run.maps + "/cell0.hits")));
    // What each rank says it holds: the master at least the scene it loaded, every slave something.
    const FrameRecord& last = run.frames.back();
    REQUIRE(last.rank_memory_bytes.size() == 5);
    CHECK(last.rank_memory_bytes[0] >= scene_bytes);
    for (std::size_t r = 1; r < 5; ++r) CHECK(last.rank_memory_bytes[r] > 0);
  }
  CHECK(physical >= 5);
}

// Slow (MPICH ranks busy-poll on a small machine).
TEST_CASE("every physical design gives under MPICH the photon map it gives under SMPI", "[slow]") {
  for (const DesignFacts& f : design_catalogue()) {
    if (f.traffic != "physical") continue;
    INFO(label(f));
    const Scenario s = scenario_of(f);
    const test::DesignRun smpi = test::run_cells("conformance_smpi_" + f.design, s, {{4, 2000}});
    const test::DesignRun mpich = test::run_cells("conformance_mpich_" + f.design, s, {{4, 2000}}, Backend::Mpich);
    CHECK(mpich.frames.front().clock == "wall");
    CHECK(test::same_hits(test::sorted_photon_map(smpi.maps + "/cell0.hits"),
                          test::sorted_photon_map(mpich.maps + "/cell0.hits")));
  }
}

TEST_CASE("a design with a traffic model it does not run is refused by validate and by run, naming both") {
  int refused = 0;
  for (const char* distribution : distribution_choices())
    for (const char* variant : std::string(distribution) == "master" ? variant_choices() : std::vector<const char*>{""})
      for (const char* traffic : {"physical", "sampled", "worst_case"}) {
        if (find_design(distribution, variant, traffic)) continue;
        ++refused;
        const std::string name = std::string("conformance_refused_") + distribution + variant + traffic;
        INFO(name);
        const std::string dir = test::scratch_directory(name);
        test::write_file(dir + "/s.json", scenario_json(name, distribution, variant, traffic));
        const auto validate = test::run_command(test::gisim_binary() + " validate " + dir + "/s.json");
        const auto run = test::run_command("cd " + dir + " && " + test::gisim_binary() + " run s.json");
        for (const auto* r : {&validate, &run}) {
          INFO(r->output);
          CHECK(r->exit_code == 2);
          CHECK(r->output.find(std::string("does not run traffic \"") + traffic + "\"") != std::string::npos);
          CHECK(r->output.find("runs with: ") != std::string::npos);
        }
        CHECK_FALSE(std::filesystem::exists(dir + "/results"));
      }
  CHECK(refused > 0);
}
