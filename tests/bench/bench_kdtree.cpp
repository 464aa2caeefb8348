// Benchmark (not a test): SAH k-d partition build time, wall seconds (std::chrono::steady_clock), one
// thread (the build is single-threaded). Geometry: a UV-tessellated unit sphere with about N
// triangles (closed surface, like the Embree figures in notes/photon-core.md). For each N it reports
// the median of several repetitions for two leaf counts: 64 (a partition for 64 slaves, the use in
// the frame cycle) and N/8 (a full-depth tree, the worst case for the build; with exact triangle
// clipping of straddlers, the default, and with box-only clipping), and the ratio
// time / (N log2 N) in nanoseconds, which stays flat for an O(N log N) build.
//
// Then it times master binning (first_leaf) of 1M random rays through partitions of the largest sphere.
//
// Usage: bench_kdtree [max_triangles=1000000] [repetitions=5]
#include "kdtree.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

using namespace gisim;

namespace {

Scene tessellated_sphere(std::size_t target_triangles) {
  // stacks * slices * 2 triangles (the pole rows give zero-area triangles, which the build drops).
  const int slices = std::max(4, int(std::lround(std::sqrt(double(target_triangles)))));
  const int stacks = std::max(2, int(target_triangles / (2 * std::size_t(slices))));
  Scene s;
  s.materials.push_back(Material{});
  auto point = [&](int i, int j) {
    const double th = M_PI * i / stacks, ph = 2 * M_PI * j / slices;
    return Vec3{float(std::sin(th) * std::cos(ph)), float(std::cos(th)), float(std::sin(th) * std::sin(ph))};
  };
  for (int i = 0; i < stacks; ++i)
    for (int j = 0; j < slices; ++j) {
      const Vec3 a = point(i, j), b = point(i + 1, j), c = point(i + 1, j + 1), d = point(i, j + 1);
      s.triangles.push_back(Triangle{a, b, c, 0});
      s.triangles.push_back(Triangle{a, c, d, 0});
    }
  return s;
}

double seconds_of_build(const Scene& s, std::uint32_t leaves, bool clip, Partition* keep) {
  PartitionOptions o;
  o.leaf_count = leaves;
  o.exact_triangle_clipping = clip;
  const auto t0 = std::chrono::steady_clock::now();
  Partition p = build_partition(s, o);
  const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (keep) *keep = std::move(p);
  return dt;
}

}  // namespace

int main(int argc, char** argv) {
  const std::size_t max_n = argc > 1 ? std::size_t(std::atoll(argv[1])) : 1000000;
  const int reps = argc > 2 ? std::atoi(argv[2]) : 5;
  std::printf("# k-d partition build, binned SAH (32 bins), one thread, wall seconds (steady_clock), median of %d\n",
              reps);
  std::printf("# %10s %8s %5s %12s %14s %12s %10s %8s\n", "triangles", "leaves", "clip", "median_s", "ns/(N log2 N)",
              "references", "straddle%", "depth");
  for (std::size_t n = 1000; n <= max_n; n *= 10) {
    const Scene s = tessellated_sphere(n);
    const std::size_t tris = s.triangles.size();
    const std::uint32_t full = std::uint32_t(std::max<std::size_t>(tris / 8, 1));
    const std::pair<std::uint32_t, bool> configs[] = {{64u, true}, {full, true}, {full, false}};
    for (const auto& [leaves, clip] : configs) {
      std::vector<double> t;
      Partition p;
      for (int r = 0; r < reps; ++r) t.push_back(seconds_of_build(s, leaves, clip, r == 0 ? &p : nullptr));
      std::sort(t.begin(), t.end());
      const double med = t[t.size() / 2];
      std::printf("  %10zu %8u %5s %12.4f %14.2f %12zu %10.1f %8zu\n", tris, leaves, clip ? "exact" : "box", med,
                  med * 1e9 / (double(tris) * std::log2(double(tris))), p.report.total_references,
                  100.0 * double(p.report.straddling_references) / double(p.report.valid_primitives),
                  p.report.max_depth);
      std::fflush(stdout);
    }
  }
  // Master binning throughput on the 1M (or largest) sphere: rays from inside in random directions.
  {
    const Scene s = tessellated_sphere(max_n);
    std::printf("# binning: first_leaf for 1M random rays from inside the sphere, wall seconds, median of %d\n", reps);
    std::printf("# %10s %8s %12s %12s %14s\n", "triangles", "leaves", "median_s", "Mrays/s", "nodes/ray");
    std::vector<Ray> rays;
    std::uint64_t state = 12345;
    auto uni = [&] {  // xorshift64*, deterministic
      state ^= state >> 12;
      state ^= state << 25;
      state ^= state >> 27;
      return float((state * 2685821657736338717ull) >> 40) * 0x1p-24f;
    };
    for (int i = 0; i < 1000000; ++i) {
      const Vec3 o{uni() - 0.5f, uni() - 0.5f, uni() - 0.5f};
      const float z = 2 * uni() - 1, ph = 2 * float(M_PI) * uni(), r = std::sqrt(std::fmax(0.f, 1 - z * z));
      rays.push_back(Ray{o, Vec3{r * std::cos(ph), r * std::sin(ph), z}});
    }
    for (std::uint32_t leaves : {8u, 64u, 1024u}) {
      const Partition p = build_partition(s, leaves);
      const KdTreeView v = p.view();
      std::vector<double> t;
      WorkCounters wc;
      std::uint64_t sink = 0;
      for (int r = 0; r < reps; ++r) {
        wc = WorkCounters{};
        const auto t0 = std::chrono::steady_clock::now();
        for (const Ray& ray : rays) sink += first_leaf(v, ray, &wc).leaf;
        t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      }
      std::sort(t.begin(), t.end());
      const double med = t[t.size() / 2];
      std::printf("  %10zu %8u %12.4f %12.1f %14.2f   (checksum %llu)\n", s.triangles.size(), leaves, med,
                  rays.size() / med * 1e-6, double(wc.kd_nodes_visited) / rays.size(),
                  (unsigned long long)(sink % 1000));
    }
  }
  return 0;
}
