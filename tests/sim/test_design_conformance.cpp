// The conformance suite: what every design in the catalogue (sim/common/design_catalogue.hpp) must do
// with every traffic model it runs, checked by looping over the catalogue, so a design added to
// GISIM_DESIGNS is covered without editing this file. With the float wire format a physical design
// gives the one-slave master's photon map hit for hit, and a sampled one the map of its sample; every
// frame of every design and traffic model accounts for every photon (the worst case's elements: each
// photon sent returns as one hit); at sample fraction 1 the sampled model is the physical cycle;
// MPICH gives the SMPI map; each rank reports the memory it holds; and a design with a traffic model
// it does not run is refused by validate and by run alike, naming both.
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

// One design with one of the traffic models it runs.
struct Implementation {
  const DesignFacts& facts;
  std::string traffic;
  std::string name() const { return facts.design + "_" + traffic; }
  std::string label() const { return facts.design + " with traffic " + traffic; }
};

std::vector<Implementation> implementations(const std::string& only_traffic = "") {
  std::vector<Implementation> out;
  for (const DesignFacts& f : design_catalogue())
    for (const std::string& traffic : f.traffic)
      if (only_traffic.empty() || traffic == only_traffic) out.push_back({f, traffic});
  return out;
}

// The scenario of `i` with `cycle_extra` inside its cycle (after the traffic).
Scenario scenario_of(const Implementation& i, const std::string& cycle_extra = "") {
  const std::string name = "conformance_" + i.name();
  const std::string file = test::scratch_directory(name) + "/scenario.json";
  std::string json = scenario_json(name, i.facts.distribution, i.facts.variant, i.traffic);
  const std::string traffic_key = "\"traffic\": \"" + i.traffic + "\"";
  json.insert(json.find(traffic_key) + traffic_key.size(), cycle_extra);
  test::write_file(file, json);
  return load_scenario(file);
}

}  // namespace

TEST_CASE("every design in the catalogue accounts for every photon in every frame with every traffic model it runs") {
  for (const Implementation& i : implementations()) {
    INFO(i.label());
    const test::DesignRun run = test::run_cells("conformance_budget_" + i.name(), scenario_of(i), {{4, 3000}});
    REQUIRE(run.frames.size() == 2);
    for (const FrameRecord& r : run.frames) {
      INFO("frame " << r.frame);
      if (i.traffic == "worst_case") {  // no photons, elements: each one sent comes back as one hit
        CHECK(r.photons_sent >= 3000);
        CHECK(r.hits_returned == r.photons_sent);
      } else {
        CHECK(r.budget.emitted == 3000);
        CHECK(r.budget.terminated() == r.budget.emitted);
        CHECK(r.sampled_photons == (i.traffic == "sampled" ? 300u : 0u));  // the default fraction, 0.1
      }
    }
  }
}

TEST_CASE("every physical design gives the one-slave master's photon map hit for hit with the float wire format") {
  const DesignFacts* reference = find_design("master", "blocking", "physical");
  REQUIRE(reference);
  const test::DesignRun one_slave =
      test::run_cells("conformance_reference", scenario_of({*reference, "physical"}), {{1, 3000}});
  const auto expected = test::sorted_photon_map(one_slave.maps + "/cell0.hits");
  REQUIRE(expected.size() > 1000);
  const Scene scene = load_scene(test::source_path(kScene));
  const std::size_t scene_bytes = scene.triangles.size() * sizeof(Triangle) + scene.spheres.size() * sizeof(Sphere);
  int physical = 0;
  for (const Implementation& i : implementations("physical")) {
    ++physical;
    INFO(i.label());
    const test::DesignRun run = test::run_cells("conformance_map_" + i.name(), scenario_of(i), {{4, 3000}});
    CHECK(test::same_hits(expected, test::sorted_photon_map(run.maps + "/cell0.hits")));
    // What each rank says it holds: the master at least the scene it loaded, every slave something.
    const FrameRecord& last = run.frames.back();
    REQUIRE(last.rank_memory_bytes.size() == 5);
    CHECK(last.rank_memory_bytes[0] >= scene_bytes);
    for (std::size_t r = 1; r < 5; ++r) CHECK(last.rank_memory_bytes[r] > 0);
  }
  CHECK(physical >= 5);
}

TEST_CASE("every sampled design's photon map is the one-slave master's map of its sample, hit for hit") {
  const DesignFacts* reference = find_design("master", "blocking", "physical");
  REQUIRE(reference);
  // A quarter of 4,000 photons, sampled, against 1,000 bounced by the one-slave physical master.
  const test::DesignRun one_slave =
      test::run_cells("conformance_sample_reference", scenario_of({*reference, "physical"}), {{1, 1000}});
  const auto expected = test::sorted_photon_map(one_slave.maps + "/cell0.hits");
  REQUIRE(expected.size() > 300);
  int sampled = 0;
  for (const Implementation& i : implementations("sampled")) {
    ++sampled;
    INFO(i.label());
    const test::DesignRun run = test::run_cells("conformance_sample_map_" + i.name(),
                                                scenario_of(i, R"(, "sample_fraction": 0.25)"), {{4, 4000}});
    CHECK(test::same_hits(expected, test::sorted_photon_map(run.maps + "/cell0.hits")));
    CHECK(run.frames.back().sampled_photons == 1000);
  }
  CHECK(sampled >= 5);
}

TEST_CASE("every sampled design at fraction 1 gives its physical cycle's frame times, bytes and counts") {
  for (const Implementation& i : implementations("sampled")) {
    INFO(i.label());
    const test::DesignRun physical = test::run_cells("conformance_exact_physical_" + i.facts.design,
                                                     scenario_of({i.facts, "physical"}), {{4, 2000}});
    const test::DesignRun sampled = test::run_cells("conformance_exact_sampled_" + i.facts.design,
                                                    scenario_of(i, R"(, "sample_fraction": 1)"), {{4, 2000}});
    REQUIRE(physical.frames.size() == sampled.frames.size());
    for (std::size_t f = 0; f < physical.frames.size(); ++f) {
      const FrameRecord &p = physical.frames[f], &m = sampled.frames[f];
      INFO("frame " << f);
      CHECK(m.frame_s == Approx(p.frame_s).epsilon(1e-12));  // the same charges; frames start at other times
      CHECK(m.master_bytes_sent == p.master_bytes_sent);
      CHECK(m.master_bytes_received == p.master_bytes_received);
      CHECK(m.hits_returned == p.hits_returned);
      CHECK(m.budget.absorbed == p.budget.absorbed);
      CHECK(m.sampled_photons == 0);
    }
  }
}

// Slow (MPICH ranks busy-poll on a small machine).
TEST_CASE("every physical design gives under MPICH the photon map it gives under SMPI", "[slow]") {
  for (const Implementation& i : implementations("physical")) {
    INFO(i.label());
    const Scenario s = scenario_of(i);
    const test::DesignRun smpi = test::run_cells("conformance_smpi_" + i.name(), s, {{4, 2000}});
    const test::DesignRun mpich = test::run_cells("conformance_mpich_" + i.name(), s, {{4, 2000}}, Backend::Mpich);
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
