// Accuracy as a run output: each analytic scenario's error per cell, the failure cases a user can
// hit (bounce limit too low, open edges, k < 3), the map outputs and the query / render commands.
#include <catch2/catch.hpp>

#include "common/photon_map_file.hpp"
#include "common/whole_scene_map.hpp"
#include "frontend/analysis/accuracy_reference.hpp"
#include "frontend/analysis/map_products.hpp"
#include "frontend/input/scenario.hpp"
#include "scene_loader.hpp"
#include "sim_test_support.hpp"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <utility>

using namespace gisim;
using gisim::test::csv_table;

namespace {

// A physical scenario over a shipped or written scene, with the given accuracy block.
std::string scenario_json(const std::string& name, const std::string& scene, int bounce_limit,
                          const std::string& accuracy, const std::string& photons = "[20000]",
                          const std::string& machines = "[1]") {
  return R"({"name": ")" + name + R"(", "platform": ")" + test::source_path("platforms/gigabit_beowulf.json") +
         R"(", "scene": ")" + scene + R"(", "devices": {"master": ")" +
         test::source_path("platforms/devices/cpu_core.json") + R"(", "slave": ")" +
         test::source_path("platforms/devices/gtx680.json") +
         R"("}, "cycle": {"traffic": "physical", "bounce_limit": )" + std::to_string(bounce_limit) +
         R"(, "frames": 1}, "sweep": {"machines": )" + machines + R"(, "photons": )" + photons + "}, " + accuracy +
         ", \"output\": \"out\"}";
}

struct Run {
  test::CommandResult result;
  std::vector<std::map<std::string, std::string>> cells;
  std::string dir;
};

Run run_scenario_file(const std::string& file, const std::string& out) {
  Run r;
  r.dir = out;
  r.result = test::run_command(test::gisim_binary() + " run " + file + " --output " + out);
  if (r.result.exit_code == 0) r.cells = csv_table(test::read_file(out + "/cells.csv"));
  return r;
}

const char* kFloorGrid =
    R"("points": {"corner": [-1, 0, -1], "edge_u": [2, 0, 0], "edge_v": [0, 0, 2], "count": [9, 9], "normal": [0, 1, 0]})";

}  // namespace

// Each analytic scenario's error at 40,000 photons is checked on the run its shipped-scenario entry
// makes (analytic_accuracy_check.hpp, test_shipped_scenarios.cpp): one run, both checks.

TEST_CASE("a whole-scene map traced on several threads is the one-thread map hit for hit") {
  const Scene scene = load_scene(test::source_path("scenarios/scenes/cornell_mirror_glass.json"));
  const std::uint32_t photons = 20000;  // not a whole number of batches: the last range is short
  const std::vector<Hit> one = trace_whole_scene_map(scene, photons, 7, 2, 5, 1);
  REQUIRE(one.size() > photons);
  for (unsigned threads : {2u, 3u, 7u}) {
    INFO(threads << " threads");
    const std::vector<Hit> many = trace_whole_scene_map(scene, photons, 7, 2, 5, threads);
    REQUIRE(many.size() == one.size());
    std::size_t differing = 0;
    for (std::size_t i = 0; i < one.size(); ++i) differing += std::memcmp(&one[i], &many[i], sizeof(Hit)) != 0;
    CHECK(differing == 0);
  }
}

TEST_CASE("accuracy: a mirror ceiling at bounce limit 1 loses the reflected light and the run warns") {
  const std::string dir = test::scratch_directory("acc_mirror_d1");
  const std::string acc = R"("accuracy": {"reference": "mirror_ceiling", )" + std::string(kFloorGrid) + "}";
  test::write_file(
      dir + "/d1.json",
      scenario_json("mirror_d1", test::source_path("scenarios/scenes/analytic_mirror_ceiling.json"), 1, acc));
  const Run r = run_scenario_file(dir + "/d1.json", dir + "/run");
  INFO(r.result.output);
  REQUIRE(r.result.exit_code == 0);
  const double bias = std::stod(r.cells.at(0).at("bias"));
  // The virtual source (0.9 I at 3 m) adds 0.1 I/m² under the light against the direct 1 I/m², and 0.074
  // against 0.192 at the grid's corners (1.41 m out): without it the points lose 9 % to 28 %.
  CHECK(bias < -0.09);
  CHECK(bias > -0.28);
  CHECK(r.result.output.find("warning: bounce limit 1 cut up to") != std::string::npos);
}

TEST_CASE("accuracy: open-edge points warn, and boundary correction removes their bias") {
  const std::string dir = test::scratch_directory("acc_edges");
  // a 2 x 2 m open floor 2 m under a point light, open on all four sides
  test::write_file(dir + "/floor.json", R"({"materials": [{"name": "black", "type": "diffuse", "albedo": [0, 0, 0]}],
    "shapes": [{"type": "quad", "material": "black", "corner": [-1, 0, -1], "edge_u": [0, 0, 2], "edge_v": [2, 0, 0]}],
    "lights": [{"type": "point", "power": [100, 100, 100], "position": [0, 2, 0]}],
    "camera": {"position": [0, 3, -3], "look_at": [0, 0, 0], "vertical_fov_deg": 60, "width": 16, "height": 16}})");
  const std::string edge_points =
      R"("points": {"corner": [-0.8, 0, -1], "edge_u": [1.6, 0, 0], "edge_v": [0, 0, 0], "count": [9, 1], "normal": [0, 1, 0]})";
  for (bool corrected : {false, true}) {
    const std::string acc = R"("accuracy": {"reference": "point_light_plane", )" + edge_points +
                            R"(, "density": {"k": 50, "boundary_correction": )" + (corrected ? "true" : "false") + "}}";
    const std::string file = dir + (corrected ? "/c.json" : "/u.json");
    test::write_file(file, scenario_json(corrected ? "edges_c" : "edges_u", dir + "/floor.json", 1, acc, "[200000]"));
    const Run r = run_scenario_file(file, dir + (corrected ? "/run_c" : "/run_u"));
    INFO(r.result.output);
    REQUIRE(r.result.exit_code == 0);
    const double bias = std::stod(r.cells.at(0).at("bias"));
    if (corrected) {
      CHECK(std::fabs(bias) < 3 * 0.144 / 3);  // 3 sigma of the mean of 9 estimates, each 1/sqrt(48) = 14.4 %
      CHECK(r.result.output.find("open edge") == std::string::npos);
    } else {
      CHECK(bias < -0.4);  // half the disc hangs off the floor
      CHECK(r.result.output.find("gather past an open edge") != std::string::npos);
    }
  }
}

TEST_CASE("accuracy: k below 3 and a reference the scene does not fit are refused before anything runs") {
  const std::string dir = test::scratch_directory("acc_bad");
  const std::string scene = test::source_path("scenarios/scenes/analytic_point_plane.json");
  struct Bad {
    std::string accuracy, expected;
  };
  for (const Bad& b : std::vector<Bad>{
           {R"("accuracy": {"reference": "point_light_plane", )" + std::string(kFloorGrid) +
                R"(, "density": {"k": 2}})",
            "accuracy.density.k"},
           {R"("accuracy": {"reference": "area_light", )" + std::string(kFloorGrid) + "}",
            "needs exactly one area light"},
           {R"("accuracy": {"reference": "sphere_furnace", "points": {"on_sphere": 10}})", "needs exactly one sphere"},
           {R"("accuracy": {"reference": "point_light_plane", )" + std::string(kFloorGrid) +
                R"(, "density": {"rule": "fixed_radius"}})",
            "accuracy.density.radius"},
           {R"("outputs": {"irradiance_points": "missing.csv"})", "missing.csv"}}) {
    INFO(b.expected);
    test::write_file(dir + "/bad.json", scenario_json("bad", scene, 1, b.accuracy));
    for (const char* cmd : {" validate ", " run "}) {
      const auto r = test::run_command(test::gisim_binary() + cmd + dir + "/bad.json");
      INFO(r.output);
      CHECK(r.exit_code == 2);
      CHECK(r.output.find(b.expected) != std::string::npos);
      CHECK(r.output.find("bad.json") != std::string::npos);
    }
    CHECK(!std::filesystem::exists(dir + "/out"));
  }
}

TEST_CASE("accuracy: gisim query prints irradiance at points and gisim render writes a PNG") {
  const std::string dir = test::scratch_directory("acc_query");
  const std::string acc = R"("accuracy": {"reference": "point_light_plane", )" + std::string(kFloorGrid) + R"(},
    "outputs": {"photon_maps": true, "irradiance_points": "points.csv"})";
  test::write_file(dir + "/points.csv", "x,y,z,nx,ny,nz\n0,0,0,0,1,0\n0.5,0,0.5,0,1,0\n");
  test::write_file(dir + "/q.json",
                   scenario_json("query", test::source_path("scenarios/scenes/analytic_point_plane.json"), 1, acc));
  const Run r = run_scenario_file(dir + "/q.json", dir + "/run");
  INFO(r.result.output);
  REQUIRE(r.result.exit_code == 0);
  const std::string map = dir + "/run/photon_maps/cell0.hits";
  const auto q = test::run_command(test::gisim_binary() + " query " + map + " --points " + dir + "/points.csv --k 50");
  INFO(q.output);
  REQUIRE(q.exit_code == 0);
  // the run's irradiance table and the query agree, line for line
  const std::string table = test::read_file(dir + "/run/irradiance/cell0.csv");
  CHECK(q.output.find(table) != std::string::npos);
  // under the light: E = 100 / (4 pi) W/m² within the k = 50 noise (14 %, 4 sigma)
  const auto rows = csv_table(table);
  CHECK(std::stod(rows.at(0).at("irradiance_r")) == Approx(100 / (4 * M_PI)).epsilon(0.56));
  const auto bad_k =
      test::run_command(test::gisim_binary() + " query " + map + " --points " + dir + "/points.csv --k 2");
  CHECK(bad_k.exit_code == 2);
  CHECK(bad_k.output.find("k >= 3") != std::string::npos);
  const auto bad_map =
      test::run_command(test::gisim_binary() + " query " + dir + "/points.csv --points " + dir + "/points.csv");
  CHECK(bad_map.exit_code == 2);
  CHECK(bad_map.output.find("not a gisim photon map") != std::string::npos);
  const auto png =
      test::run_command(test::gisim_binary() + " render " + map + " --scene " +
                        test::source_path("scenarios/scenes/analytic_point_plane.json") + " --out " + dir + "/m.png");
  INFO(png.output);
  CHECK(png.exit_code == 0);
  CHECK(std::filesystem::file_size(dir + "/m.png") > 100u);
  const auto png2 =
      test::run_command(test::gisim_binary() + " render " + dir + "/q.json --photons 5000 --out " + dir + "/s.png");
  INFO(png2.output);
  CHECK(png2.exit_code == 0);
  CHECK(std::filesystem::exists(dir + "/s.png"));
  for (const char* sub : {"query", "render"})
    CHECK(test::run_command(test::gisim_binary() + " " + sub + " --help").exit_code == 0);
}

TEST_CASE("accuracy: in the sphere furnace the error falls like 1 over sqrt(N) when k grows like N") {
  const std::string dir = test::scratch_directory("acc_growing");
  const std::string acc = R"("accuracy": {"reference": "sphere_furnace", "points": {"on_sphere": 200},
    "density": {"rule": "growing_k", "k": 10, "reference_photons": 2500, "exponent": 1}})";
  test::write_file(dir + "/g.json",
                   scenario_json("growing", test::source_path("scenarios/scenes/analytic_sphere_furnace.json"), 3, acc,
                                 "[2500, 10000, 40000]"));
  const Run r = run_scenario_file(dir + "/g.json", dir + "/run");
  INFO(r.result.output);
  REQUIRE(r.result.exit_code == 0);
  REQUIRE(r.cells.size() == 3u);
  CHECK(r.cells[2].at("k") == "160");
  // The furnace's density is uniform: no bias, so the RMS error is the noise 1/sqrt(k - 2), k ~ N.
  const double e0 = std::stod(r.cells[0].at("rms_rel_error")), e2 = std::stod(r.cells[2].at("rms_rel_error"));
  const double slope = std::log(e2 / e0) / std::log(16.0);
  INFO("RMS error " << e0 << " -> " << e2 << ", slope " << slope);
  // 1/sqrt(k - 2) from k = 10 to 160 over 16x the photons: -0.54 (-0.5 for large k); 200 points give
  // each RMS figure about 5 % noise, 0.04 in the slope: 0.1 is 2.5 sigma
  const double expected = std::log(std::sqrt(8.0 / 158.0)) / std::log(16.0);
  CHECK(slope == Approx(expected).margin(0.1));
  // the disc keeps its size: k / N fixed
  CHECK(std::stod(r.cells[2].at("mean_knn_radius")) ==
        Approx(std::stod(r.cells[0].at("mean_knn_radius"))).epsilon(0.1));
}

namespace {

// The accuracy spec of a physical scenario over a shipped scene, written to a scratch folder.
Scenario accuracy_scenario(const std::string& name, const std::string& scene, int bounce_limit,
                           const std::string& acc) {
  const std::string dir = test::scratch_directory(name);
  test::write_file(dir + "/s.json",
                   scenario_json(name, test::source_path("scenarios/scenes/" + scene), bounce_limit, acc));
  return load_scenario(dir + "/s.json");
}

double rms_relative_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += (a[i] / b[i] - 1) * (a[i] / b[i] - 1);
  return std::sqrt(s / double(a.size()));
}

}  // namespace

// Slow (3 s of wall clock: reference maps of up to 1,280,000 photons); the fast suite measures a run
// against a reference map below ("gisim run measures cells against a reference map ...").
TEST_CASE("accuracy: on the point-light plane a reference map's error approaches the closed form's as it grows",
          "[slow]") {
  const Scenario s =
      accuracy_scenario("acc_refmap", "analytic_point_plane.json", 1,
                        R"("accuracy": {"reference": "point_light_plane", )" + std::string(kFloorGrid) + "}");
  const Scene scene = load_scene(s.physical.scene_file);
  AccuracySpec spec = *s.accuracy;
  std::vector<double> exact;
  for (const QueryPoint& p : spec.points) exact.push_back(reference_irradiance(spec, scene, 1, p));
  const PhotonMap run_map(trace_whole_scene_map(scene, 10000, s.physical.seed, 0, 1));
  const double closed_form_error = measure_accuracy(spec, scene, 1, run_map, 10000).rms_rel_error;
  spec.reference = ReferenceKind::Map;
  const std::string dir = test::scratch_directory("acc_refmap_maps");
  double last_gap = 1, last_spread = 1;
  for (std::int64_t photons : {20000, 160000, 1280000}) {
    spec.reference_photons = photons;
    const auto reference = reference_map_values(spec, scene, 1, s.physical.seed, dir + "/none.hits",
                                                dir + "/" + std::to_string(photons) + ".hits");
    const double error = measure_accuracy(spec, scene, 1, run_map, 10000, &reference).rms_rel_error;
    const double spread = rms_relative_difference(reference, exact), gap = std::fabs(error - closed_form_error);
    INFO(photons << " reference photons: reference map " << spread << " off the closed form; cell error " << error
                 << " against it, " << closed_form_error << " against the closed form");
    CHECK(spread < last_spread);
    CHECK(gap < last_gap);
    last_gap = gap;
    last_spread = spread;
  }
  CHECK(last_gap < 0.1 * closed_form_error);
  // the map is kept where asked, and read back (not traced again) from there
  spec.reference_photons = 1280000;
  CHECK(read_photon_map_file(dir + "/1280000.hits").emitted == 1280000u);
  CHECK(reference_map_values(spec, scene, 1, s.physical.seed, dir + "/1280000.hits", dir + "/again.hits") ==
        reference_map_values(spec, scene, 1, s.physical.seed, dir + "/none.hits", dir + "/fresh.hits"));
}

TEST_CASE("accuracy: a reference map's estimates are kept beside it and read back only for the same points") {
  const Scenario s =
      accuracy_scenario("acc_refvalues", "analytic_point_plane.json", 1,
                        R"("accuracy": {"reference": {"photons": 20000}, )" + std::string(kFloorGrid) + "}");
  const Scene scene = load_scene(s.physical.scene_file);
  AccuracySpec spec = *s.accuracy;
  const std::string dir = test::scratch_directory("acc_refvalues_maps");
  const auto traced = reference_map_values(spec, scene, 1, s.physical.seed, dir + "/none.hits", dir + "/a.hits");
  REQUIRE(std::filesystem::exists(dir + "/a.values.csv"));
  // Estimates put in the kept file on purpose are what a run into that folder reads: the map is not read.
  std::string kept = test::read_file(dir + "/a.values.csv");
  std::istringstream lines(kept);
  std::string line, doctored;
  for (int n = 0; std::getline(lines, line); ++n)
    doctored += (n < 2 ? line : line.substr(0, line.rfind(',')) + ",0.25") + "\n";
  { std::ofstream(dir + "/a.values.csv") << doctored; }
  const auto read = reference_map_values(spec, scene, 1, s.physical.seed, dir + "/a.hits", dir + "/b.hits");
  CHECK(read == std::vector<double>(spec.points.size(), 0.25));
  CHECK(read_photon_map_file(dir + "/b.hits").emitted == 20000u);
  CHECK(std::filesystem::exists(dir + "/b.values.csv"));
  // Other points (or another rule) take the estimates from the map again, as traced.
  spec.points.pop_back();
  const auto fewer = reference_map_values(spec, scene, 1, s.physical.seed, dir + "/a.hits", dir + "/c.hits");
  CHECK(fewer == std::vector<double>(traced.begin(), traced.end() - 1));
  // A map kept from another scene, or another bounce limit, is traced again.
  Scene brighter = scene;
  brighter.lights.at(0).power = brighter.lights.at(0).power * 2.f;
  const auto other = reference_map_values(spec, brighter, 1, s.physical.seed, dir + "/a.hits", dir + "/d.hits");
  CHECK(other == reference_map_values(spec, brighter, 1, s.physical.seed, dir + "/none.hits", dir + "/e.hits"));
  CHECK(other != fewer);
  const auto deeper = reference_map_values(spec, scene, 2, s.physical.seed, dir + "/a.hits", dir + "/f.hits");
  CHECK(deeper == reference_map_values(spec, scene, 2, s.physical.seed, dir + "/none.hits", dir + "/g.hits"));
}

TEST_CASE("accuracy: across seeds the variance of the estimate falls like 1 over N when k grows like N") {
  const Scenario s = accuracy_scenario("acc_seeds", "analytic_sphere_furnace.json", 3,
                                       R"("accuracy": {"reference": {"seeds": 8}, "points": {"on_sphere": 200},
    "density": {"rule": "growing_k", "k": 10, "reference_photons": 2500, "exponent": 1}})");
  const Scene scene = load_scene(s.physical.scene_file);
  REQUIRE(s.accuracy->reference == ReferenceKind::Seeds);
  std::vector<double> variance;
  for (std::int64_t n : {2500, 10000}) {
    const PhotonMap map(trace_whole_scene_map(scene, std::uint32_t(n), s.physical.seed, 0, 3));
    const CellAccuracy a = measure_seed_spread(*s.accuracy, scene, 3, s.physical.seed, n, map);
    CHECK(a.points == 200u);
    CHECK_FALSE(a.bias_known);
    variance.push_back(a.rms_rel_error * a.rms_rel_error);
  }
  // k-NN noise: relative variance 1/(k - 2), k = 10 -> 40: a ratio of 38/8 = 4.75 for 4x the photons;
  // 200 points x 7 degrees of freedom give each figure about 4 % noise: 20 % is 3.5 sigma
  INFO("relative variance " << variance[0] << " -> " << variance[1]);
  CHECK(variance[0] / variance[1] == Approx(38.0 / 8.0).epsilon(0.2));
}

TEST_CASE("accuracy: gisim run measures cells against a reference map it keeps in the results folder") {
  const std::string dir = test::scratch_directory("acc_refmap_run");
  // the Cornell box has no closed form; its back wall is lit directly, away from the blocks' shadows
  const std::string acc = R"("accuracy": {"reference": {"photons": 200000}, "points": {"corner": [60, 60, 559.2],
    "edge_u": [430, 0, 0], "edge_v": [0, 430, 0], "count": [8, 8], "normal": [0, 0, -1]},
    "density": {"rule": "growing_k", "k": 50, "reference_photons": 5000, "exponent": 0.5}})";
  test::write_file(dir + "/c.json", scenario_json("refmap_run", test::source_path("scenarios/scenes/cornell_box.json"),
                                                  4, acc, "[5000, 40000]"));
  const Run r = run_scenario_file(dir + "/c.json", dir + "/run");
  INFO(r.result.output);
  REQUIRE(r.result.exit_code == 0);
  REQUIRE(r.cells.size() == 2u);
  CHECK(r.cells[0].at("reference") == "reference_map_200000");
  // k = 50 -> 141: noise 1/sqrt(k - 2) = 0.144 -> 0.084, over the reference's 0.022 (k = 447)
  const double e0 = std::stod(r.cells[0].at("rms_rel_error")), e1 = std::stod(r.cells[1].at("rms_rel_error"));
  INFO("rms_rel_error " << e0 << " -> " << e1);
  CHECK(e1 < e0);
  CHECK(e1 > 0.02);
  CHECK(
      std::filesystem::exists(r.dir + "/reference/map_200000_seed" + std::to_string(reference_map_seed(1)) + ".hits"));
  // a second run into the same folder reads the kept map: the same figures
  const Run again = run_scenario_file(dir + "/c.json", dir + "/run");
  REQUIRE(again.result.exit_code == 0);
  CHECK(again.cells[1].at("rms_rel_error") == r.cells[1].at("rms_rel_error"));
}

TEST_CASE("accuracy: the float format's maps traced without the cycle measure as the cycle's last frame") {
  const std::string acc = R"("accuracy": {"reference": {"photons": 100000}, "points": {"corner": [60, 60, 559.2],
    "edge_u": [430, 0, 0], "edge_v": [0, 430, 0], "count": [6, 6], "normal": [0, 0, -1]}})";
  // The mirror-glass box at 20,000 photons on 1 slave is where a wall on the leaf box's face once lost
  // three hits in the cycle that the whole-scene map kept.
  struct Case {
    const char* scene;
    int bounce_limit;
    const char* photons;
    const char* machines;
  };
  for (const Case& c : {Case{"cornell_box.json", 4, "[3000, 12000]", "[3]"},
                        Case{"cornell_mirror_glass.json", 5, "[4500, 20000]", "[1]"}}) {
    INFO(c.scene);
    const std::string dir = test::scratch_directory(std::string("acc_whole_scene_cells_") + c.scene);
    std::string text = scenario_json("whole_cells", test::source_path(std::string("scenarios/scenes/") + c.scene),
                                     c.bounce_limit, acc, c.photons, c.machines);
    const std::string one_frame = R"("frames": 1)";
    text.replace(text.find(one_frame), one_frame.size(), R"("frames": 3, "wire_format": "float")");
    test::write_file(dir + "/c.json", text);
    const Run cycle = run_scenario_file(dir + "/c.json", dir + "/run");
    INFO(cycle.result.output);
    REQUIRE(cycle.result.exit_code == 0);
    REQUIRE(cycle.cells.size() == 2u);

    const Scenario s = load_scenario(dir + "/c.json");
    const std::vector<CellSummary> here = measure_whole_scene_maps(s, dir + "/scratch", dir + "/products");
    REQUIRE(here.size() == 2u);
    for (std::size_t i = 0; i < 2; ++i) {
      INFO("cell " << i);
      REQUIRE(here[i].accuracy);
      CHECK(here[i].photons == std::stoll(cycle.cells[i].at("photons")));
      CHECK(here[i].accuracy->rms_rel_error == Approx(std::stod(cycle.cells[i].at("rms_rel_error"))).epsilon(1e-9));
      CHECK(here[i].accuracy->bias == Approx(std::stod(cycle.cells[i].at("bias"))).epsilon(1e-9));
    }
  }
}

TEST_CASE("accuracy: a reference object names photons or seeds, in range") {
  const std::string dir = test::scratch_directory("acc_ref_input");
  for (const auto& [reference, expected] :
       std::vector<std::pair<std::string, std::string>>{{R"({"photons": 10})", "accuracy.reference.photons"},
                                                        {R"({"seeds": 1})", "accuracy.reference.seeds"},
                                                        {R"({"seeds": 4, "photons": 100000})", "not both or neither"},
                                                        {R"({})", "not both or neither"}}) {
    INFO(reference);
    test::write_file(
        dir + "/r.json",
        scenario_json("ref_input", test::source_path("scenarios/scenes/cornell_box.json"), 4,
                      R"("accuracy": {"reference": )" + reference + R"(, "points": {"corner": [100, 0.01, 100],
    "edge_u": [350, 0, 0], "edge_v": [0, 0, 350], "count": [2, 2], "normal": [0, 1, 0]}})"));
    const auto v = test::run_command(test::gisim_binary() + " validate " + dir + "/r.json");
    CHECK(v.exit_code == 2);
    CHECK_THAT(v.output, Catch::Contains(expected));
  }
}

TEST_CASE(
    "query and render refuse a radius that is not a length, a points row of seven columns, a map with a "
    "non-finite hit and a render too large for memory") {
  const std::string dir = test::scratch_directory("acc_map_input");
  const std::string scene = test::source_path("scenarios/scenes/analytic_point_plane.json");
  const std::vector<Hit> hits = trace_whole_scene_map(load_scene(scene), 2000, 1, 0, 2);
  REQUIRE(hits.size() > 100u);
  write_photon_map(hits, dir + "/map.hits", 2000);
  test::write_file(dir + "/points.csv", "x,y,z,nx,ny,nz\n0,0,0,0,1,0\n");
  const std::string g = test::gisim_binary();
  const std::string query = g + " query " + dir + "/map.hits --points ";
  REQUIRE(test::run_command(query + dir + "/points.csv --radius 0.5").exit_code == 0);
  for (const char* radius : {"0", "-1", "nan", "inf"}) {
    INFO("--radius " << radius);
    const auto r = test::run_command(query + dir + "/points.csv --radius " + radius);
    INFO(r.output);
    CHECK((r.exit_code == 2 || r.exit_code == 64));
    CHECK(r.output.find("--radius") != std::string::npos);
    CHECK(r.output.find("fixed_k") == std::string::npos);  // never the k-NN estimate in its place
  }
  test::write_file(dir + "/seven.csv", "x,y,z,nx,ny,nz\n0,0,0,0,1,0,7\n");
  auto r = test::run_command(query + dir + "/seven.csv");
  INFO(r.output);
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("seven.csv: line 2: expected six finite numbers") != std::string::npos);

  std::vector<Hit> bad = hits;
  bad[7].position.y = std::numeric_limits<float>::quiet_NaN();
  write_photon_map(bad, dir + "/nan.hits", 2000);
  r = test::run_command(g + " query " + dir + "/nan.hits --points " + dir + "/points.csv");
  INFO(r.output);
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("nan.hits: hit") != std::string::npos);
  CHECK(r.output.find("non-finite position") != std::string::npos);
  r = test::run_command(g + " render " + dir + "/nan.hits --scene " + scene + " --out " + dir + "/nan.png");
  CHECK(r.exit_code == 2);
  CHECK_FALSE(std::filesystem::exists(dir + "/nan.png"));

  // 2^31 photons: tens of GiB of hits, refused from a sample before any tracing.
  test::write_file(dir + "/s.json", scenario_json("render_big", scene, 2, R"("outputs": {})"));
  r = test::run_command("timeout 60 " + g + " render " + dir + "/s.json --photons 2147483648 --out " + dir +
                        "/big.png");
  INFO(r.output);
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("--photons: 2147483648 photons make about") != std::string::npos);
  CHECK(r.output.find("more than this machine's memory of") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir + "/big.png"));
}

namespace {

// A PNG's width and height from its IHDR chunk (bytes 16-23, big-endian).
std::pair<int, int> png_size(const std::string& path) {
  const std::string png = test::read_file(path);
  REQUIRE(png.size() > 24u);
  REQUIRE(png.compare(1, 3, "PNG") == 0);
  auto be32 = [&](std::size_t at) {
    int v = 0;
    for (std::size_t i = at; i < at + 4; ++i) v = v * 256 + int(static_cast<unsigned char>(png[i]));
    return v;
  };
  return {be32(16), be32(20)};
}

struct PfmFile {
  std::string kind;  // "PF" (RGB) or "Pf" (grey)
  int width = 0, height = 0;
  double scale = 0;  // negative: little-endian floats
  std::size_t header_bytes = 0, file_bytes = 0;
};

PfmFile read_pfm_header(const std::string& path) {
  const std::string data = test::read_file(path);
  std::istringstream in(data);
  PfmFile f;
  in >> f.kind >> f.width >> f.height >> f.scale;
  in.get();  // the one white-space byte that ends the header
  REQUIRE(in);
  f.header_bytes = std::size_t(in.tellg());
  f.file_bytes = data.size();
  return f;
}

}  // namespace

TEST_CASE("render honours --width and --height and writes a PFM of the same size beside the PNG") {
  const std::string dir = test::scratch_directory("acc_render_size");
  const std::string scene = test::source_path("scenarios/scenes/analytic_point_plane.json");
  write_photon_map(trace_whole_scene_map(load_scene(scene), 2000, 1, 0, 2), dir + "/map.hits", 2000);
  const std::string render = test::gisim_binary() + " render " + dir + "/map.hits --scene " + scene;
  for (const bool irradiance : {false, true}) {
    INFO((irradiance ? "--irradiance" : "radiance"));
    const std::string png = dir + (irradiance ? "/irr.png" : "/rad.png");
    const auto r =
        test::run_command(render + " --width 40 --height 24 --k 10 --out " + png + (irradiance ? " --irradiance" : ""));
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    CHECK(r.output.find("40x24 pixels") != std::string::npos);
    const std::string pfm = dir + (irradiance ? "/irr.pfm" : "/rad.pfm");
    REQUIRE(std::filesystem::exists(pfm));
    CHECK_FALSE(std::filesystem::exists(png + ".partial"));
    CHECK_FALSE(std::filesystem::exists(pfm + ".partial"));
    // The PFM is the image itself, bar or not: 40 x 24 RGB floats, little-endian.
    const PfmFile h = read_pfm_header(pfm);
    CHECK((h.kind == "PF" || h.kind == "Pf"));
    CHECK(h.width == 40);
    CHECK(h.height == 24);
    CHECK(h.scale < 0);
    const std::size_t channels = h.kind == "PF" ? 3 : 1;
    CHECK(h.file_bytes == h.header_bytes + 40u * 24u * channels * sizeof(float));
    // The PNG: the image alone, or with the colour bar to its right (and its caption below).
    const auto [w, ht] = png_size(png);
    if (irradiance) {
      CHECK(w > 40);
      CHECK(ht >= 24);
      CHECK(r.output.find("colour bar") != std::string::npos);
    } else {
      CHECK(w == 40);
      CHECK(ht == 24);
      CHECK(r.output.find("colour bar") == std::string::npos);
    }
  }
  // Without --width/--height the image has the scene camera's size.
  const auto d = test::run_command(render + " --k 10 --out " + dir + "/default.png");
  INFO(d.output);
  REQUIRE(d.exit_code == 0);
  const Scene s = load_scene(scene);
  CHECK(png_size(dir + "/default.png") == std::pair<int, int>(s.camera.width, s.camera.height));
  // Sizes outside 1 to 8192 are usage errors (exit 64) naming the option, and nothing is written.
  for (const char* bad : {"--width 0", "--width 9000", "--height 0", "--height 9000", "--width -3"}) {
    INFO(bad);
    const auto b = test::run_command(render + " " + bad + " --out " + dir + "/bad.png");
    INFO(b.output);
    CHECK(b.exit_code == 64);
    CHECK(b.output.find(std::string(bad).substr(0, std::string(bad).find(' '))) != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(dir + "/bad.png"));
    CHECK_FALSE(std::filesystem::exists(dir + "/bad.pfm"));
  }
}

TEST_CASE("query where every photon lies on one point says the irradiance there is unbounded, never 0") {
  // What a 1e-9 degree spot light 1 m over a plane makes: 10,000 hits on one point.
  const std::string dir = test::scratch_directory("acc_coincident");
  Hit h;
  h.position = Vec3{0, 0, 0};
  h.incoming = Vec3{0, -1, 0};
  h.normal = Vec3{0, 1, 0};
  h.power = Vec3{0.01f, 0.01f, 0.01f};
  write_photon_map(std::vector<Hit>(10000, h), dir + "/spot.hits", 10000);
  test::write_file(dir + "/points.csv", "x,y,z,nx,ny,nz\n0,0,0,0,1,0\n0.1,0,0,0,1,0\n");
  for (const char* k : {"3", "50", "10000"}) {
    INFO("--k " << k);
    const auto r = test::run_command(test::gisim_binary() + " query " + dir + "/spot.hits --points " + dir +
                                     "/points.csv --k " + k);
    INFO(r.output);
    CHECK(r.exit_code == 0);
    const auto rows = csv_table(r.output.substr(r.output.find("x,y,z")));
    REQUIRE(rows.size() >= 2u);
    CHECK(rows.at(0).at("irradiance_r") == "inf");
    CHECK(rows.at(0).at("radius") == "0");
    CHECK(std::isfinite(std::stod(rows.at(1).at("irradiance_r"))));  // 0.1 away: all of them within 0.1
    CHECK(std::stod(rows.at(1).at("irradiance_r")) > 0);
    CHECK(r.output.find("at 1 of 2 points every photon gathered lies on the point itself") != std::string::npos);
  }
}
