// Closest hits with many queries interleaved (bvh_interleaved.hpp) and the bounce built on them
// (bounce_interleaved.hpp): the same answers, bit for bit, and the same counts as one query at a time
// and as a brute-force loop over every primitive.
#include <catch2/catch.hpp>

#include "bounce_interleaved.hpp"
#include "bvh_interleaved.hpp"
#include "emission.hpp"
#include "rng.hpp"
#include "sampling.hpp"
#include "test_scenes.hpp"

#include <cstring>

using namespace gisim;
using namespace gisim::testing;

namespace {

float uni(std::uint32_t i, std::uint32_t d) { return rng_uniform(RngKey{4242, 2, i, 0}, d); }

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof(float)) == 0; }

struct Rays {
  std::vector<Ray> ray;
  std::vector<float> t_max;
  void add(Ray r, float hi = FLT_MAX) {
    ray.push_back(r);
    t_max.push_back(hi);
  }
};

// Checks every ray's interleaved answer against bvh_closest_hit's (bit for bit) and the brute-force
// loop's, and the interleaved counts against the single queries' sum. The traversal culls a box whose
// entry distance rounds above the closest hit so far, so where two primitives give the very same t on a
// box face (a ray through an edge two triangles share) it may keep the one it met first rather than the
// lower id: such a tie is accepted (the same t, bit for bit, from the primitive returned), and counted.
// Zero-area triangles (ids in [first_degenerate, end_degenerate)) are another case: the brute-force test
// can report a hit on one where rounding leaves its determinant non-zero, while its box, of zero
// thickness, is missed; a disagreement where brute force's answer is such a triangle is counted too.
struct Agreement {
  int hits = 0;        // rays that hit something (brute force)
  int ties = 0;        // the same t from another primitive than brute force's lower id
  int degenerate = 0;  // brute force's answer a zero-area triangle the traversal did not return
};

Agreement check_against_single_and_brute_force(const Scene& s, const Rays& rays, std::uint32_t first_degenerate = 0,
                                               std::uint32_t end_degenerate = 0) {
  const GeometryView g = geometry_view(s);
  WorkCounters built;
  const Lbvh bvh = build_lbvh_all(g, built);
  std::vector<std::uint32_t> all(g.triangle_count + g.sphere_count);
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = std::uint32_t(i);
  const std::uint32_t n = std::uint32_t(rays.ray.size());
  // Interleaved whatever the tree's size (these trees are small), and as callers run it (one at a time
  // below kBvhInterleaveMinNodes nodes): both must give the single queries' answers.
  std::vector<ClosestHit> interleaved(n), as_called(n);
  WorkCounters together, one_by_one, called;
  bvh_closest_hits(bvh.view(), g, rays.ray.data(), 0.f, rays.t_max.data(), n, interleaved.data(), together, 0);
  bvh_closest_hits(bvh.view(), g, rays.ray.data(), 0.f, rays.t_max.data(), n, as_called.data(), called);
  Agreement a;
  int wrong = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    const ClosestHit single = bvh_closest_hit(bvh.view(), g, rays.ray[i], 0.f, rays.t_max[i], one_by_one);
    ClosestHit brute =
        brute_force_closest_hit(g, all.data(), std::uint32_t(all.size()), rays.ray[i], 0.f, rays.t_max[i]);
    if (brute.prim == kNoPrimitive) brute.t = FLT_MAX;
    const ClosestHit& got = interleaved[i];
    const bool as_single = got.prim == single.prim && same_bits(got.t, single.t) && as_called[i].prim == single.prim &&
                           same_bits(as_called[i].t, single.t);
    const bool as_brute = got.prim == brute.prim && same_bits(got.t, brute.t);
    const bool tie = !as_brute && got.prim != kNoPrimitive && brute.prim != kNoPrimitive && same_bits(got.t, brute.t) &&
                     same_bits(intersect_primitive(g, got.prim, rays.ray[i], 0.f, rays.t_max[i]), brute.t);
    const bool degenerate = !as_brute && !tie && brute.prim >= first_degenerate && brute.prim < end_degenerate;
    if (!as_single || !(as_brute || tie || degenerate)) {
      ++wrong;
      INFO("ray " << i << ": interleaved " << got.prim << " at " << got.t << ", single " << single.prim << " at "
                  << single.t << ", brute force " << brute.prim << " at " << brute.t);
      CHECK(false);
    }
    a.hits += brute.prim != kNoPrimitive;
    a.ties += tie;
    a.degenerate += degenerate;
  }
  CHECK(wrong == 0);
  CHECK(together.bvh_nodes_visited == one_by_one.bvh_nodes_visited);
  CHECK(together.primitives_tested == one_by_one.primitives_tested);
  CHECK(called.bvh_nodes_visited == one_by_one.bvh_nodes_visited);
  return a;
}

Scene soup_with_spheres(int tris) {
  Scene s;
  add_material(s, MaterialKind::Diffuse, {0.5f, 0.5f, 0.5f});
  add_random_triangles(s, tris, 4242);
  add_quad(s, {-10, -10, 0}, {10, -10, 0}, {10, 10, 0}, {-10, 10, 0}, 0);
  for (int i = 0; i < 12; ++i)
    s.spheres.push_back(Sphere{{uni(i, 40) * 16 - 8, uni(i, 41) * 16 - 8, uni(i, 42) * 16 - 8}, 0.3f + uni(i, 43), 0});
  return s;
}

bool same_vec(Vec3 a, Vec3 b) { return same_bits(a.x, b.x) && same_bits(a.y, b.y) && same_bits(a.z, b.z); }

bool same_photon(const Photon& a, const Photon& b) {
  return same_vec(a.origin, b.origin) && same_vec(a.direction, b.direction) && same_vec(a.power, b.power) &&
         same_bits(a.t_min, b.t_min) && a.id == b.id && a.bounce == b.bounce && a.flags == b.flags;
}

Vec3 random_direction(std::uint32_t i) { return normalize(sample_sphere(uni(i, 1), uni(i, 2))); }

}  // namespace

TEST_CASE("bvh interleaved: random rays and rays from inside node boxes equal single queries and brute force") {
  const Scene s = soup_with_spheres(3000);
  WorkCounters wc;
  const Lbvh bvh = build_lbvh_all(geometry_view(s), wc);
  Rays rays;
  for (std::uint32_t i = 0; i < 4000; ++i) {
    const Vec3 o{uni(i, 3) * 24 - 12, uni(i, 4) * 24 - 12, uni(i, 5) * 24 - 12};
    rays.add(Ray{o, random_direction(i)}, (i % 5 == 0) ? 1.f + uni(i, 6) * 10.f : FLT_MAX);  // some short
  }
  for (std::uint32_t i = 0; i < 2000; ++i) {  // origins at the centres of child boxes: inside the boxes
    const BvhNode& node = bvh.nodes[i % bvh.nodes.size()];
    const int c = int((i / 3) % kBvhWidth);
    if (node.child[c].count == kBvhNoChild) continue;
    rays.add(Ray{node.box(c).centre(), random_direction(10000 + i)});
  }
  const Agreement a = check_against_single_and_brute_force(s, rays);
  CHECK(a.hits > 2000);
  CHECK(a.ties == 0);
}

TEST_CASE("bvh interleaved: rays along shared edges and through vertices of a mesh equal brute force") {
  // A grid of quads in z = 0 (shared edges at integer x and y) and a tessellated sphere.
  Scene s;
  add_material(s, MaterialKind::Diffuse, {0.5f, 0.5f, 0.5f});
  for (int x = -4; x < 4; ++x)
    for (int y = -4; y < 4; ++y)
      add_quad(s, {float(x), float(y), 0}, {float(x + 1), float(y), 0}, {float(x + 1), float(y + 1), 0},
               {float(x), float(y + 1), 0}, 0);
  add_tessellated_sphere(s, {0, 0, 3}, 1.5f, 12, 16, 0);
  Rays rays;
  for (std::uint32_t i = 0; i < 1500; ++i) {
    const float x = float(int(i % 9) - 4), y = float(int((i / 9) % 9) - 4);
    // down through a grid vertex, or a point on a shared edge, from above and from below
    const Vec3 target = (i % 2) ? Vec3{x, y, 0} : Vec3{x + uni(i, 7), y, 0};
    const Vec3 o{target.x + uni(i, 8) - 0.5f, target.y + uni(i, 9) - 0.5f, (i % 3 == 0) ? -2.f : 8.f};
    rays.add(Ray{o, normalize(target - o)});
  }
  for (std::uint32_t i = 0; i < 500; ++i) {  // running along a shared edge line, in the grid's plane
    const float y = float(int(i % 9) - 4);
    rays.add(Ray{{-6.f, y, 0.f}, {1.f, 0.f, 0.f}});
    rays.add(Ray{{-6.f, y + uni(i, 10), 0.f}, normalize(Vec3{1.f, uni(i, 11) - 0.5f, 0.f})});
  }
  const Agreement a = check_against_single_and_brute_force(s, rays);
  CHECK(a.hits > 700);
  CHECK(a.ties < a.hits / 20);  // the rays aimed at shared edges and vertices: some ties
}

TEST_CASE("bvh interleaved: grazing rays in a triangle's plane and a one-triangle scene equal brute force") {
  Scene s;
  add_material(s, MaterialKind::Diffuse, {0.5f, 0.5f, 0.5f});
  s.triangles.push_back(Triangle{{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, 0});
  Rays rays;
  for (std::uint32_t i = 0; i < 600; ++i) {
    const Vec3 p{uni(i, 12) * 2.f, uni(i, 13) * 2.f, 0.f};
    const Vec3 o{uni(i, 14) * 6 - 3, uni(i, 15) * 6 - 3, (i % 4 == 0) ? 0.f : uni(i, 16) * 1e-3f - 5e-4f};
    rays.add(Ray{o, normalize(p - o)});  // in or nearly in the plane: grazing
    rays.add(Ray{{p.x, p.y, 3.f}, {0.f, 0.f, -1.f}});
    rays.add(Ray{{0.f, 0.f, 1.f}, normalize(Vec3{uni(i, 17), uni(i, 18), -1.f})});  // towards the vertex at 0
  }
  check_against_single_and_brute_force(s, rays);
  // Many triangles in one plane: grazing rays cross many leaf boxes of zero thickness.
  add_random_triangles(s, 200, 7);
  for (auto& t : s.triangles) t.v0.z = t.v1.z = t.v2.z = 0.f;
  CHECK(check_against_single_and_brute_force(s, rays).hits > 600);
}

TEST_CASE("bvh interleaved: degenerate triangles among ordinary ones equal brute force") {
  Scene s = soup_with_spheres(800);
  const std::uint32_t first_degenerate = std::uint32_t(s.triangles.size());
  for (int i = 0; i < 300; ++i) {
    const Vec3 a{uni(i, 20) * 20 - 10, uni(i, 21) * 20 - 10, uni(i, 22) * 20 - 10};
    const Vec3 d{uni(i, 23), uni(i, 24), uni(i, 25)};
    if (i % 3 == 0) s.triangles.push_back(Triangle{a, a, a, 0});                     // a point
    else if (i % 3 == 1) s.triangles.push_back(Triangle{a, a + d, a + d * 2.f, 0});  // collinear
    else s.triangles.push_back(Triangle{a, a + d, a, 0});                            // a repeated vertex
  }
  Rays rays;
  for (std::uint32_t i = 0; i < 3000; ++i) {
    const Triangle& t = s.triangles[s.triangles.size() - 1 - (i % 300)];
    // aimed at a degenerate triangle's vertex, or at random
    const Vec3 o{uni(i, 26) * 24 - 12, uni(i, 27) * 24 - 12, uni(i, 28) * 24 - 12};
    rays.add(Ray{o, (i % 2) ? normalize(t.v1 - o) : random_direction(20000 + i)});
  }
  const Agreement a =
      check_against_single_and_brute_force(s, rays, first_degenerate, std::uint32_t(s.triangles.size()));
  CHECK(a.hits > 500);
  CHECK(a.ties < 10);
  CHECK(a.degenerate < 30);  // 1 % of the rays at most
}

TEST_CASE("bvh interleaved: an empty scene misses and fewer rays than lanes are all answered") {
  Scene empty;
  add_material(empty, MaterialKind::Diffuse, {0.5f, 0.5f, 0.5f});
  Rays rays;
  for (std::uint32_t i = 0; i < 5; ++i) rays.add(Ray{{0, 0, 0}, random_direction(i)});
  check_against_single_and_brute_force(empty, rays);
  const Scene s = soup_with_spheres(500);
  for (std::uint32_t n : {0u, 1u, 3u, std::uint32_t(kBvhInterleavedLanes) + 1}) {
    Rays few;
    for (std::uint32_t i = 0; i < n; ++i)
      few.add(Ray{{0, 0, -12}, normalize(Vec3{uni(i, 30) - 0.5f, uni(i, 31) - 0.5f, 1})});
    check_against_single_and_brute_force(s, few);
  }
  // Non-finite rays hit nothing, as one query at a time.
  Rays bad;
  bad.add(Ray{{NAN, 0, 0}, {0, 0, 1}});
  bad.add(Ray{{0, 0, -12}, {0, INFINITY, 1}});
  bad.add(Ray{{0, 0, -12}, {0, 0, 1}});
  check_against_single_and_brute_force(s, bad);
}

TEST_CASE("bounce interleaved: the same photons and results and hits and counts as bounce_photon one by one") {
  const Scene s = cornell_with_spheres();
  WorkCounters built;
  const WholeScene whole = build_whole_scene(s, built);
  const SceneView view = whole.scene_view(s);
  const LightTable lights = build_light_table(s.lights, 3000);
  const BounceParams params{5, 1, 6};
  // The whole scene's box, and a box around part of it (photons leave it: LeftLeaf).
  const AABB half{whole.box.lo, whole.box.lo + whole.box.extent() * 0.6f};
  for (int which = 0; which < 2; ++which) {
    const AABB box = which == 0 ? whole.box : half;
    for (std::uint32_t capacity : {6u, 2u}) {  // 2: some photons run out of hit slots
      const LeafView leaf{box, whole.bvh.view()};
      const std::uint32_t n = 3000;
      std::vector<Photon> together(n), alone(n);
      for (std::uint32_t i = 0; i < n; ++i) together[i] = alone[i] = emit_photon(lights.view(), 5, 1, i);
      std::vector<Hit> slots_together(std::size_t(n) * capacity), slots_alone(std::size_t(n) * capacity);
      std::vector<BounceResult> results(n);
      WorkCounters c_together, c_alone;
      bounce_photons_interleaved(together.data(), n, leaf, view, params, slots_together.data(), capacity,
                                 results.data(), c_together, 0);  // interleaved although the tree is small
      std::uint32_t differ = 0, outcomes[5] = {};
      for (std::uint32_t i = 0; i < n; ++i) {
        const BounceResult r = bounce_photon(alone[i], leaf, view, params,
                                             slots_alone.data() + std::size_t(i) * capacity, capacity, c_alone);
        outcomes[int(r.outcome)]++;
        bool same = r.outcome == results[i].outcome && r.hits_written == results[i].hits_written &&
                    r.interactions == results[i].interactions && same_photon(alone[i], together[i]);
        for (std::uint32_t k = 0; k < r.hits_written && same; ++k)
          same = std::memcmp(&slots_alone[std::size_t(i) * capacity + k],
                             &slots_together[std::size_t(i) * capacity + k], sizeof(Hit)) == 0;
        differ += !same;
      }
      CHECK(differ == 0u);
      CHECK(c_together.photons_bounced == c_alone.photons_bounced);
      CHECK(c_together.bvh_nodes_visited == c_alone.bvh_nodes_visited);
      CHECK(c_together.primitives_tested == c_alone.primitives_tested);
      CHECK(c_together.hits_stored == c_alone.hits_stored);
      CHECK(outcomes[int(BounceOutcome::Absorbed)] > 0u);
      if (capacity == 2u) CHECK(outcomes[int(BounceOutcome::HitBufferFull)] > 0u);
      if (which == 1) CHECK(outcomes[int(BounceOutcome::LeftLeaf)] > 0u);
    }
  }
}
