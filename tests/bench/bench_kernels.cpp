// Throughput of the kernels module: photons emitted, binned and bounced per second and LBVH build
// rate, for the CUDA kernels (when a device is usable), the CPU twins (one core) and the plain core
// functions (one core) in the same run, on the shipped Cornell box with spheres and on a generated
// ~1M-triangle tessellated sphere with a point light inside. Wall clock; medians of repeated runs.
// GPU figures are kernel-only (CUDA events); PCIe copies are measured apart (pinned memory).
// Writes one figures JSON (kernels/device_model.hpp documents it).
// Usage: bench_kernels [--out FILE] [--photons N] [--big-photons N] [--repeats R] [--stacks S]
//                      [--device auto|cuda|cpu] [--scene SCENE.json]
// --scene replaces the Cornell box with spheres as the per-photon scene (named by its file's stem), so
// a device model can be calibrated on the scene it will price (gisim calibrate-device --photon-scene).
#include "../core/test_scenes.hpp"
#include "bench_common.hpp"
#include "bounce.hpp"
#include "device_model.hpp"
#include "dispatch.hpp"
#include "emission.hpp"
#include "kdtree.hpp"
#include "lbvh.hpp"
#include "scene_loader.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

using namespace gisim;
using namespace gisim::kernels;

namespace {

struct Options {
  std::string out = "results/gpu/figures.json";
  std::uint32_t photons = 500000;
  std::uint32_t big_photons = 100000;
  int repeats = 5;
  int stacks = 501;  // 501 x 1000 stacks x slices: 1,000,000 triangles
  std::string device = "auto";
  std::string scene = std::string(GISIM_SOURCE_DIR) + "/scenarios/scenes/cornell_mirror_glass.json";
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double timed(const std::function<void()>& f) {
  const double t0 = bench::wall_seconds();
  f();
  return bench::wall_seconds() - t0;
}

nlohmann::json fig(double v, const char* unit) { return nlohmann::json{{"value", v}, {"unit", unit}}; }

struct Rates {
  double emit_s = 0, bin_s = 0, bounce_s = 0, lbvh_s = 0;
  std::uint64_t kd_nodes = 0, bvh_nodes = 0;
};

nlohmann::json rates_json(const Rates& r, std::uint32_t photons, std::size_t prims) {
  return nlohmann::json{{"emit_photons_per_s", fig(photons / r.emit_s, "photons/s")},
                        {"bin_photons_per_s", fig(photons / r.bin_s, "photons/s")},
                        {"bin_kd_nodes_per_s", fig(r.kd_nodes / r.bin_s, "nodes/s")},
                        {"bounce_photons_per_s", fig(photons / r.bounce_s, "photons/s")},
                        {"bounce_bvh_nodes_per_s", fig(r.bvh_nodes / r.bounce_s, "nodes/s")},
                        {"lbvh_build_primitives_per_s", fig(prims / r.lbvh_s, "primitives/s")},
                        {"lbvh_build_s", fig(r.lbvh_s, "s")}};
}

struct AllRates {
  Rates gpu, twin, plain;
};

// Each operation timed on every variant in turn within one repetition (GPU, twin, plain, GPU, twin,
// plain, ...), so that a slow phase of a shared machine hits all of them alike; medians per variant.
AllRates run_all(const Scene& s, const Partition& part, const LightTable& lt, const WholeScene& w, const SceneView& sv,
                 std::uint32_t photons, int repeats, bool gpu) {
  AllRates r;
  const int variants = gpu ? 3 : 2;  // 0 twin, 1 plain, 2 gpu
  auto backend = [](int v) { return v == 2 ? Backend::Cuda : Backend::CpuTwin; };
  auto rates_of = [&](int v) -> Rates& { return v == 0 ? r.twin : (v == 1 ? r.plain : r.gpu); };
  auto interleave = [&](const std::function<double(int)>& run, double Rates::*field) {
    std::vector<std::vector<double>> t(3);
    for (int rep = 0; rep < repeats; ++rep)
      for (int v = 0; v < variants; ++v) t[v].push_back(run(v));
    for (int v = 0; v < variants; ++v) rates_of(v).*field = median(t[v]);
  };
  KernelTiming kt;
  PhotonStreams emitted;
  std::vector<Photon> plain_emitted;
  WorkCounters c;
  if (gpu) emit_photons(Backend::Cuda, lt, 1, 0, 0, photons, emitted, c, &kt);  // warm-up: context, modules
  interleave(
      [&](int v) {
        if (v == 1) return timed([&] { emit_photons(lt, 1, 0, 0, photons, plain_emitted, c); });
        emit_photons(backend(v), lt, 1, 0, 0, photons, emitted, c, &kt);
        return kt.kernel_s;
      },
      &Rates::emit_s);

  const KdTreeView tree = part.view();
  BinOutput bins;
  std::vector<LeafEntry> leaf(photons);
  interleave(
      [&](int v) {
        WorkCounters k;
        double dt;
        if (v == 1) {
          dt = timed([&] {
            for (std::uint32_t i = 0; i < photons; ++i)
              leaf[i] = first_leaf(tree, Ray{plain_emitted[i].origin, plain_emitted[i].direction}, 0.f, FLT_MAX, &k);
          });
        } else {
          bin_photons(backend(v), tree, emitted, false, bins, k, &kt);
          dt = kt.kernel_s;
        }
        rates_of(v).kd_nodes = k.kd_nodes_visited;
        return dt;
      },
      &Rates::bin_s);

  const BounceParams bp{1, 0, 8};
  const LeafView lv = w.leaf_view();
  BounceOutput bo;
  std::vector<Hit> hits, buf(8);
  std::vector<std::uint8_t> outcome(photons);
  interleave(
      [&](int v) {
        WorkCounters k;
        double dt;
        if (v == 1) {
          std::vector<Photon> ph = plain_emitted;
          hits.clear();
          dt = timed([&] {
            for (std::uint32_t i = 0; i < photons; ++i) {
              const BounceResult br = bounce_photon(ph[i], lv, sv, bp, buf.data(), 8, k);
              outcome[i] = static_cast<std::uint8_t>(br.outcome);
              hits.insert(hits.end(), buf.begin(), buf.begin() + br.hits_written);
            }
          });
        } else {
          PhotonStreams st = emitted;
          bounce_photons(backend(v), w.box, w.bvh, sv, bp, 8, st, bo, k, &kt);
          dt = kt.kernel_s;
        }
        rates_of(v).bvh_nodes = k.bvh_nodes_visited;
        return dt;
      },
      &Rates::bounce_s);

  std::vector<std::uint32_t> ids(s.primitive_count());
  for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = std::uint32_t(i);
  // Small scenes: one CPU build takes microseconds, so time `inner` builds and divide.
  const int inner = std::max<int>(1, int(200000 / std::max<std::size_t>(1, ids.size())));
  interleave(
      [&](int v) {
        if (v == 1)
          return timed([&] {
                   for (int k = 0; k < inner; ++k) {
                     WorkCounters wc;
                     const Lbvh l = gisim::build_lbvh(geometry_view(s), ids, wc);
                   }
                 }) /
                 inner;
        const int m = v == 2 ? 1 : inner;
        double sum = 0;
        for (int k = 0; k < m; ++k) {
          WorkCounters wc;
          const Lbvh l = build_lbvh(backend(v), geometry_view(s), ids, wc, &kt);
          sum += kt.kernel_s;
        }
        return sum / m;
      },
      &Rates::lbvh_s);
  return r;
}

void print_rates(const char* who, const Rates& r, std::uint32_t photons, std::size_t prims) {
  std::printf(
      "  %-10s emit %8.3f Mphotons/s | bin %8.3f Mphotons/s (%7.2f Mnodes/s) | bounce %8.3f Mphotons/s "
      "(%7.2f Mnodes/s) | LBVH build %7.3f Mprims/s\n",
      who, photons / r.emit_s / 1e6, photons / r.bin_s / 1e6, r.kd_nodes / r.bin_s / 1e6, photons / r.bounce_s / 1e6,
      r.bvh_nodes / r.bounce_s / 1e6, prims / r.lbvh_s / 1e6);
  std::printf("  %-10s medians, wall s: emit %.4g, bin %.4g, bounce %.4g, LBVH %.4g\n", "", r.emit_s, r.bin_s,
              r.bounce_s, r.lbvh_s);
}

nlohmann::json run_scene(const std::string& name, const Scene& s, std::uint32_t photons, int repeats, bool gpu) {
  std::printf("== %s: %zu triangles, %zu spheres, %u photons, bounce limit 8, 16 k-d leaves, %d repeats ==\n",
              name.c_str(), s.triangles.size(), s.spheres.size(), photons, repeats);
  std::fflush(stdout);
  const Partition part = build_partition(s, 16);
  const LightTable lt = build_light_table(s.lights, photons);
  WorkCounters wc;
  const WholeScene w = build_whole_scene(s, wc);
  const SceneView sv = w.scene_view(s);
  nlohmann::json results = nlohmann::json::object();
  const AllRates all = run_all(s, part, lt, w, sv, photons, repeats, gpu);
  const Rates& t = all.twin;
  const Rates& p = all.plain;
  if (gpu) {
    print_rates("gpu", all.gpu, photons, s.primitive_count());
    results["gpu"] = rates_json(all.gpu, photons, s.primitive_count());
  }
  print_rates("cpu_twin", t, photons, s.primitive_count());
  print_rates("plain_core", p, photons, s.primitive_count());
  results["cpu_twin"] = rates_json(t, photons, s.primitive_count());
  results["plain_core"] = rates_json(p, photons, s.primitive_count());
  const double re = t.emit_s / p.emit_s, rb = t.bin_s / p.bin_s, rbo = t.bounce_s / p.bounce_s,
               rl = t.lbvh_s / p.lbvh_s;
  std::printf("  twin / plain time (1 core; <= 1.10 wanted): emit %.3f, bin %.3f, bounce %.3f, LBVH %.3f%s\n", re, rb,
              rbo, rl, std::max(std::max(re, rb), std::max(rbo, rl)) > 1.10 ? "  ** over 1.10 **" : "");
  if (t.kd_nodes != p.kd_nodes || t.bvh_nodes != p.bvh_nodes)
    std::printf("  ** twin and plain counted different work (kd %llu vs %llu, bvh %llu vs %llu) **\n",
                (unsigned long long)t.kd_nodes, (unsigned long long)p.kd_nodes, (unsigned long long)t.bvh_nodes,
                (unsigned long long)p.bvh_nodes);
  std::fflush(stdout);
  return nlohmann::json{{"name", name},
                        {"triangles", s.triangles.size()},
                        {"spheres", s.spheres.size()},
                        {"photons", photons},
                        {"max_bounces", 8},
                        {"leaves", part.leaves.size()},
                        {"results", results},
                        {"twin_over_plain_time", {{"emit", re}, {"bin", rb}, {"bounce", rbo}, {"lbvh", rl}}}};
}

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) {
      const auto p = line.find(':');
      return p == std::string::npos ? line : line.substr(p + 2);
    }
  return "unknown CPU";
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "bench_kernels: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--out") o.out = next();
    else if (a == "--photons") o.photons = std::uint32_t(std::stoul(next()));
    else if (a == "--big-photons") o.big_photons = std::uint32_t(std::stoul(next()));
    else if (a == "--repeats") o.repeats = std::max(1, std::stoi(next()));
    else if (a == "--stacks") o.stacks = std::max(4, std::stoi(next()));
    else if (a == "--device") o.device = next();
    else if (a == "--scene") o.scene = next();
    else {
      std::fprintf(stderr, "bench_kernels: unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  try {
    std::string note;
    const Backend b = select_backend(parse_device(o.device), &note);
    if (!note.empty()) std::printf("%s\n", note.c_str());
    const bool gpu = b == Backend::Cuda;
    const CudaProbe probe = probe_cuda();
    std::printf("bench_kernels: GPU %s; CPU %s; wall clock\n", gpu ? probe.device_name.c_str() : "none",
                cpu_model().c_str());
    nlohmann::json doc{{"schema", "gisim-kernel-figures/1"},
                       {"device", gpu ? probe.device_name : std::string("none")},
                       {"host", cpu_model()},
                       {"date", utc_now()},
                       {"clock", "wall"},
                       {"notes", "bench_kernels: medians of " + std::to_string(o.repeats) +
                                     " runs; GPU figures kernel-only (CUDA events), CPU figures one core "
                                     "(steady_clock); link figures pinned cudaMemcpy of 64 MiB"}};
    if (gpu) {
      const LinkFigures lf = measure_cuda_link(std::size_t(64) << 20, 5);
      std::printf("link: H2D %.2f GB/s, D2H %.2f GB/s (pinned, 64 MiB); kernel launch %.2f us (back to back)\n",
                  lf.h2d_Bps / 1e9, lf.d2h_Bps / 1e9, lf.launch_s * 1e6);
      doc["link"] = {{"kernel_launch_latency_s", fig(lf.launch_s, "s")},
                     {"h2d_bandwidth_Bps", fig(lf.h2d_Bps, "B/s")},
                     {"d2h_bandwidth_Bps", fig(lf.d2h_Bps, "B/s")}};
    }
    nlohmann::json scenes = nlohmann::json::array();
    const Scene photon_scene = load_scene(o.scene);
    scenes.push_back(
        run_scene(std::filesystem::path(o.scene).stem().string(), photon_scene, o.photons, o.repeats, gpu));
    Scene big;
    gisim::testing::add_material(big, MaterialKind::Diffuse, {0.8f, 0.8f, 0.8f});
    gisim::testing::add_tessellated_sphere(big, {0, 0, 0}, 1.f, o.stacks, 2 * (o.stacks - 1), 0);
    Light L;
    L.position = {0.1f, -0.2f, 0.05f};
    L.power = {1, 1, 1};
    big.lights.push_back(L);
    scenes.push_back(
        run_scene("tessellated_sphere_" + std::to_string(big.triangles.size()), big, o.big_photons, o.repeats, gpu));
    doc["scenes"] = scenes;
    const auto slash = o.out.find_last_of('/');
    if (slash != std::string::npos) std::system(("mkdir -p '" + o.out.substr(0, slash) + "'").c_str());
    std::ofstream out(o.out);
    if (!out) throw std::runtime_error(o.out + ": cannot write");
    out << doc.dump(2) << "\n";
    std::printf("wrote %s\n", o.out.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_kernels: %s\n", e.what());
    return 1;
  }
}
