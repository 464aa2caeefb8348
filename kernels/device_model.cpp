#include "device_model.hpp"

#include "json_reader.hpp"

#include <fstream>
#include <stdexcept>

namespace gisim::kernels {

namespace {

constexpr double kMinRate = 1e-3, kMaxRate = 1e18;

struct Figure {
  double value;
  std::string unit;
};

Figure read_figure(const JsonObjectReader& parent, const std::string& key, const char* unit, double lo = kMinRate,
                   double hi = kMaxRate) {
  const JsonObjectReader f = parent.object(key);
  Figure out{f.number("value", lo, hi), f.string("unit")};
  if (out.unit != unit) f.fail("unit", "is \"" + out.unit + "\"; expected \"" + unit + "\"");
  f.finish();
  return out;
}

struct Rates {
  Figure emit, bin, bin_nodes, bounce, bounce_nodes, lbvh;
};

Rates read_rates(const JsonObjectReader& r) {
  Rates x{read_figure(r, "emit_photons_per_s", "photons/s"),
          read_figure(r, "bin_photons_per_s", "photons/s"),
          read_figure(r, "bin_kd_nodes_per_s", "nodes/s"),
          read_figure(r, "bounce_photons_per_s", "photons/s"),
          read_figure(r, "bounce_bvh_nodes_per_s", "nodes/s"),
          read_figure(r, "lbvh_build_primitives_per_s", "primitives/s")};
  read_figure(r, "lbvh_build_s", "s", 1e-12, 1e6);  // the same measurement as a time (read, not used)
  r.finish();
  return x;
}

struct SceneFigures {
  std::string name;
  std::int64_t primitives = 0, photons = 0;
  bool has_gpu = false;
  Rates gpu, twin, plain;
};

DeviceParameter param(double v, const char* unit, const std::string& origin) {
  return DeviceParameter{v, unit, origin};
}

nlohmann::json param_json(const DeviceParameter& p) {
  return nlohmann::json{{"value", p.value}, {"unit", p.unit}, {"origin", p.origin}};
}

}  // namespace

DeviceModel device_model_from_figures(const std::string& path, const std::string& source,
                                      const std::string& photon_scene_name) {
  if (source != "gpu" && source != "cpu_twin")
    throw std::invalid_argument("device model source \"" + source + "\" is not one of \"gpu\", \"cpu_twin\"");
  const nlohmann::json doc = load_json_file(path);
  const JsonObjectReader root(doc, path, "");
  root.choice("schema", {"gisim-kernel-figures/1"});
  const std::string device = root.string("device");
  const std::string host = root.string("host");
  const std::string date = root.string("date");
  root.choice("clock", {"wall"});
  root.string_or("notes", "");
  Figure latency{0, "s"}, h2d{0, "B/s"}, d2h{0, "B/s"};
  const auto link = root.optional_object("link");
  if (link) {
    latency = read_figure(*link, "kernel_launch_latency_s", "s", 1e-9, 1.0);
    h2d = read_figure(*link, "h2d_bandwidth_Bps", "B/s");
    d2h = read_figure(*link, "d2h_bandwidth_Bps", "B/s");
    link->finish();
  }
  std::vector<SceneFigures> scenes;
  for (const JsonObjectReader& s : root.object_list("scenes")) {
    SceneFigures f;
    f.name = s.string("name");
    f.primitives = s.integer("triangles", 0, INT64_MAX) + s.integer("spheres", 0, INT64_MAX);
    f.photons = s.integer("photons", 1, INT64_MAX);
    s.integer("max_bounces", 1, 1 << 16);
    s.integer("leaves", 1, INT64_MAX);
    const JsonObjectReader r = s.object("results");
    if (r.has("gpu")) {
      f.has_gpu = true;
      f.gpu = read_rates(r.object("gpu"));
    }
    f.twin = read_rates(r.object("cpu_twin"));
    f.plain = read_rates(r.object("plain_core"));
    r.finish();
    const JsonObjectReader t = s.object("twin_over_plain_time");
    for (const char* k : {"emit", "bin", "bounce", "lbvh"}) t.number(k, 0.0, 1e6);
    t.finish();
    s.finish();
    scenes.push_back(f);
  }
  root.finish();
  if (scenes.empty()) root.fail("scenes", "expected at least one scene");
  // Per-photon rates from the named scene (default: the Cornell box with spheres, or the first
  // scene); LBVH build rate from the scene with the most primitives.
  const std::string wanted = photon_scene_name.empty() ? "cornell_mirror_glass" : photon_scene_name;
  const SceneFigures* photon_scene = photon_scene_name.empty() ? &scenes.front() : nullptr;
  const SceneFigures* build_scene = &scenes.front();
  std::string names;
  for (const SceneFigures& s : scenes) {
    if (s.name == wanted) photon_scene = &s;
    if (s.primitives > build_scene->primitives) build_scene = &s;
    names += (names.empty() ? "\"" : ", \"") + s.name + "\"";
  }
  if (!photon_scene) root.fail("scenes", "has no scene named \"" + photon_scene_name + "\"; allowed: " + names);
  const bool gpu = source == "gpu";
  if (gpu && (!link || !photon_scene->has_gpu || !build_scene->has_gpu))
    root.fail(link ? "scenes" : "link", "no GPU figures in this file (device \"" + device +
                                            "\"): it was written without a CUDA device; use source cpu_twin");
  const Rates& p = gpu ? photon_scene->gpu : photon_scene->twin;
  const Rates& b = gpu ? build_scene->gpu : build_scene->twin;
  const std::string who = std::string("measured by bench_kernels") + (gpu ? " in tests/gpu/check.sh" : "") +
                          " with the " + std::string(gpu ? "CUDA kernels" : "CPU twin, one core") + " on " +
                          (gpu ? device : host) + " " + date;
  const std::string on_photons =
      who + ", scene " + photon_scene->name + ", " + std::to_string(photon_scene->photons) + " photons";
  const std::string on_build =
      who + ", scene " + build_scene->name + ", " + std::to_string(build_scene->primitives) + " primitives";
  DeviceModel m;
  m.kind = gpu ? "gpu" : "cpu_core";
  m.name = gpu ? device : "one core of " + host;
  m.description = "Calibrated by gisim calibrate-device from " + path + " (wall clock, medians). " +
                  (gpu ? std::string("Kernel-only throughputs; PCIe copies are charged separately through the link "
                                     "bandwidths.")
                       : std::string("One CPU core running the CPU twins of the kernels; no launch, no copies."));
  m.kernel_launch_latency_s = gpu ? param(latency.value, "s", who + ", back-to-back empty kernel launches")
                                  : param(0, "s", "not applicable: the CPU twin is a function call");
  m.emit_photons_per_s = param(p.emit.value, "photons/s", on_photons);
  m.bin_photons_per_s = param(p.bin.value, "photons/s", on_photons);
  m.bin_kd_nodes_per_s = param(p.bin_nodes.value, "nodes/s", on_photons);
  m.bounce_photons_per_s = param(p.bounce.value, "photons/s", on_photons + " (whole-scene bounce, all interactions)");
  m.bounce_bvh_nodes_per_s = param(p.bounce_nodes.value, "nodes/s", on_photons);
  m.lbvh_build_primitives_per_s = param(b.lbvh.value, "primitives/s", on_build);
  m.h2d_bandwidth_Bps = gpu ? param(h2d.value, "B/s", who + ", pinned cudaMemcpy")
                            : param(0, "B/s", "not applicable: data stays in host memory (0 = no transfer charged)");
  m.d2h_bandwidth_Bps = gpu ? param(d2h.value, "B/s", who + ", pinned cudaMemcpy")
                            : param(0, "B/s", "not applicable: data stays in host memory (0 = no transfer charged)");
  return m;
}

nlohmann::json device_model_json(const DeviceModel& m) {
  nlohmann::json params = nlohmann::json::object();
  params["kernel_launch_latency_s"] = param_json(m.kernel_launch_latency_s);
  params["emit_photons_per_s"] = param_json(m.emit_photons_per_s);
  params["bin_photons_per_s"] = param_json(m.bin_photons_per_s);
  params["bin_kd_nodes_per_s"] = param_json(m.bin_kd_nodes_per_s);
  params["bounce_photons_per_s"] = param_json(m.bounce_photons_per_s);
  params["bounce_bvh_nodes_per_s"] = param_json(m.bounce_bvh_nodes_per_s);
  params["lbvh_build_primitives_per_s"] = param_json(m.lbvh_build_primitives_per_s);
  params["h2d_bandwidth_Bps"] = param_json(m.h2d_bandwidth_Bps);
  params["d2h_bandwidth_Bps"] = param_json(m.d2h_bandwidth_Bps);
  return nlohmann::json{{"kind", m.kind}, {"name", m.name}, {"description", m.description}, {"parameters", params}};
}

void write_device_model(const DeviceModel& m, const std::string& path) {
  const nlohmann::json doc = device_model_json(m);
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write the device model");
  out << doc.dump(2) << "\n";
  if (!out) throw std::runtime_error(path + ": error while writing the device model");
}

DeviceModel load_device_model(const std::string& path) {
  const nlohmann::json doc = load_json_file(path);
  return device_model_from_json(JsonObjectReader(doc, path, ""));
}

DeviceModel device_model_from_json(const JsonObjectReader& root) {
  DeviceModel m;
  m.kind = root.choice("kind", {"gpu", "cpu_core"});
  m.name = root.string("name");
  m.description = root.string_or("description", "");
  const JsonObjectReader p = root.object("parameters");
  auto rd = [&](const char* key, const char* unit, double lo, double hi = kMaxRate) {
    const JsonObjectReader f = p.object(key);
    DeviceParameter d{f.number("value", lo, hi), f.string("unit"), f.string("origin")};
    if (d.unit != unit) f.fail("unit", "is \"" + d.unit + "\"; expected \"" + unit + "\"");
    if (d.origin.empty()) f.fail("origin", "must say where the value comes from");
    f.finish();
    return d;
  };
  const bool cpu = m.kind == "cpu_core";
  m.kernel_launch_latency_s = rd("kernel_launch_latency_s", "s", cpu ? 0.0 : 1e-9, 1.0);
  m.emit_photons_per_s = rd("emit_photons_per_s", "photons/s", kMinRate);
  m.bin_photons_per_s = rd("bin_photons_per_s", "photons/s", kMinRate);
  m.bin_kd_nodes_per_s = rd("bin_kd_nodes_per_s", "nodes/s", kMinRate);
  m.bounce_photons_per_s = rd("bounce_photons_per_s", "photons/s", kMinRate);
  m.bounce_bvh_nodes_per_s = rd("bounce_bvh_nodes_per_s", "nodes/s", kMinRate);
  m.lbvh_build_primitives_per_s = rd("lbvh_build_primitives_per_s", "primitives/s", kMinRate);
  m.h2d_bandwidth_Bps = rd("h2d_bandwidth_Bps", "B/s", cpu ? 0.0 : kMinRate);
  m.d2h_bandwidth_Bps = rd("d2h_bandwidth_Bps", "B/s", cpu ? 0.0 : kMinRate);
  p.finish();
  root.finish();
  return m;
}

DeviceModel calibrate_device(const std::string& figures_path, const std::string& model_path, const std::string& source,
                             const std::string& photon_scene) {
  const DeviceModel m = device_model_from_figures(figures_path, source, photon_scene);
  write_device_model(m, model_path);
  return m;
}

}  // namespace gisim::kernels
