// The photon core end to end across a real SAH k-d partition: emission, master binning
// (first_leaf / next_leaf), per-leaf LBVHs and the leaf-bounded bounce, with hand-offs between
// leaves exactly as the frame cycle does them, but in one process.
#include <catch2/catch.hpp>

#include "bounce.hpp"
#include "emission.hpp"
#include "kdtree.hpp"
#include "scene_loader.hpp"
#include "test_scenes.hpp"

#include <cfloat>
#include <cmath>
#include <cstring>
#include <string>

using namespace gisim;
using namespace gisim::testing;

namespace {

struct PartitionedScene {
  Partition partition;
  std::vector<Lbvh> leaf_bvhs;
  std::vector<SurfaceMaterial> materials;
  GeometryView geometry;
};

PartitionedScene partition_scene(const Scene& s, std::uint32_t leaves) {
  PartitionedScene p;
  p.partition = build_partition(s, leaves);
  p.geometry = geometry_view(s);
  p.materials = flatten_materials(s.materials);
  WorkCounters wc;
  for (std::uint32_t l = 0; l < p.partition.leaves.size(); ++l)
    p.leaf_bvhs.push_back(build_lbvh(p.geometry, p.partition.primitives_of_leaf(l), wc));
  return p;
}

struct Traced {
  std::vector<Hit> hits;
  std::vector<std::uint32_t> hit_leaf;  // the leaf that stored each hit
  BounceOutcome outcome = BounceOutcome::Escaped;
};

// One photon through the partition: bin, bounce in the leaf, re-bin the leavers, until it ends.
Traced trace_partitioned(const PartitionedScene& p, Photon photon, const BounceParams& params) {
  Traced t;
  const KdTreeView tree = p.partition.view();
  const SceneView scene{p.geometry, p.materials.data(), std::uint32_t(p.materials.size())};
  WorkCounters wc;
  LeafEntry e = first_leaf(tree, Ray{photon.origin, photon.direction}, &wc);
  while (e.leaf != kNoLeaf) {
    Hit hits[64];
    const LeafView leaf{p.partition.leaves[e.leaf].box, p.leaf_bvhs[e.leaf].view()};
    const BounceResult r = bounce_photon(photon, leaf, scene, params, hits, 64, wc);
    for (std::uint32_t i = 0; i < r.hits_written; ++i) {
      t.hits.push_back(hits[i]);
      t.hit_leaf.push_back(e.leaf);
    }
    if (r.outcome != BounceOutcome::LeftLeaf) {
      t.outcome = r.outcome;
      return t;
    }
    e = next_leaf(tree, Ray{photon.origin, photon.direction}, photon.t_min, &wc);
  }
  t.outcome = BounceOutcome::Escaped;
  return t;
}

bool same_bits(const Hit& a, const Hit& b) {
  return std::memcmp(&a.position, &b.position, sizeof(Vec3)) == 0 &&
         std::memcmp(&a.power, &b.power, sizeof(Vec3)) == 0 &&
         std::memcmp(&a.incoming, &b.incoming, sizeof(Vec3)) == 0 && a.photon_id == b.photon_id && a.bounce == b.bounce;
}

// Every photon of a frame, traced across the partition and over the whole scene, compared hit for hit.
struct Comparison {
  std::size_t mismatches = 0, hits = 0, handoffs = 0;
  std::string first_mismatch;  // which photon, and how each trace ended
};

Comparison compare_with_whole(const Scene& s, std::uint32_t leaves, std::uint32_t photons, const BounceParams& params) {
  WorkCounters wc;
  const WholeScene whole = build_whole_scene(s, wc);
  const SceneView whole_view = whole.scene_view(s);
  const LightTable lights = build_light_table(s.lights, photons);
  const PartitionedScene p = partition_scene(s, leaves);
  Comparison c;
  for (std::uint32_t i = 0; i < photons; ++i) {
    const Photon emitted = emit_photon(lights.view(), params.seed, params.frame, i);
    Photon reference = emitted;
    Hit ref_hits[64];
    const BounceResult ref = bounce_whole_scene(reference, whole.leaf_view(), whole_view, params, ref_hits, 64, wc);
    const Traced t = trace_partitioned(p, emitted, params);
    c.hits += ref.hits_written;
    bool same = t.outcome == ref.outcome && t.hits.size() == ref.hits_written;
    for (std::size_t h = 0; same && h < t.hits.size(); ++h) same = same_bits(t.hits[h], ref_hits[h]);
    for (std::size_t h = 1; h < t.hit_leaf.size(); ++h) c.handoffs += t.hit_leaf[h] != t.hit_leaf[h - 1];
    if (!same && c.mismatches++ == 0)
      c.first_mismatch = "photon " + std::to_string(i) + " ends " + std::to_string(int(t.outcome)) + " with " +
                         std::to_string(t.hits.size()) + " hits, the whole scene's " +
                         std::to_string(int(ref.outcome)) + " with " + std::to_string(ref.hits_written);
  }
  return c;
}

// Solid angle of triangle (a, b, c) seen from o (Van Oosterom-Strackee), in double.
double solid_angle(const double o[3], const double pa[3], const double pb[3], const double pc[3]) {
  double a[3], b[3], c[3];
  for (int i = 0; i < 3; ++i) a[i] = pa[i] - o[i], b[i] = pb[i] - o[i], c[i] = pc[i] - o[i];
  auto dot = [](const double* u, const double* v) { return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]; };
  const double bxc[3] = {b[1] * c[2] - b[2] * c[1], b[2] * c[0] - b[0] * c[2], b[0] * c[1] - b[1] * c[0]};
  const double la = std::sqrt(dot(a, a)), lb = std::sqrt(dot(b, b)), lc = std::sqrt(dot(c, c));
  return 2 * std::atan2(std::fabs(dot(a, bxc)), la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la);
}

}  // namespace

TEST_CASE(
    "partitioned equals whole: leaf-by-leaf bouncing across a real k-d partition gives the same hits bit for bit") {
  const Scene s = cornell_with_spheres();
  const std::uint32_t N = 4000;
  for (std::uint32_t leaves : {1u, 2u, 3u, 8u, 33u}) {
    INFO(leaves << " leaves");
    const Comparison c = compare_with_whole(s, leaves, N, BounceParams{7, 2, 6});
    INFO(c.first_mismatch);
    CHECK(c.mismatches == 0);
    CHECK(c.hits > N);
    if (leaves > 1) CHECK(c.handoffs > 0);  // photons really crossed leaves
  }
}

TEST_CASE("first hits per k-d leaf on a plane match the solid angle of the plane's part in each leaf (chi-squared)") {
  // A point light above a tessellated plane (albedo 0: every photon that reaches it stores one hit
  // and ends). The partition cuts the plane into leaves; a leaf's expected share of the photons is
  // the solid angle of the rectangle where the plane meets its box, over 4 pi.
  Scene s;
  add_material(s, MaterialKind::Diffuse, {0, 0, 0});
  const int G = 12;
  const float L = 2.f;
  for (int i = 0; i < G; ++i)
    for (int j = 0; j < G; ++j) {
      const float x0 = -L + 2 * L * i / G, x1 = -L + 2 * L * (i + 1) / G;
      const float y0 = -L + 2 * L * j / G, y1 = -L + 2 * L * (j + 1) / G;
      add_quad(s, {x0, y0, 0}, {x1, y0, 0}, {x1, y1, 0}, {x0, y1, 0}, 0);
    }
  const double light[3] = {0.3, -0.2, 1.0};
  s.lights.push_back(point_at(Vec3{float(light[0]), float(light[1]), float(light[2])}));
  const PartitionedScene p = partition_scene(s, 8);
  const std::size_t leaves = p.partition.leaves.size();
  const std::uint32_t N = 200000;
  const LightTable lights = build_light_table(s.lights, N);
  std::vector<double> observed(leaves + 1, 0.0);  // last bin: photons that miss the plane
  for (std::uint32_t i = 0; i < N; ++i) {
    const Traced t = trace_partitioned(p, emit_photon(lights.view(), 11, 0, i), BounceParams{11, 0, 4});
    if (t.hits.size() > 1) FAIL("a photon stored more than one hit on an albedo-0 plane");
    observed[t.hits.empty() ? leaves : t.hit_leaf[0]] += 1;
  }
  double chi2 = 0, expected_total = 0;
  std::size_t bins = 0;
  for (std::size_t l = 0; l < leaves; ++l) {
    const AABB& b = p.partition.leaves[l].box;
    const double x0 = std::max<double>(b.lo.x, -L), x1 = std::min<double>(b.hi.x, L);
    const double y0 = std::max<double>(b.lo.y, -L), y1 = std::min<double>(b.hi.y, L);
    if (!(x1 > x0 && y1 > y0)) continue;
    const double c00[3] = {x0, y0, 0}, c10[3] = {x1, y0, 0}, c11[3] = {x1, y1, 0}, c01[3] = {x0, y1, 0};
    const double omega = solid_angle(light, c00, c10, c11) + solid_angle(light, c00, c11, c01);
    const double e = N * omega / (4 * M_PI);
    expected_total += e;
    chi2 += (observed[l] - e) * (observed[l] - e) / e;
    ++bins;
  }
  const double e_miss = N - expected_total;
  chi2 += (observed[leaves] - e_miss) * (observed[leaves] - e_miss) / e_miss;
  const double df = double(bins);  // bins + 1 cells, minus 1
  INFO("chi2 = " << chi2 << " with " << df << " degrees of freedom over " << leaves << " leaves");
  REQUIRE(bins >= 4);
  WARN("chi2 = " << chi2 << " with " << df << " degrees of freedom over " << leaves << " leaves");
  // Under the null hypothesis chi2 has mean df and standard deviation sqrt(2 df): 6 sigma.
  CHECK(chi2 < df + 6 * std::sqrt(2 * df));
}

TEST_CASE("partitioned equals whole on shipped scenes whose walls lie on the bounds of the scene") {
  // Their walls lie on the faces of the outer leaves' boxes, where a hit can be computed just past
  // the box's exit; 50,000 photons each put a few photons there.
  for (const char* name : {"cornell_box.json", "cornell_mirror_glass.json", "analytic_caustic.json"}) {
    const Scene s = load_scene(std::string(GISIM_SOURCE_DIR) + "/scenarios/scenes/" + name);
    for (std::uint32_t leaves : {1u, 8u, 64u}) {
      INFO(name << ", " << leaves << " leaves");
      const Comparison c = compare_with_whole(s, leaves, 50000, BounceParams{1, 0, 8});
      INFO(c.first_mismatch);
      CHECK(c.mismatches == 0);
    }
  }
}
