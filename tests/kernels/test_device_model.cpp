// Figures JSON -> device model JSON (gisim calibrate-device), strict input, and the shipped models.
#include "device_model.hpp"
#include "json_reader.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <string>

using namespace gisim;
using namespace gisim::kernels;

namespace {

nlohmann::json fig(double v, const char* unit) { return {{"value", v}, {"unit", unit}}; }

nlohmann::json rates(double scale) {
  return {{"emit_photons_per_s", fig(1e9 * scale, "photons/s")},
          {"bin_photons_per_s", fig(5e8 * scale, "photons/s")},
          {"bin_kd_nodes_per_s", fig(4e9 * scale, "nodes/s")},
          {"bounce_photons_per_s", fig(1e8 * scale, "photons/s")},
          {"bounce_bvh_nodes_per_s", fig(3e9 * scale, "nodes/s")},
          {"lbvh_build_primitives_per_s", fig(2e8 * scale, "primitives/s")},
          {"lbvh_build_s", fig(5e-3 / scale, "s")}};
}

nlohmann::json good_figures(bool with_gpu) {
  nlohmann::json cornell = {{"name", "cornell_mirror_glass"},
                            {"triangles", 10},
                            {"spheres", 2},
                            {"photons", 1000000},
                            {"max_bounces", 8},
                            {"leaves", 16},
                            {"results", {{"cpu_twin", rates(0.01)}, {"plain_core", rates(0.0105)}}},
                            {"twin_over_plain_time", {{"emit", 1.0}, {"bin", 0.9}, {"bounce", 1.02}, {"lbvh", 1.0}}}};
  nlohmann::json big = cornell;
  big["name"] = "tessellated_sphere_1000000";
  big["triangles"] = 1000000;
  big["spheres"] = 0;
  if (with_gpu) {
    cornell["results"]["gpu"] = rates(1.0);
    big["results"]["gpu"] = rates(0.5);
  }
  nlohmann::json doc = {{"schema", "gisim-kernel-figures/1"},
                        {"device", with_gpu ? "NVIDIA H100 80GB HBM3" : "none"},
                        {"host", "Test CPU"},
                        {"date", "2026-12-14T18:00:00Z"},
                        {"clock", "wall"},
                        {"notes", "test"},
                        {"scenes", {cornell, big}}};
  if (with_gpu)
    doc["link"] = {{"kernel_launch_latency_s", fig(2.5e-6, "s")},
                   {"h2d_bandwidth_Bps", fig(2.4e10, "B/s")},
                   {"d2h_bandwidth_Bps", fig(2.6e10, "B/s")}};
  return doc;
}

std::string write_tmp(const std::string& name, const std::string& text) {
  const std::string path = std::string(GISIM_BINARY_DIR) + "/" + name;
  std::ofstream(path) << text;
  return path;
}

std::string write_tmp(const std::string& name, const nlohmann::json& doc) { return write_tmp(name, doc.dump(1)); }

}  // namespace

TEST_CASE("device model: a good GPU figures file converts, and the model reads back") {
  const std::string in = write_tmp("dm_good.json", good_figures(true));
  const std::string out = std::string(GISIM_BINARY_DIR) + "/dm_good_model.json";
  const DeviceModel m = calibrate_device(in, out);
  CHECK(m.kind == "gpu");
  CHECK(m.name == "NVIDIA H100 80GB HBM3");
  CHECK(m.kernel_launch_latency_s.value == 2.5e-6);
  CHECK(m.h2d_bandwidth_Bps.value == 2.4e10);
  CHECK(m.d2h_bandwidth_Bps.value == 2.6e10);
  CHECK(m.emit_photons_per_s.value == 1e9);  // from the Cornell box
  CHECK(m.bounce_bvh_nodes_per_s.value == 3e9);
  CHECK(m.lbvh_build_primitives_per_s.value == 1e8);  // from the scene with the most primitives
  CHECK_THAT(m.bounce_photons_per_s.origin, Catch::Contains("measured by bench_kernels in tests/gpu/check.sh") &&
                                                Catch::Contains("NVIDIA H100 80GB HBM3") &&
                                                Catch::Contains("2026-12-14"));
  const DeviceModel back = load_device_model(out);
  CHECK(back.kind == "gpu");
  CHECK(back.bin_photons_per_s.value == m.bin_photons_per_s.value);
  CHECK(back.bin_kd_nodes_per_s.unit == "nodes/s");
  CHECK(back.lbvh_build_primitives_per_s.origin == m.lbvh_build_primitives_per_s.origin);
}

TEST_CASE("device model: a CPU-only figures file gives a cpu_core model, and refuses to pose as a GPU") {
  const std::string in = write_tmp("dm_cpu.json", good_figures(false));
  const std::string out = std::string(GISIM_BINARY_DIR) + "/dm_cpu_model.json";
  const DeviceModel m = calibrate_device(in, out, "cpu_twin");
  CHECK(m.kind == "cpu_core");
  CHECK(m.kernel_launch_latency_s.value == 0.0);
  CHECK(m.emit_photons_per_s.value == 1e7);
  CHECK(load_device_model(out).kind == "cpu_core");
  CHECK_THROWS_WITH(calibrate_device(in, out, "gpu"),
                    Catch::Contains("dm_cpu.json") && Catch::Contains("no GPU figures"));
  CHECK_THROWS_AS(calibrate_device(in, out, "tpu"), std::invalid_argument);
}

TEST_CASE(
    "device model: --photon-scene takes the per-photon rates of the named scene, and refuses a name the file lacks") {
  nlohmann::json doc = good_figures(false);
  nlohmann::json box = doc["scenes"][0];
  box["name"] = "cornell_box";
  box["spheres"] = 0;
  box["results"]["cpu_twin"] = rates(0.03);
  doc["scenes"].push_back(box);
  const std::string in = write_tmp("dm_scenes.json", doc);
  const std::string out = std::string(GISIM_BINARY_DIR) + "/dm_scenes_model.json";
  CHECK(calibrate_device(in, out, "cpu_twin").bounce_bvh_nodes_per_s.value == Approx(3e9 * 0.01));
  const DeviceModel m = calibrate_device(in, out, "cpu_twin", "cornell_box");
  CHECK(m.bounce_bvh_nodes_per_s.value == Approx(3e9 * 0.03));
  CHECK(m.emit_photons_per_s.value == Approx(1e9 * 0.03));
  CHECK_THAT(m.bounce_bvh_nodes_per_s.origin, Catch::Contains("scene cornell_box"));
  // The LBVH build rate still comes from the scene with the most primitives.
  CHECK(m.lbvh_build_primitives_per_s.value == Approx(2e8 * 0.01));
  CHECK_THROWS_AS(calibrate_device(in, out, "cpu_twin", "sponza"), InputError);
  CHECK_THROWS_WITH(
      calibrate_device(in, out, "cpu_twin", "sponza"),
      Catch::Contains("dm_scenes.json") && Catch::Contains("scenes") && Catch::Contains("\"sponza\"") &&
          Catch::Contains("allowed: \"cornell_mirror_glass\", \"tessellated_sphere_1000000\", \"cornell_box\""));
}

TEST_CASE("device model: bad figures files fail naming the file, the key and what is allowed") {
  const std::string out = std::string(GISIM_BINARY_DIR) + "/dm_bad_model.json";
  SECTION("malformed JSON") {
    const std::string in = write_tmp("dm_malformed.json", std::string("{\"schema\": \"gisim-kernel-figures/1\", "));
    CHECK_THROWS_AS(calibrate_device(in, out), InputError);
    CHECK_THROWS_WITH(calibrate_device(in, out),
                      Catch::Contains("dm_malformed.json") && Catch::Contains("malformed JSON"));
  }
  SECTION("missing file") {
    CHECK_THROWS_WITH(calibrate_device(std::string(GISIM_BINARY_DIR) + "/no_such_figures.json", out),
                      Catch::Contains("no_such_figures.json") && Catch::Contains("cannot open"));
  }
  SECTION("missing key") {
    nlohmann::json d = good_figures(true);
    d["link"].erase("h2d_bandwidth_Bps");
    const std::string in = write_tmp("dm_missing.json", d);
    CHECK_THROWS_WITH(calibrate_device(in, out), Catch::Contains("dm_missing.json") &&
                                                     Catch::Contains("link.h2d_bandwidth_Bps") &&
                                                     Catch::Contains("required key is missing"));
  }
  SECTION("negative throughput") {
    nlohmann::json d = good_figures(true);
    d["scenes"][0]["results"]["gpu"]["bounce_photons_per_s"]["value"] = -5.0;
    const std::string in = write_tmp("dm_negative.json", d);
    CHECK_THROWS_WITH(calibrate_device(in, out), Catch::Contains("dm_negative.json") &&
                                                     Catch::Contains("bounce_photons_per_s.value") &&
                                                     Catch::Contains("out of range"));
  }
  SECTION("unknown key") {
    nlohmann::json d = good_figures(true);
    d["scenes"][1]["results"]["cpu_twin"]["warp_speed"] = fig(1.0, "c");
    const std::string in = write_tmp("dm_unknown.json", d);
    CHECK_THROWS_WITH(calibrate_device(in, out), Catch::Contains("dm_unknown.json") && Catch::Contains("warp_speed") &&
                                                     Catch::Contains("unknown key"));
  }
  SECTION("wrong unit, wrong clock, no scenes") {
    nlohmann::json d = good_figures(true);
    d["link"]["kernel_launch_latency_s"]["unit"] = "ms";
    CHECK_THROWS_WITH(calibrate_device(write_tmp("dm_unit.json", d), out),
                      Catch::Contains("kernel_launch_latency_s.unit") && Catch::Contains("\"s\""));
    d = good_figures(true);
    d["clock"] = "simulated";
    CHECK_THROWS_WITH(calibrate_device(write_tmp("dm_clock.json", d), out), Catch::Contains("clock"));
    d = good_figures(true);
    d["scenes"] = nlohmann::json::array();
    CHECK_THROWS_WITH(calibrate_device(write_tmp("dm_noscenes.json", d), out), Catch::Contains("scenes"));
  }
}

TEST_CASE("device model: the shipped models in platforms/devices read strictly, with every origin stated") {
  for (const char* f : {"gtx680.json", "h100.json", "cpu_core.json"}) {
    INFO(f);
    const DeviceModel m = load_device_model(std::string(GISIM_SOURCE_DIR) + "/platforms/devices/" + f);
    CHECK_FALSE(m.name.empty());
    CHECK(m.bounce_photons_per_s.value > 0);
    CHECK_FALSE(m.bounce_photons_per_s.origin.empty());
  }
  const DeviceModel h100 = load_device_model(std::string(GISIM_SOURCE_DIR) + "/platforms/devices/h100.json");
  CHECK_THAT(h100.emit_photons_per_s.origin, Catch::Contains("not measured"));
  // A model with a negative bandwidth or an unknown parameter is refused.
  nlohmann::json d =
      nlohmann::json::parse(std::ifstream(std::string(GISIM_SOURCE_DIR) + "/platforms/devices/h100.json"));
  d["parameters"]["h2d_bandwidth_Bps"]["value"] = -1;
  CHECK_THROWS_WITH(load_device_model(write_tmp("dm_model_neg.json", d)), Catch::Contains("h2d_bandwidth_Bps.value"));
  d = nlohmann::json::parse(std::ifstream(std::string(GISIM_SOURCE_DIR) + "/platforms/devices/h100.json"));
  d["parameters"]["tensor_cores"] = {{"value", 1}, {"unit", "x"}, {"origin", "?"}};
  CHECK_THROWS_WITH(load_device_model(write_tmp("dm_model_unknown.json", d)), Catch::Contains("tensor_cores"));
}
