// CUDA kernels against their CPU twins (same inputs): integer decisions equal (leaf id, hit primitive,
// outcome, stored or not, tree nodes), floats within a few ulps (CUDA's sinf/cosf/sqrt-free paths
// differ from libm by ulps). Registered with ctest LABEL gpu; without a usable CUDA device main()
// prints "SKIPPED: no CUDA device ..." and exits 77, which ctest shows as skipped (SKIP_RETURN_CODE).
#define CATCH_CONFIG_RUNNER
#include "../core/test_scenes.hpp"
#include "kernel_test_support.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>

using namespace gisim;
using namespace gisim::kernels;
using namespace gisim::kernels::testing;

namespace {
constexpr float kUlps = 8;  // sinf/cosf/sqrtf/normalize chains: a few ulps apart at most

// Within kUlps ulps of the vector's largest component (a small component of a unit direction carries
// the absolute error of the large ones, so per-component ulps would be meaningless there).
bool close(Vec3 a, Vec3 b) {
  const float scale = std::max(max_abs(a), max_abs(b));
  return max_abs(a - b) <= kUlps * FLT_EPSILON * scale;
}
bool close(float a, float b) { return std::fabs(a - b) <= kUlps * FLT_EPSILON * std::max(std::fabs(a), std::fabs(b)); }

bool close_photon(const Photon& a, const Photon& b) {
  return close(a.origin, b.origin) && close(a.direction, b.direction) && close(a.power, b.power) &&
         close(a.t_min, b.t_min) && a.id == b.id && a.bounce == b.bounce && a.flags == b.flags;
}
bool close_hit(const Hit& a, const Hit& b) {
  return close(a.position, b.position) && close(a.incoming, b.incoming) && close(a.normal, b.normal) &&
         close(a.power, b.power) && a.photon_id == b.photon_id && a.bounce == b.bounce && a.flags == b.flags;
}
}  // namespace

TEST_CASE("gpu emission: kernel photons equal the twin's within a few ulps, ids exact", "[emission]") {
  const Scene s = cornell_scene();
  const LightTable lt = build_light_table(s.lights, 300000);
  PhotonStreams g, t;
  WorkCounters gc, tc;
  KernelTiming timing;
  emit_photons(Backend::Cuda, lt, 9, 4, 1000, 250000, g, gc, &timing);
  emit_photons(Backend::CpuTwin, lt, 9, 4, 1000, 250000, t, tc);
  CHECK(gc.photons_emitted == tc.photons_emitted);
  CHECK(timing.kernel_s > 0.0);
  CHECK(timing.d2h_bytes >= 250000 * kSoaBytesPerPhoton);
  std::size_t exact = 0;
  for (std::uint32_t i = 0; i < 250000; ++i) {
    REQUIRE(close_photon(g.get(i), t.get(i)));
    exact += same_photon(g.get(i), t.get(i));
  }
  WARN("emission: " << exact << " of 250000 photons bit-identical");
}

TEST_CASE("gpu binning: same leaf ids and node counts as the twin, entry distances within ulps", "[binning]") {
  const Scene s = cornell_scene();
  const Partition part = build_partition(s, 16);
  const LightTable lt = build_light_table(s.lights, 200000);
  PhotonStreams st;
  WorkCounters ec;
  emit_photons(Backend::CpuTwin, lt, 3, 0, 0, 200000, st, ec);
  // Every fourth photon handed back by a slave.
  const KdTreeView tree = part.view();
  for (std::uint32_t i = 3; i < st.size(); i += 4) {
    Photon p = st.get(i);
    const Ray ray{p.origin, p.direction};
    const LeafEntry e = first_leaf(tree, ray, nullptr);
    if (e.leaf != kNoLeaf) p.t_min = leaf_exit(tree, e.leaf, ray, e.t_enter);
    st.set(i, p);
  }
  for (bool skip_empty : {false, true}) {
    BinOutput g, t;
    WorkCounters gc, tc;
    PhotonStreams a = st, b = st;
    bin_photons(Backend::Cuda, tree, a, skip_empty, g, gc);
    bin_photons(Backend::CpuTwin, tree, b, skip_empty, t, tc);
    CHECK(gc.kd_nodes_visited == tc.kd_nodes_visited);
    for (std::uint32_t i = 0; i < st.size(); ++i) {
      REQUIRE(g.leaf[i] == t.leaf[i]);
      REQUIRE(ulp_distance(g.t_enter[i], t.t_enter[i]) <= 2);
    }
  }
}

TEST_CASE("gpu bounce: first interaction identical to the twin, and full paths agree for almost all photons",
          "[bounce]") {
  const Scene s = cornell_scene();
  const auto materials = flatten_materials(s.materials);
  const SceneView sv{geometry_view(s), materials.data(), static_cast<std::uint32_t>(materials.size())};
  WorkCounters bc;
  const WholeScene w = build_whole_scene(s, bc);
  const LightTable lt = build_light_table(s.lights, 200000);
  PhotonStreams emitted;
  WorkCounters ec;
  emit_photons(Backend::CpuTwin, lt, 5, 1, 0, 200000, emitted, ec);
  SECTION("bounce limit 1: every decision and count equal") {
    const BounceParams bp{5, 1, 1};
    PhotonStreams a = emitted, b = emitted;
    BounceOutput g, t;
    WorkCounters gc, tc;
    bounce_photons(Backend::Cuda, w.box, w.bvh, sv, bp, 1, a, g, gc);
    bounce_photons(Backend::CpuTwin, w.box, w.bvh, sv, bp, 1, b, t, tc);
    REQUIRE(g.hits.size() == t.hits.size());
    CHECK(same_counters(gc, tc));
    for (std::uint32_t i = 0; i < a.size(); ++i) {
      REQUIRE(g.outcome[i] == t.outcome[i]);
      REQUIRE(g.hits_written[i] == t.hits_written[i]);
      REQUIRE(close_photon(a.get(i), b.get(i)));
    }
    for (std::size_t i = 0; i < t.hits.size(); ++i) REQUIRE(close_hit(g.hits[i], t.hits[i]));
  }
  SECTION("bounce limit 8 over the whole scene and over one partition leaf") {
    const BounceParams bp{5, 1, 8};
    PhotonStreams a = emitted, b = emitted;
    BounceOutput g, t;
    WorkCounters gc, tc;
    bounce_photons(Backend::Cuda, w.box, w.bvh, sv, bp, 8, a, g, gc);
    bounce_photons(Backend::CpuTwin, w.box, w.bvh, sv, bp, 8, b, t, tc);
    std::size_t agree = 0;
    for (std::uint32_t i = 0; i < a.size(); ++i)
      agree +=
          g.outcome[i] == t.outcome[i] && g.hits_written[i] == t.hits_written[i] && a.get(i).bounce == b.get(i).bounce;
    CHECK(agree >= a.size() - a.size() / 200);  // ulp-level direction differences may re-route a few paths
    const double hits_ratio = double(g.hits.size()) / double(t.hits.size());
    CHECK(hits_ratio > 0.995);
    CHECK(hits_ratio < 1.005);

    const Partition part = build_partition(s, 8);
    std::vector<std::uint32_t> ids = part.primitives_of_leaf(3);
    const Lbvh leaf_bvh = gisim::build_lbvh(geometry_view(s), ids, bc);
    PhotonStreams c = emitted, d = emitted;
    BounceOutput g2, t2;
    WorkCounters gc2, tc2;
    bounce_photons(Backend::Cuda, part.leaves[3].box, leaf_bvh, sv, BounceParams{5, 1, 1}, 1, c, g2, gc2);
    bounce_photons(Backend::CpuTwin, part.leaves[3].box, leaf_bvh, sv, BounceParams{5, 1, 1}, 1, d, t2, tc2);
    CHECK(same_counters(gc2, tc2));
    for (std::uint32_t i = 0; i < c.size(); ++i) REQUIRE(g2.outcome[i] == t2.outcome[i]);
  }
}

TEST_CASE("gpu LBVH: the kernel build equals the twin's (and core's) tree node for node", "[lbvh]") {
  SECTION("Cornell box") {
    const Scene s = cornell_scene();
    std::vector<std::uint32_t> ids(s.primitive_count());
    for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = std::uint32_t(i);
    WorkCounters a, b;
    KernelTiming t;
    const Lbvh g = build_lbvh(Backend::Cuda, geometry_view(s), ids, a, &t);
    const Lbvh h = gisim::build_lbvh(geometry_view(s), ids, b);
    REQUIRE(lbvh_differences(g, h, false) == 0);
    CHECK(t.launches > 5);
  }
  SECTION("tessellated sphere, 200K triangles, unsorted subset; closest hits through the GPU tree") {
    Scene s;
    gisim::testing::add_material(s, MaterialKind::Diffuse, {0.5f, 0.5f, 0.5f});
    gisim::testing::add_tessellated_sphere(s, {1, 2, 3}, 2.f, 317, 317, 0);
    std::vector<std::uint32_t> ids;
    for (std::uint32_t i = 0; i < s.primitive_count(); ++i)
      if (i % 5 != 2) ids.push_back(i);
    std::reverse(ids.begin(), ids.end());
    WorkCounters a, b;
    const Lbvh g = build_lbvh(Backend::Cuda, geometry_view(s), ids, a);
    const Lbvh t = build_lbvh(Backend::CpuTwin, geometry_view(s), ids, b);
    REQUIRE(lbvh_differences(g, t, false) == 0);
    AABB box = t.bounds;
    box.lo = box.lo - Vec3{0.5f, 0.5f, 0.5f};
    box.hi = box.hi + Vec3{0.5f, 0.5f, 0.5f};
    WorkCounters x, y;
    for (const Ray& r : random_rays(box, 20000, 5)) {
      const ClosestHit hg = bvh_closest_hit(g.view(), geometry_view(s), r, 0.f, FLT_MAX, x);
      const ClosestHit ht = bvh_closest_hit(t.view(), geometry_view(s), r, 0.f, FLT_MAX, y);
      REQUIRE(hg.prim == ht.prim);
    }
  }
  SECTION("coincident primitives, one primitive, and a non-finite one") {
    Scene s;
    for (int i = 0; i < 300; ++i) s.triangles.push_back(Triangle{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 0});
    s.spheres.push_back(Sphere{{2, 0, 0}, 0.5f, 0});
    s.spheres.push_back(Sphere{{NAN, 0, 0}, 0.5f, 0});
    std::vector<std::uint32_t> ids(301);
    for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = std::uint32_t(i);
    WorkCounters a, b;
    REQUIRE(lbvh_differences(build_lbvh(Backend::Cuda, geometry_view(s), ids, a),
                             build_lbvh(Backend::CpuTwin, geometry_view(s), ids, b), false) == 0);
    REQUIRE(lbvh_differences(build_lbvh(Backend::Cuda, geometry_view(s), {300}, a),
                             build_lbvh(Backend::CpuTwin, geometry_view(s), {300}, b), false) == 0);
    ids.push_back(301);
    CHECK_THROWS_WITH(build_lbvh(Backend::Cuda, geometry_view(s), ids, a),
                      Catch::Contains("primitive 301 has non-finite bounds"));
  }
}

TEST_CASE("gpu link: pinned copies and launches are measured", "[link]") {
  const LinkFigures f = measure_cuda_link(std::size_t(16) << 20, 3);
  CHECK(f.h2d_Bps > 1e8);
  CHECK(f.d2h_Bps > 1e8);
  CHECK(f.launch_s > 0.0);
  CHECK(f.launch_s < 1e-3);
}

int main(int argc, char** argv) {
  const CudaProbe p = probe_cuda();
  if (!p.usable()) {
    std::printf("SKIPPED: no CUDA device: %s\n", p.problem.c_str());
    return 77;
  }
  std::printf("GPU tests on %s (sm_%d%d)\n", p.device_name.c_str(), p.sm_major, p.sm_minor);
  return Catch::Session().run(argc, argv);
}
