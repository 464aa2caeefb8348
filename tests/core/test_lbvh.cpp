#include <catch2/catch.hpp>

#include "bvh_traversal.hpp"
#include "rng.hpp"
#include "sampling.hpp"
#include "test_scenes.hpp"

#include <cstring>

using namespace gisim;
using namespace gisim::testing;

namespace {

float uni(std::uint32_t i, std::uint32_t d) { return rng_uniform(RngKey{99, 0, i, 0}, d); }

Scene random_soup(int tris, int spheres) {
  Scene s;
  add_material(s, MaterialKind::Diffuse, {0.5f, 0.5f, 0.5f});
  add_random_triangles(s, tris, 99);
  // axis-aligned planar quads (lying in box faces of the BVH nodes is likely)
  add_quad(s, {-10, -10, 0}, {10, -10, 0}, {10, 10, 0}, {-10, 10, 0}, 0);
  add_quad(s, {0, -10, -10}, {0, 10, -10}, {0, 10, 10}, {0, -10, 10}, 0);
  for (int i = 0; i < spheres; ++i)
    s.spheres.push_back(
        Sphere{{uni(i, 12) * 20 - 10, uni(i, 13) * 20 - 10, uni(i, 14) * 20 - 10}, 0.2f + uni(i, 15), 0});
  return s;
}

void check_same(const Lbvh& bvh, const GeometryView& g, const std::vector<std::uint32_t>& all, const Ray& r,
                int& misses) {
  WorkCounters wc;
  const ClosestHit a = bvh_closest_hit(bvh.view(), g, r, 0.f, FLT_MAX, wc);
  const ClosestHit b = brute_force_closest_hit(g, all.data(), static_cast<std::uint32_t>(all.size()), r, 0.f, FLT_MAX);
  CHECK(a.prim == b.prim);
  CHECK(std::memcmp(&a.t, &b.t, sizeof(float)) == 0);
  if (b.prim == kNoPrimitive) ++misses;
}

}  // namespace

TEST_CASE("lbvh: structure covers every primitive once and boxes nest") {
  const Scene s = random_soup(3000, 50);
  const GeometryView g = geometry_view(s);
  WorkCounters wc;
  const Lbvh bvh = build_lbvh_all(g, wc);
  CHECK(wc.bvh_primitives_built == s.primitive_count());
  std::vector<int> seen(s.primitive_count(), 0);
  for (std::uint32_t p : bvh.prim_ids) seen[p]++;
  for (int c : seen) CHECK(c == 1);
  auto inside = [](const AABB& outer, const AABB& b) { return outer.contains(b.lo) && outer.contains(b.hi); };
  std::size_t used_slots = 0;
  for (std::size_t i = 0; i < bvh.nodes.size(); ++i) {
    const BvhNode& n = bvh.nodes[i];
    int used_here = 0;
    for (int c = 0; c < kBvhWidth; ++c) {
      if (n.child[c].count == kBvhNoChild) {
        // unused slots come last, with the inverted infinite box every finite ray misses
        CHECK(n.box(c).lo == (Vec3{INFINITY, INFINITY, INFINITY}));
        CHECK(n.box(c).hi == (Vec3{-INFINITY, -INFINITY, -INFINITY}));
        continue;
      }
      CHECK(c == used_here);
      ++used_here;
      ++used_slots;
      if (n.child[c].count > 0) {
        for (std::uint32_t k = 0; k < n.child[c].count; ++k)
          CHECK(inside(n.box(c), primitive_bounds(g, bvh.prim_ids[n.child[c].index + k])));
      } else {
        REQUIRE(n.child[c].index < bvh.nodes.size());
        CHECK(n.child[c].index > i);  // depth first
        const BvhNode& m = bvh.nodes[n.child[c].index];
        for (int d = 0; d < kBvhWidth; ++d)
          if (m.child[d].count != kBvhNoChild) CHECK(inside(n.box(c), m.box(d)));
      }
      CHECK(inside(bvh.bounds, n.box(c)));
    }
    CHECK(used_here >= 2);  // a node with one child would be a wasted fetch
  }
  // The collapse fills nodes well beyond the binary tree's two children (an 8-wide node over a binary
  // tree whose leaves hold up to 4 primitives: about 4 in practice).
  CHECK(used_slots > 3 * bvh.nodes.size());
  CHECK(bvh.root.count == 0);
  CHECK(bvh.root.index == 0u);
  // a tiny build is a single leaf at the root
  const Lbvh one = build_lbvh(g, {7, 8}, wc);
  CHECK(one.nodes.empty());
  CHECK(one.root.count == 2u);
  WorkCounters oc;
  const Sphere& s8 = s.spheres.empty() ? Sphere{} : s.spheres[0];
  (void)s8;
  const Triangle& t7 = s.triangles[7];
  const Vec3 c7 = (t7.v0 + t7.v1 + t7.v2) * (1.f / 3.f);
  const ClosestHit h7 =
      bvh_closest_hit(one.view(), g, Ray{c7 + triangle_normal(t7) * 5.f, -triangle_normal(t7)}, 0.f, FLT_MAX, oc);
  CHECK((h7.prim == 7u || h7.prim == 8u));
  // a subset build holds exactly that subset; order of the id list does not change the tree
  std::vector<std::uint32_t> sub{5, 3, 2999, 3000, 3051, 17, 1000};
  const Lbvh b1 = build_lbvh(g, sub, wc);
  std::vector<std::uint32_t> sorted = sub;
  std::sort(sorted.begin(), sorted.end());
  const Lbvh b2 = build_lbvh(g, sorted, wc);
  CHECK(b1.prim_ids == b2.prim_ids);
  std::vector<std::uint32_t> got = b1.prim_ids;
  std::sort(got.begin(), got.end());
  CHECK(got == sorted);
  CHECK_THROWS(build_lbvh(g, {static_cast<std::uint32_t>(s.primitive_count())}, wc));
  Scene bad = s;
  bad.triangles[0].v1.x = NAN;
  CHECK_THROWS(build_lbvh_all(geometry_view(bad), wc));
}

TEST_CASE("lbvh: closest hit equals brute force for random and axis-aligned rays and rays on box faces") {
  const Scene s = random_soup(2000, 40);
  const GeometryView g = geometry_view(s);
  WorkCounters wc;
  const Lbvh bvh = build_lbvh_all(g, wc);
  std::vector<std::uint32_t> all(s.primitive_count());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<std::uint32_t>(i);
  int misses = 0;
  // random rays from inside and outside the soup
  for (std::uint32_t i = 0; i < 4000; ++i) {
    const Vec3 o{uni(i + 10000, 0) * 40 - 20, uni(i + 10000, 1) * 40 - 20, uni(i + 10000, 2) * 40 - 20};
    check_same(bvh, g, all, Ray{o, sample_sphere(uni(i + 10000, 3), uni(i + 10000, 4))}, misses);
  }
  // axis-aligned rays: directions with two zero components (inf reciprocals, 0*inf cases)
  const Vec3 axes[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (std::uint32_t i = 0; i < 3000; ++i) {
    const Vec3 o{uni(i + 20000, 0) * 30 - 15, uni(i + 20000, 1) * 30 - 15, uni(i + 20000, 2) * 30 - 15};
    check_same(bvh, g, all, Ray{o, axes[i % 6]}, misses);
  }
  // rays whose origin lies on a node box face, running inside that face's plane or through it
  for (std::uint32_t i = 0; i < 3000; ++i) {
    const AABB nb = bvh.nodes[i % bvh.nodes.size()].box(static_cast<int>((i >> 4) & 1));
    const int axis = static_cast<int>(i % 3);
    Vec3 o = nb.centre();
    o[axis] = (i & 4) ? nb.hi[axis] : nb.lo[axis];
    Vec3 d = sample_sphere(uni(i + 30000, 0), uni(i + 30000, 1));
    if (i & 8) d[axis] = 0.f;  // inside the face plane
    check_same(bvh, g, all, Ray{o, normalize(d)}, misses);
    // and exactly on the axis planes of the quads (z = 0, x = 0)
    check_same(bvh, g, all, Ray{Vec3{o.x, o.y, 0.f}, normalize(Vec3{d.x, d.y, 0.f})}, misses);
  }
  CHECK(misses > 100);  // the test covers misses too
  CHECK(misses < 12000);
  WorkCounters c;
  bvh_closest_hit(bvh.view(), g, Ray{{0, 0, -30}, {0, 0, 1}}, 0.f, FLT_MAX, c);
  CHECK(c.bvh_nodes_visited > 0);
  CHECK(c.primitives_tested > 0);
  CHECK(c.primitives_tested < s.primitive_count() / 4);  // it prunes
}
