// The traversal's own rules: slab tests for rays parallel to a face (either sign of zero), unused child
// slots, and the host's SSE forms against the portable ones.
#include <catch2/catch.hpp>

#include "bvh_traversal.hpp"
#include "rng.hpp"
#include "sampling.hpp"
#include "test_scenes.hpp"

#include <cstring>

using namespace gisim;
using namespace gisim::testing;

namespace {

float uni(std::uint32_t i, std::uint32_t d) { return rng_uniform(RngKey{77, 1, i, 0}, d); }

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof(float)) == 0; }

std::vector<std::uint32_t> all_ids(const GeometryView& g) {
  std::vector<std::uint32_t> ids(g.triangle_count + g.sphere_count);
  for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = static_cast<std::uint32_t>(i);
  return ids;
}

// Triangles (and a few spheres) in a 20-unit cube, with axis-aligned quads whose planes are node faces.
Scene soup(int tris) {
  Scene s;
  add_material(s, MaterialKind::Diffuse, {0.5f, 0.5f, 0.5f});
  add_random_triangles(s, tris, 77);
  add_quad(s, {-10, -10, 0}, {10, -10, 0}, {10, 10, 0}, {-10, 10, 0}, 0);
  for (int i = 0; i < 8; ++i) s.spheres.push_back(Sphere{{uni(i, 12) * 16 - 8, uni(i, 13) * 16 - 8, 3.f}, 0.5f, 0});
  return s;
}

// A direction with some components forced to +0 or -0 (bits of `pattern`), the others random.
Vec3 direction_with_zeros(std::uint32_t i, unsigned pattern) {
  Vec3 d = sample_sphere(uni(i, 20), uni(i, 21));
  for (int axis = 0; axis < 3; ++axis) {
    const unsigned code = (pattern >> (2 * axis)) & 3u;  // 0 keep, 1 +0, 2 -0
    if (code == 1) d[axis] = 0.f;
    if (code == 2) d[axis] = -0.f;
  }
  if (!(length(d) > 0.f)) d = Vec3{-0.f, -0.f, 1.f};
  return normalize(d) * 1.f;
}

}  // namespace

TEST_CASE("bvh traversal: a ray running along a box's low face with a -0 component finds its hit") {
  // One triangle in the plane z = 0 whose box starts at x = 0; the ray runs in the plane x = 0 with
  // direction (-0, 0, 1): reciprocal -inf, and 0 * -inf = NaN at the low face. Pairing distances by
  // sorting them put -inf on the far side and missed the box; choosing planes by the sign bit keeps it.
  Scene s;
  add_material(s, MaterialKind::Diffuse, {0.5f, 0.5f, 0.5f});
  Triangle t;
  t.v0 = {0, -1, 0};
  t.v1 = {1, 0, 0};
  t.v2 = {0, 1, 0};
  s.triangles.push_back(t);
  const Ray ray{{0.f, 0.25f, -1.f}, {-0.f, 0.f, 1.f}};
  const GeometryView g1 = geometry_view(s);
  const std::vector<std::uint32_t> ids1 = all_ids(g1);
  const ClosestHit expected = brute_force_closest_hit(g1, ids1.data(), 1, ray, 0.f, FLT_MAX);
  REQUIRE(expected.prim == 0);
  REQUIRE(expected.t == 1.f);
  WorkCounters wc;
  const Lbvh leaf_root = build_lbvh_all(g1, wc);  // the root is a leaf: only the root box test
  CHECK(bvh_closest_hit(leaf_root.view(), g1, ray, 0.f, FLT_MAX, wc).prim == 0);
  // Far-away triangles with the same x range make the root interior: the child slab tests decide.
  for (int k = 1; k <= 12; ++k) {
    Triangle f = t;
    f.v0.z = f.v1.z = f.v2.z = 10.f * k;
    f.v0.y -= 5.f * k;
    f.v1.y -= 5.f * k;
    f.v2.y -= 5.f * k;
    s.triangles.push_back(f);
  }
  const GeometryView g = geometry_view(s);
  const Lbvh interior_root = build_lbvh_all(g, wc);
  REQUIRE(interior_root.nodes.size() >= 1);
  const ClosestHit h = bvh_closest_hit(interior_root.view(), g, ray, 0.f, FLT_MAX, wc);
  CHECK(h.prim == 0);
  CHECK(same_bits(h.t, 1.f));
  // And the same ray from outside the slab (x = -2^-20) misses, for either sign of zero.
  for (float zero : {0.f, -0.f}) {
    const Ray outside{{-0x1p-20f, 0.25f, -1.f}, {zero, 0.f, 1.f}};
    CHECK(bvh_closest_hit(interior_root.view(), g, outside, 0.f, FLT_MAX, wc).prim == kNoPrimitive);
  }
}

TEST_CASE("bvh traversal: rays with +0 and -0 components on node faces equal brute force") {
  const Scene s = soup(1500);
  const GeometryView g = geometry_view(s);
  WorkCounters wc;
  const Lbvh bvh = build_lbvh_all(g, wc);
  const std::vector<std::uint32_t> ids = all_ids(g);
  int hits = 0;
  for (std::uint32_t i = 0; i < 6000; ++i) {
    const BvhNode& n = bvh.nodes[i % bvh.nodes.size()];
    const int child = static_cast<int>((i / 7) % kBvhWidth);
    if (n.child[child].count == kBvhNoChild) continue;
    const AABB b = n.box(child);
    const int axis = static_cast<int>(i % 3);
    Vec3 o = b.centre();
    o[axis] = (i & 8) ? b.hi[axis] : b.lo[axis];
    // the face's axis gets +0 or -0; another axis sometimes too
    const unsigned pattern = ((i & 16) ? 2u : 1u) << (2 * axis) | ((i & 32) ? (2u << (2 * ((axis + 1) % 3))) : 0u);
    const Ray r{o, direction_with_zeros(i, pattern)};
    const ClosestHit a = bvh_closest_hit(bvh.view(), g, r, 0.f, FLT_MAX, wc);
    const ClosestHit e =
        brute_force_closest_hit(g, ids.data(), static_cast<std::uint32_t>(ids.size()), r, 0.f, FLT_MAX);
    CHECK(a.prim == e.prim);
    CHECK(same_bits(a.t, e.t));
    hits += e.prim != kNoPrimitive;
  }
  CHECK(hits > 500);  // rays inside face planes do find things
}

TEST_CASE("bvh traversal: unused child slots are missed by every finite ray") {
  BvhNode n;
  for (int c = 0; c < kBvhWidth; ++c) {
    n.lo_x[c] = n.lo_y[c] = n.lo_z[c] = INFINITY;
    n.hi_x[c] = n.hi_y[c] = n.hi_z[c] = -INFINITY;
    n.child[c] = BvhRef{0, kBvhNoChild};
  }
  n.lo_x[0] = n.lo_y[0] = n.lo_z[0] = -1.f;  // one real child, the unit cube around the origin
  n.hi_x[0] = n.hi_y[0] = n.hi_z[0] = 1.f;
  n.child[0] = BvhRef{0, 1};
  for (std::uint32_t i = 0; i < 3000; ++i) {
    const Vec3 o{uni(i, 30) * 4 - 2, uni(i, 31) * 4 - 2, uni(i, 32) * 4 - 2};
    const SlabRay r = slab_ray(Ray{o, direction_with_zeros(i, i % 27 == 0 ? 0u : (i * 7u) % 64u)});
    float entry[kBvhWidth];
    const unsigned mask = bvh_child_entries_scalar(n, r, 0.f, FLT_MAX, entry);
    CHECK((mask & ~1u) == 0u);
#if defined(GISIM_BVH_SSE)
    CHECK(bvh_child_entries_sse(n, r, 0.f, FLT_MAX, entry) == mask);
#endif
#if defined(GISIM_BVH_SSE) && defined(__AVX__)
    CHECK(bvh_child_entries_avx(n, r, 0.f, FLT_MAX, entry) == mask);
#endif
  }
}

#if defined(GISIM_BVH_SSE)
// Rays against the nodes of a soup's tree: origins anywhere or exactly on a child's face, directions
// with zeros of either sign. Checks that `form` gives the portable loop's mask and entries bit for bit.
template <class Form>
void check_child_slab_form(Form form) {
  const Scene s = soup(3000);
  const GeometryView g = geometry_view(s);
  WorkCounters wc;
  const Lbvh bvh = build_lbvh_all(g, wc);
  unsigned some_hit = 0;
  for (std::uint32_t i = 0; i < 20000; ++i) {
    const BvhNode& n = bvh.nodes[i % bvh.nodes.size()];
    Vec3 o{uni(i, 40) * 30 - 15, uni(i, 41) * 30 - 15, uni(i, 42) * 30 - 15};
    const int child = static_cast<int>(i % kBvhWidth);
    if ((i & 3) == 0 && n.child[child].count != kBvhNoChild) {
      const AABB b = n.box(child);
      o = b.centre();
      o[static_cast<int>(i % 3)] = (i & 4) ? b.hi[static_cast<int>(i % 3)] : b.lo[static_cast<int>(i % 3)];
    }
    const SlabRay r = slab_ray(Ray{o, direction_with_zeros(i, (i >> 2) % 64u)});
    const float t_best = (i & 8) ? FLT_MAX : uni(i, 43) * 10.f;
    float a[kBvhWidth], b[kBvhWidth];
    const unsigned ma = bvh_child_entries_scalar(n, r, 0.f, t_best, a);
    const unsigned mb = form(n, r, 0.f, t_best, b);
    REQUIRE(ma == mb);
    for (int c = 0; c < kBvhWidth; ++c) REQUIRE(same_bits(a[c], b[c]));
    some_hit |= ma;
  }
  CHECK(some_hit == (1u << kBvhWidth) - 1);  // every slot was hit by some ray
}

TEST_CASE("bvh traversal: the SSE child slab tests equal the portable loop bit for bit") {
  check_child_slab_form(bvh_child_entries_sse);
}

#if defined(__AVX__)
// This file is built with the interleaved loops' flags (tests/CMakeLists.txt), so where those loops
// use the AVX form this case tests it.
TEST_CASE("bvh traversal: the AVX child slab tests equal the portable loop bit for bit") {
  check_child_slab_form(bvh_child_entries_avx);
}
#endif

TEST_CASE("bvh traversal: the SSE leaf test equals the one-by-one test bit for bit") {
  // Leaves of 1-4 triangles: random ones, zero-area ones (det 0), huge ones (det overflows to inf),
  // duplicates with different ids (the lower id must win the tie), rays through vertices and edges.
  Scene s;
  add_material(s, MaterialKind::Diffuse, {0.5f, 0.5f, 0.5f});
  for (int i = 0; i < 400; ++i) {
    Triangle t;
    t.v0 = Vec3{uni(i, 50), uni(i, 51), uni(i, 52)} * 4.f - Vec3{2, 2, 2};
    t.v1 = Vec3{uni(i, 53), uni(i, 54), uni(i, 55)} * 4.f - Vec3{2, 2, 2};
    t.v2 = Vec3{uni(i, 56), uni(i, 57), uni(i, 58)} * 4.f - Vec3{2, 2, 2};
    if (i % 10 == 1) t.v2 = t.v1;                         // zero area
    if (i % 10 == 2) t.v2 = t.v0 + (t.v1 - t.v0) * 0.5f;  // collinear
    if (i % 10 == 3) {
      t.v1 = t.v1 * 1e19f;
      t.v2 = t.v2 * 1e19f;
    }                                         // det = inf
    if (i % 10 == 5) t = s.triangles.back();  // duplicate of the previous one
    s.triangles.push_back(t);
  }
  const GeometryView g = geometry_view(s);
  int hits = 0, ties = 0;
  for (std::uint32_t i = 0; i < 40000; ++i) {
    const std::uint32_t count = 1 + i % 4;
    const std::uint32_t first = (i * 13u) % (g.triangle_count - 4);
    PackedPrim pp[4];
    for (std::uint32_t k = 0; k < count; ++k) pp[k] = pack_primitive(g, first + k);
    Vec3 o{uni(i, 60) * 8 - 4, uni(i, 61) * 8 - 4, uni(i, 62) * 8 - 4};
    Vec3 target = g.triangles[first].v0;  // aim at a vertex, an edge's midpoint, or inside
    if (i % 3 == 1) target = (g.triangles[first].v0 + g.triangles[first].v1) * 0.5f;
    if (i % 3 == 2) target = (g.triangles[first].v0 + g.triangles[first].v1 + g.triangles[first].v2) * (1.f / 3.f);
    Vec3 d = target - o;
    if (!(length(d) > 0.f) || (i % 17) == 0) d = direction_with_zeros(i, (i >> 3) % 64u);
    const Ray ray{o, normalize(d)};
    ClosestHit start;  // no hit yet, or one found earlier in the traversal
    if (i % 5 == 1) {
      start.t = uni(i, 63) * 6.f;
      start.prim = 1000000u;
    }
    if (i % 5 == 2) start.t = uni(i, 64) * 6.f;  // a t_max bound, no primitive
    ClosestHit a = start, b = start;
    const float t_min = (i % 7 == 0) ? 1e-3f : 0.f;
    bvh_test_leaf_scalar(a, ray, t_min, pp, count, g);
    bvh_test_triangles_sse(b, ray, t_min, pp, count);
    REQUIRE(a.prim == b.prim);
    REQUIRE(same_bits(a.t, b.t));
    hits += a.prim != start.prim;
    // a hit on a triangle whose duplicate (next id) is in the same leaf: the tie went to the lower id
    ties += a.prim != start.prim && a.prim % 10 == 4 && a.prim + 1 < first + count;
  }
  CHECK(hits > 5000);
  CHECK(ties > 10);  // a tie between duplicates was decided (the lower id) both ways alike
}
#endif
