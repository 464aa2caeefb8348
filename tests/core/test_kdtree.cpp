// SAH k-d partition and master binning.
//
// Reference ("brute force") for the first leaf: over all leaf boxes B hit by intersect_box(B, ray,
// t_min, t_max) -> [t0, t1], the smallest t0; among equal t0, a leaf the ray really enters
// (t1 - t0 > 8*gamma(3)*|t1|: the slab test fattens exits by 2*gamma(3), so a box only touched at t0
// reports t1 = t0*(1+2*gamma(3))) before one it only touches; then the smallest leaf id. Leaf ids are
// depth first, lower side first, so "smallest id" is the k-d rule "a ray lying in a split plane takes
// the lower side". The traversal must agree exactly: same leaf and bit-identical t_enter (both come
// from the same float expression (plane - origin) * (1 / direction)).
// Assumption: no leaf is thinner than ~8 gamma(3) times the distance along the ray (true for these
// scenes, whose split planes sit on bin boundaries of boxes of size >= 1e-3 of the scene).
// Rays that only touch the scene bounds at one point (all candidates zero-length) are excluded from
// the exact comparison: any touched leaf is accepted there.
#include <catch2/catch.hpp>

#include "kdtree.hpp"
#include "scene_loader.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <set>

using namespace gisim;

namespace {

struct Brute {
  LeafEntry entry;
  bool any_entered = false;
};

Brute brute_first_leaf(const Partition& p, const Ray& ray, float t_min, float t_max) {
  Brute b;
  bool best_entered = false;
  const float tol = 8.f * rounding_gamma(3);
  for (std::uint32_t i = 0; i < p.leaves.size(); ++i) {
    float t0, t1;
    if (!intersect_box(p.leaves[i].box, ray, t_min, t_max, &t0, &t1)) continue;
    const bool entered = t1 - t0 > tol * std::fabs(t1);
    b.any_entered = b.any_entered || entered;
    const bool better =
        b.entry.leaf == kNoLeaf || t0 < b.entry.t_enter || (t0 == b.entry.t_enter && entered && !best_entered);
    if (better) {
      b.entry.leaf = i;
      b.entry.t_enter = t0;
      b.entry.t_exit = t1;
      best_entered = entered;
    }
  }
  return b;
}

Vec3 random_unit(std::mt19937& rng) {
  std::normal_distribution<float> n;
  for (;;) {
    const Vec3 v{n(rng), n(rng), n(rng)};
    if (length(v) > 1e-3f) return normalize(v);
  }
}

Vec3 random_in(std::mt19937& rng, const AABB& b, float margin) {
  std::uniform_real_distribution<float> u(0.f, 1.f);
  const Vec3 e = b.extent();
  return Vec3{b.lo.x - margin * e.x + u(rng) * (1 + 2 * margin) * e.x,
              b.lo.y - margin * e.y + u(rng) * (1 + 2 * margin) * e.y,
              b.lo.z - margin * e.z + u(rng) * (1 + 2 * margin) * e.z};
}

Scene random_triangles(std::size_t n, unsigned seed, float size = 0.05f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  Scene s;
  s.materials.push_back(Material{});
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 c{u(rng), u(rng), u(rng)};
    Triangle t;
    t.v0 = c;
    t.v1 = c + Vec3{u(rng), u(rng), u(rng)} * size;
    t.v2 = c + Vec3{u(rng), -u(rng), u(rng)} * size;
    s.triangles.push_back(t);
  }
  return s;
}

// A closed room (12 wall triangles) with clutter, tiny triangles lying in the wall planes and spheres.
Scene room_scene(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  Scene s = random_triangles(300, seed, 0.1f);
  for (auto& t : s.triangles) {
    t.v0 = t.v0 * 8.f + Vec3{1, 1, 1};
    t.v1 = t.v1 * 8.f + Vec3{1, 1, 1};
    t.v2 = t.v2 * 8.f + Vec3{1, 1, 1};
  }
  const Vec3 lo{0, 0, 0}, hi{10, 10, 10};
  auto quad = [&](Vec3 c, Vec3 a, Vec3 b) {
    s.triangles.push_back(Triangle{c, c + a, c + a + b, 0});
    s.triangles.push_back(Triangle{c, c + a + b, c + b, 0});
  };
  quad(lo, Vec3{10, 0, 0}, Vec3{0, 10, 0});
  quad(Vec3{0, 0, 10}, Vec3{10, 0, 0}, Vec3{0, 10, 0});
  quad(lo, Vec3{10, 0, 0}, Vec3{0, 0, 10});
  quad(Vec3{0, 10, 0}, Vec3{10, 0, 0}, Vec3{0, 0, 10});
  quad(lo, Vec3{0, 10, 0}, Vec3{0, 0, 10});
  quad(Vec3{10, 0, 0}, Vec3{0, 10, 0}, Vec3{0, 0, 10});
  // Many small triangles lying in the floor plane y = 0 and in the mid plane x = 5.
  for (int i = 0; i < 200; ++i) {
    const Vec3 c{u(rng) * 9, 0, u(rng) * 9};
    s.triangles.push_back(Triangle{c, c + Vec3{0.5f, 0, 0}, c + Vec3{0, 0, 0.5f}, 0});
    const Vec3 m{5, u(rng) * 9, u(rng) * 9};
    s.triangles.push_back(Triangle{m, m + Vec3{0, 0.5f, 0}, m + Vec3{0, 0, 0.5f}, 0});
  }
  (void)hi;
  for (int i = 0; i < 20; ++i)
    s.spheres.push_back(Sphere{Vec3{1 + 8 * u(rng), 1 + 8 * u(rng), 1 + 8 * u(rng)}, 0.4f, 0});
  return s;
}

// Collects rays of the kinds the brief lists: random, on split planes, in split planes, axis aligned.
std::vector<Ray> test_rays(const Partition& p, std::size_t n_random, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, p.nodes.size() - 1);
  std::uniform_int_distribution<int> axis_pick(0, 5);
  std::vector<Ray> rays;
  for (std::size_t i = 0; i < n_random; ++i) rays.push_back(Ray{random_in(rng, p.bounds, 0.3f), random_unit(rng)});
  std::vector<const KdNode*> interior;
  for (const auto& nd : p.nodes)
    if (!nd.is_leaf()) interior.push_back(&nd);
  const Vec3 axes[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (std::size_t i = 0; i < n_random / 2 && !interior.empty(); ++i) {
    const KdNode& nd = *interior[i % interior.size()];
    Vec3 o = random_in(rng, p.bounds, 0.f);
    o[nd.axis()] = nd.split;
    Vec3 d = random_unit(rng);
    rays.push_back(Ray{o, d});  // origin on a split plane
    Vec3 in_plane = d;
    in_plane[nd.axis()] = 0.f;
    if (length(in_plane) > 0.f) rays.push_back(Ray{o, normalize(in_plane)});  // lying in the plane (grazing)
    rays.push_back(Ray{o, axes[axis_pick(rng)]});                             // axis aligned from a plane
    Vec3 o2 = random_in(rng, p.bounds, 0.2f);
    rays.push_back(Ray{o2, axes[axis_pick(rng)]});  // axis aligned
    // Outside the bounds aiming through a point on the plane, and grazing along a shared face edge.
    Vec3 target = random_in(rng, p.bounds, 0.f);
    target[nd.axis()] = nd.split;
    const Vec3 from = target - d * (2.f * length(p.bounds.extent()));
    rays.push_back(Ray{from, d});
    Vec3 from_in_plane = from;
    from_in_plane[nd.axis()] = nd.split;
    if (length(in_plane) > 0.f) rays.push_back(Ray{from_in_plane, normalize(in_plane)});
    // Negative zero and denormal direction components in the plane's axis (1/d = -inf, +inf).
    Vec3 neg_zero = in_plane;
    neg_zero[nd.axis()] = -0.f;
    if (length(neg_zero) > 0.f) rays.push_back(Ray{o, normalize(neg_zero)});
    Vec3 tiny = in_plane;
    if (length(tiny) > 0.f) {
      tiny = normalize(tiny);
      tiny[nd.axis()] = (i % 2 ? 1.f : -1.f) * 1e-40f;
      rays.push_back(Ray{o, tiny});
    }
    // Through a point on two split planes of different axes (an edge where up to four leaves meet).
    const KdNode& nd2 = *interior[(i * 7 + 3) % interior.size()];
    if (nd2.axis() != nd.axis()) {
      Vec3 edge = target;
      edge[nd2.axis()] = nd2.split;
      rays.push_back(Ray{edge - d * (2.f * length(p.bounds.extent())), d});
      rays.push_back(Ray{edge, d});
    }
  }
  return rays;
}

// Returns the number of rays compared exactly; REQUIREs agreement.
std::size_t check_binning(const Partition& p, const std::vector<Ray>& rays) {
  const KdTreeView view = p.view();
  std::size_t exact = 0;
  WorkCounters wc;
  for (const Ray& ray : rays) {
    const LeafEntry got = first_leaf(view, ray, 0.f, FLT_MAX, &wc);
    const Brute want = brute_first_leaf(p, ray, 0.f, FLT_MAX);
    if (want.entry.leaf == kNoLeaf) {
      INFO("ray o=(" << ray.origin.x << "," << ray.origin.y << "," << ray.origin.z << ") d=(" << ray.direction.x << ","
                     << ray.direction.y << "," << ray.direction.z << ")");
      REQUIRE(got.leaf == kNoLeaf);
      continue;
    }
    INFO("ray o=(" << ray.origin.x << "," << ray.origin.y << "," << ray.origin.z << ") d=(" << ray.direction.x << ","
                   << ray.direction.y << "," << ray.direction.z << ") want leaf " << want.entry.leaf
                   << " t0=" << want.entry.t_enter << " got leaf " << got.leaf << " t0=" << got.t_enter);
    REQUIRE(got.leaf != kNoLeaf);
    if (!want.any_entered) {  // only touches: accept any leaf touched at the same entry
      float t0, t1;
      REQUIRE(intersect_box(p.leaves[got.leaf].box, ray, 0.f, FLT_MAX, &t0, &t1));
      continue;
    }
    REQUIRE(got.leaf == want.entry.leaf);
    REQUIRE(got.t_enter == want.entry.t_enter);
    ++exact;
  }
  CHECK(wc.kd_nodes_visited >= exact);
  return exact;
}

bool box_contains_closed(const AABB& b, Vec3 p) { return b.contains(p); }

// Every point of every kept primitive lies in a leaf that references it, and every leaf whose
// interior contains such a point references it (a slave finds all geometry inside its leaf), as does
// every leaf with the point on a face that the primitive lies flat in.
void check_coverage(const Scene& s, const Partition& p, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  std::set<std::uint32_t> dropped(p.report.dropped_non_finite.begin(), p.report.dropped_non_finite.end());
  dropped.insert(p.report.dropped_degenerate.begin(), p.report.dropped_degenerate.end());
  std::vector<std::set<std::uint32_t>> refs(p.leaves.size());
  for (std::uint32_t l = 0; l < p.leaves.size(); ++l) {
    const auto ids = p.primitives_of_leaf(l);
    refs[l].insert(ids.begin(), ids.end());
    CHECK(std::is_sorted(ids.begin(), ids.end()));
  }
  std::size_t checked = 0;
  for (std::uint32_t id = 0; id < s.primitive_count(); ++id) {
    if (dropped.count(id)) continue;
    std::vector<Vec3> pts;
    AABB bb;
    if (id < s.triangles.size()) {
      const Triangle& t = s.triangles[id];
      bb = bounds_of(t);
      pts = {t.v0, t.v1, t.v2, (t.v0 + t.v1) * 0.5f, (t.v0 + t.v1 + t.v2) * (1.f / 3.f)};
      for (int k = 0; k < 6; ++k) {
        float a = u(rng), b = u(rng);
        if (a + b > 1.f) {
          a = 1.f - a;
          b = 1.f - b;
        }
        pts.push_back(t.v0 + (t.v1 - t.v0) * a + (t.v2 - t.v0) * b);
      }
    } else {
      const Sphere& sp = s.spheres[id - s.triangles.size()];
      bb = bounds_of(sp);
      for (int k = 0; k < 8; ++k) pts.push_back(sp.center + random_unit(rng) * sp.radius);
    }
    for (Vec3 q : pts) {
      q = vmin(vmax(q, bb.lo), bb.hi);  // rounding may push a sample an ulp outside its own bounds
      bool in_referencing_leaf = false;
      for (std::uint32_t l = 0; l < p.leaves.size(); ++l) {
        const bool has = refs[l].count(id) > 0;
        if (has && box_contains_closed(p.leaves[l].box, q)) in_referencing_leaf = true;
        // A photon in leaf l can meet the primitive at q when q is inside l, or on a face of l that
        // the primitive lies flat in (planar primitive in a split plane): then l must hold it.
        const AABB& lb = p.leaves[l].box;
        bool must = box_contains_closed(lb, q);
        for (int a = 0; a < 3 && must; ++a)
          if ((q[a] == lb.lo[a] || q[a] == lb.hi[a]) && bb.lo[a] != bb.hi[a]) must = false;
        if (must) {
          INFO("primitive " << id << " point inside (or flat on a face of) leaf " << l
                            << " which does not reference it");
          REQUIRE(has);
        }
      }
      INFO("primitive " << id);
      REQUIRE(in_referencing_leaf);
      ++checked;
    }
  }
  CHECK(checked > 0);
}

void check_slave_map(const Partition& p, std::uint32_t slaves) {
  REQUIRE(p.slave_count == slaves);
  std::vector<std::uint64_t> load(slaves, 0);
  std::vector<int> count(slaves, 0);
  for (std::size_t l = 0; l < p.leaves.size(); ++l) {
    REQUIRE(p.leaves[l].slave < slaves);
    if (l > 0) REQUIRE(p.leaves[l].slave >= p.leaves[l - 1].slave);  // contiguous
    load[p.leaves[l].slave] += p.leaves[l].primitive_count;
    ++count[p.leaves[l].slave];
  }
  std::uint64_t total = 0, max_leaf = 0;
  for (const auto& l : p.leaves) {
    total += l.primitive_count;
    max_leaf = std::max<std::uint64_t>(max_leaf, l.primitive_count);
  }
  for (std::uint32_t s = 0; s < slaves; ++s) {
    REQUIRE(count[s] >= 1);
    // Optimal contiguous bottleneck is below mean + largest leaf.
    REQUIRE(load[s] <= total / slaves + max_leaf);
  }
}

}  // namespace

TEST_CASE("k-d partition honours requested leaf counts and covers every primitive") {
  const Scene s = random_triangles(2000, 7);
  for (std::uint32_t n : {1u, 2u, 3u, 8u, 64u}) {
    const Partition p = build_partition(s, n);
    INFO(p.report.summary());
    REQUIRE(p.leaves.size() == n);
    REQUIRE(p.nodes.size() == 2 * n - 1);
    REQUIRE(p.report.valid_primitives == 2000);
    REQUIRE(p.report.total_references == p.leaf_primitives.size());
    REQUIRE(p.report.total_references >= 2000);
    check_slave_map(p, n);
    check_coverage(s, p, 11);
    // Leaves tile the root: their volumes add up to the root's.
    double vol = 0;
    for (const auto& l : p.leaves) vol += double(l.box.extent().x) * l.box.extent().y * l.box.extent().z;
    const Vec3 e = p.bounds.extent();
    CHECK(vol == Approx(double(e.x) * e.y * e.z).epsilon(1e-5));
  }
  // Fewer slaves than leaves: contiguous, balanced, each slave at least one leaf.
  PartitionOptions o;
  o.leaf_count = 64;
  o.slave_count = 5;
  const Partition p = build_partition(s, o);
  check_slave_map(p, 5);
  std::size_t held = 0;
  for (std::uint32_t k = 0; k < 5; ++k) {
    const auto ids = p.primitives_of_slave(k);
    held += ids.size();
    const SlaveScene sub = extract_slave_scene(s, p, k);
    REQUIRE(sub.global_id == ids);
    REQUIRE(sub.scene.primitive_count() == ids.size());
    for (std::size_t i = 0; i < ids.size(); ++i) REQUIRE(sub.scene.triangles[i].v0 == s.triangles[ids[i]].v0);
  }
  CHECK(held >= 2000);
  // Deterministic.
  const Partition q = build_partition(s, o);
  REQUIRE(q.leaf_primitives == p.leaf_primitives);
  for (std::size_t i = 0; i < p.nodes.size(); ++i)
    REQUIRE((q.nodes[i].meta == p.nodes[i].meta && q.nodes[i].split == p.nodes[i].split));
}

TEST_CASE("first leaf equals brute force over all leaf boxes") {
  for (std::uint32_t n : {1u, 2u, 3u, 8u, 64u}) {
    const Scene s = random_triangles(3000, 100 + n);
    const Partition p = build_partition(s, n);
    const auto rays = test_rays(p, 3000, 5 + n);
    const std::size_t exact = check_binning(p, rays);
    CHECK(exact > rays.size() / 3);
  }
}

TEST_CASE("binning of a room with walls, in-plane triangles and spheres") {
  const Scene s = room_scene(3);
  const Partition p = build_partition(s, 64);
  INFO(p.report.summary());
  check_coverage(s, p, 4);
  check_binning(p, test_rays(p, 4000, 9));
  // The wall and in-plane triangles lie in planes that splits also use; at least one of them
  // must have been referenced on both sides (flat primitives go to both children).
  CHECK(p.report.straddling_references > 0);
}

TEST_CASE("ray starting inside a leaf gets that leaf, and missing rays get no leaf") {
  const Scene s = random_triangles(1000, 21);
  const Partition p = build_partition(s, 8);
  const KdTreeView v = p.view();
  for (std::uint32_t l = 0; l < p.leaves.size(); ++l) {
    const Vec3 c = p.leaves[l].box.centre();
    const LeafEntry e = first_leaf(v, Ray{c, normalize(Vec3{0.3f, -0.5f, 0.8f})}, nullptr);
    REQUIRE(e.leaf == l);
    REQUIRE(e.t_enter == 0.f);
    REQUIRE(e.t_exit > 0.f);
  }
  // Leaving the scene: origin outside, pointing away; parallel and outside a slab.
  const Vec3 far = p.bounds.hi + Vec3{1, 1, 1};
  CHECK(first_leaf(v, Ray{far, Vec3{1, 0, 0}}, nullptr).leaf == kNoLeaf);
  CHECK(first_leaf(v, Ray{far, normalize(Vec3{1, 1, 1})}, nullptr).leaf == kNoLeaf);
  CHECK(first_leaf(v, Ray{Vec3{0.5f, 0.5f, far.z}, Vec3{1, 0, 0}}, nullptr).leaf == kNoLeaf);
  // The walk counts the nodes it visits (root + one per level down to the leaf).
  WorkCounters wc;
  first_leaf(v, Ray{p.leaves[0].box.centre(), Vec3{0, 0, 1}}, &wc);
  CHECK(wc.kd_nodes_visited >= 2);
}

TEST_CASE("walking leaf_exit and next_leaf visits the entered leaves in order, once each") {
  const Scene s = room_scene(8);
  const Partition p = build_partition(s, 64);
  const KdTreeView v = p.view();
  const auto rays = test_rays(p, 1500, 17);
  for (const Ray& ray : rays) {
    // Brute force: leaves really entered (positive length), sorted by entry.
    std::vector<std::pair<float, std::uint32_t>> want;
    for (std::uint32_t l = 0; l < p.leaves.size(); ++l) {
      float t0, t1;
      if (!(intersect_box(p.leaves[l].box, ray, 0.f, FLT_MAX, &t0, &t1) &&
            t1 - t0 > 8.f * rounding_gamma(3) * std::fabs(t1)))
        continue;
      // A ray lying in a split plane belongs to the lower side: skip leaves it only grazes on their lower face.
      bool grazes_lower_face = false;
      for (int a = 0; a < 3; ++a)
        grazes_lower_face =
            grazes_lower_face || (!is_finite(1.f / ray.direction[a]) && ray.origin[a] == p.leaves[l].box.lo[a] &&
                                  p.leaves[l].box.lo[a] > p.bounds.lo[a]);
      if (!grazes_lower_face) want.emplace_back(t0, l);
    }
    std::vector<std::uint32_t> walk;
    float last_enter = -1.f;
    LeafEntry e = first_leaf(v, ray, nullptr);
    while (e.leaf != kNoLeaf && walk.size() <= p.leaves.size()) {
      REQUIRE(e.t_enter >= last_enter);  // in order along the ray
      REQUIRE(e.t_exit >= e.t_enter);
      last_enter = e.t_enter;
      walk.push_back(e.leaf);
      e = next_leaf(v, ray, leaf_exit(v, e.leaf, ray, e.t_enter), nullptr);
    }
    INFO("ray o=(" << ray.origin.x << "," << ray.origin.y << "," << ray.origin.z << ") d=(" << ray.direction.x << ","
                   << ray.direction.y << "," << ray.direction.z << ")");
    REQUIRE(walk.size() <= p.leaves.size());
    std::set<std::uint32_t> seen(walk.begin(), walk.end());
    REQUIRE(seen.size() == walk.size());  // no leaf twice: the hand-off always makes progress
    // Every leaf entered with positive length is walked.
    for (const auto& w : want) {
      INFO("missing leaf " << w.second << " entered at " << w.first);
      REQUIRE(seen.count(w.second));
    }
  }
}

TEST_CASE("skip_empty passes over leaves without primitives") {
  Scene s;
  s.materials.push_back(Material{});
  s.triangles.push_back(Triangle{Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}, 0});
  s.spheres.push_back(Sphere{Vec3{10, 0.5f, 0.5f}, 0.5f, 0});
  const Partition p = build_partition(s, 16);
  REQUIRE(p.leaves.size() == 16);
  std::size_t empty = 0;
  for (const auto& l : p.leaves) empty += l.primitive_count == 0;
  REQUIRE(empty > 0);
  const KdTreeView v = p.view();
  const Ray ray{Vec3{-1, 0.25f, 0.f}, Vec3{1, 0, 0}};
  const LeafEntry any = first_leaf(v, ray, 0.f, FLT_MAX, nullptr, false);
  const LeafEntry full = first_leaf(v, ray, 0.f, FLT_MAX, nullptr, true);
  REQUIRE(full.leaf != kNoLeaf);
  REQUIRE(p.leaves[full.leaf].primitive_count > 0);
  CHECK(full.t_enter >= any.t_enter);
  // Brute force: the first non-empty leaf entered.
  float best = FLT_MAX;
  std::uint32_t best_leaf = kNoLeaf;
  for (std::uint32_t l = 0; l < p.leaves.size(); ++l) {
    float t0, t1;
    if (p.leaves[l].primitive_count && intersect_box(p.leaves[l].box, ray, 0.f, FLT_MAX, &t0, &t1) && t0 < best) {
      best = t0;
      best_leaf = l;
    }
  }
  CHECK(full.leaf == best_leaf);
}

TEST_CASE("degenerate scenes build in bounded time, report what was dropped, and still bin exactly") {
  using clock = std::chrono::steady_clock;
  SECTION("all coplanar") {
    Scene s = random_triangles(3000, 31);
    for (auto& t : s.triangles) t.v0.z = t.v1.z = t.v2.z = 0.5f;
    const auto t0 = clock::now();
    const Partition p = build_partition(s, 64);
    CHECK(std::chrono::duration<double>(clock::now() - t0).count() < 5.0);
    REQUIRE(p.leaves.size() == 64);
    REQUIRE(p.bounds.extent().z == 0.f);
    check_coverage(s, p, 1);
    check_binning(p, test_rays(p, 2000, 2));
  }
  SECTION("10,000 identical triangles") {
    Scene s;
    s.materials.push_back(Material{});
    for (int i = 0; i < 10000; ++i)
      s.triangles.push_back(Triangle{Vec3{0, 0, 0}, Vec3{1, 0.2f, 0}, Vec3{0.3f, 1, 0.5f}, 0});
    const auto t0 = clock::now();
    const Partition p = build_partition(s, 64);
    CHECK(std::chrono::duration<double>(clock::now() - t0).count() < 5.0);
    INFO(p.report.summary());
    REQUIRE(p.leaves.size() == 64);
    CHECK(p.report.bad_refines + p.report.forced_splits > 0);
    CHECK(p.report.max_depth <= std::size_t(kKdMaxDepth));
    CHECK(p.report.total_references <= 64u * 10000u);
    check_binning(p, test_rays(p, 2000, 3));
  }
  SECTION("NaN, Inf and zero-area triangles are dropped and listed") {
    Scene s = random_triangles(500, 41);
    s.triangles[3].v1.x = NAN;
    s.triangles[10].v2.y = INFINITY;
    s.triangles[11].v0.z = -INFINITY;
    s.triangles[20].v2 = s.triangles[20].v1;                                // two equal vertices
    s.triangles[21].v2 = (s.triangles[21].v0 + s.triangles[21].v1) * 0.5f;  // collinear (exact midpoint)
    s.triangles[21].v2 = Vec3{s.triangles[21].v0.x, s.triangles[21].v0.y, s.triangles[21].v0.z};
    s.spheres.push_back(Sphere{Vec3{0.5f, 0.5f, 0.5f}, 0.f, 0});
    s.spheres.push_back(Sphere{Vec3{NAN, 0.5f, 0.5f}, 0.1f, 0});
    s.spheres.push_back(Sphere{Vec3{0.5f, 0.5f, 0.5f}, 0.1f, 0});
    const Partition p = build_partition(s, 8);
    INFO(p.report.summary());
    CHECK(p.report.dropped_non_finite == std::vector<std::uint32_t>{3, 10, 11, 501});
    CHECK(p.report.dropped_degenerate == std::vector<std::uint32_t>{20, 21, 500});
    CHECK(p.report.valid_primitives == 500 + 3 - 7);
    for (std::uint32_t id : p.leaf_primitives) {
      CHECK(id != 3);
      CHECK(id != 501);
    }
    CHECK(all_finite(p.bounds.lo));
    CHECK(all_finite(p.bounds.hi));
    check_coverage(s, p, 5);
    check_binning(p, test_rays(p, 2000, 6));
  }
  SECTION("huge finite coordinates do not overflow the SAH") {
    Scene s = random_triangles(500, 51);
    for (auto& t : s.triangles) {
      t.v0 = t.v0 * 3e37f - Vec3{1.5e37f, 1.5e37f, 1.5e37f};
      t.v1 = t.v1 * 3e37f - Vec3{1.5e37f, 1.5e37f, 1.5e37f};
      t.v2 = t.v2 * 3e37f - Vec3{1.5e37f, 1.5e37f, 1.5e37f};
    }
    const Partition p = build_partition(s, 16);
    REQUIRE(p.leaves.size() == 16);
    CHECK(p.report.valid_primitives == 500);
  }
  SECTION("far from the origin (coordinates ~1e5) binning is still exact") {
    Scene s = random_triangles(2000, 71);
    for (auto& t : s.triangles)
      for (Vec3* v : {&t.v0, &t.v1, &t.v2}) *v = *v * 50.f + Vec3{1e5f, -2e5f, 3e5f};
    const Partition p = build_partition(s, 64);
    REQUIRE(p.leaves.size() == 64);
    check_coverage(s, p, 72);
    check_binning(p, test_rays(p, 2000, 73));
  }
  SECTION("an empty scene has one empty leaf and every ray misses it") {
    Scene s;
    const Partition p = build_partition(s, 1);
    REQUIRE(p.leaves.size() == 1);
    CHECK(first_leaf(p.view(), Ray{Vec3{0, 0, 0}, Vec3{1, 0, 0}}, nullptr).leaf == kNoLeaf);
    CHECK_THROWS_AS(build_partition(s, 4), std::runtime_error);
  }
  SECTION("bad options are rejected") {
    Scene s = random_triangles(10, 1);
    CHECK_THROWS_AS(build_partition(s, 0), std::invalid_argument);
    PartitionOptions o;
    o.leaf_count = 2;
    o.slave_count = 3;
    CHECK_THROWS_AS(build_partition(s, o), std::invalid_argument);
  }
}

TEST_CASE("shipped scenes partition for 1..64 slaves and bin exactly") {
  for (const char* name : {"cornell_box.json", "cornell_mirror_glass.json", "specular_spheres_room.json"}) {
    const Scene s = load_scene(std::string(GISIM_SOURCE_DIR) + "/scenarios/scenes/" + name);
    for (std::uint32_t n : {1u, 4u, 16u, 64u}) {
      const Partition p = build_partition(s, n);
      INFO(name << " leaves " << n << ": " << p.report.summary());
      REQUIRE(p.leaves.size() == n);
      REQUIRE(p.report.valid_primitives == s.primitive_count());
      check_coverage(s, p, n);
      check_binning(p, test_rays(p, 1000, n));
    }
  }
}

TEST_CASE("a wall lying in the split plane is held by the leaves on both sides") {
  // Clutter on both sides of x = 0.5, x in [0, 0.49] and [0.51, 1] (pinned by walls at x = 0 and 1), and a
  // wall (2 triangles) in the plane x = 0.5, the only bin boundary in the gap: the SAH cut is x = 0.5.
  Scene s = random_triangles(400, 61, 0.02f);
  for (auto& t : s.triangles) {
    const bool low = t.v0.x < 0.5f;
    for (Vec3* v : {&t.v0, &t.v1, &t.v2}) {
      const float x = std::fmin(std::fmax(v->x, 0.f), 1.f);
      v->x = low ? std::fmin(x, 0.49f) : std::fmax(x, 0.51f);
    }
  }
  s.triangles.push_back(Triangle{Vec3{0, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 1, 1}, 0});
  s.triangles.push_back(Triangle{Vec3{1, 0, 0}, Vec3{1, 1, 0}, Vec3{1, 1, 1}, 0});
  const std::uint32_t wall = std::uint32_t(s.triangles.size());
  s.triangles.push_back(Triangle{Vec3{0.5f, 0, 0}, Vec3{0.5f, 1, 0}, Vec3{0.5f, 1, 1}, 0});
  s.triangles.push_back(Triangle{Vec3{0.5f, 0, 0}, Vec3{0.5f, 1, 1}, Vec3{0.5f, 0, 1}, 0});
  const Partition p = build_partition(s, 2);
  REQUIRE(p.nodes[0].axis() == 0);
  REQUIRE(p.nodes[0].split == 0.5f);
  for (std::uint32_t l = 0; l < 2; ++l) {
    const auto ids = p.primitives_of_leaf(l);
    CHECK(std::count(ids.begin(), ids.end(), wall) == 1);
    CHECK(std::count(ids.begin(), ids.end(), wall + 1) == 1);
  }
  CHECK(p.report.straddling_references >= 2);
  check_coverage(s, p, 62);
  check_binning(p, test_rays(p, 1000, 63));
}

TEST_CASE("slab test treats +0, -0 and denormal direction components alike (shared geometry.hpp)") {
  AABB b;
  b.lo = Vec3{0, 0, 0};
  b.hi = Vec3{1, 1, 1};
  for (float zero : {0.f, -0.f, 1e-40f, -1e-40f}) {
    for (float y : {0.f, 0.5f, 1.f}) {  // on the lower face, inside, on the upper face
      float t0 = -1, t1 = -1;
      INFO("zero component " << zero << ", origin y " << y);
      REQUIRE(intersect_box(b, Ray{Vec3{-1, y, 0.5f}, Vec3{1, zero, 0}}, 0.f, FLT_MAX, &t0, &t1));
      CHECK(t0 == 1.f);
      CHECK(t1 >= 2.f);
    }
    float t0, t1;
    CHECK_FALSE(intersect_box(b, Ray{Vec3{-1, 1.0001f, 0.5f}, Vec3{1, zero, 0}}, 0.f, FLT_MAX, &t0, &t1));
    CHECK_FALSE(intersect_box(b, Ray{Vec3{-1, -0.0001f, 0.5f}, Vec3{1, zero, 0}}, 0.f, FLT_MAX, &t0, &t1));
  }
}

TEST_CASE("fuzz: grid-snapped scenes and rays (coincident planes, faces and edges) bin exactly") {
  // Vertices, ray origins and many directions snapped to a 1/8 grid on [0, 1]^3 (pinned by two corner
  // triangles), so primitives lie in bin boundaries and rays start on, run along and cross split
  // planes, faces and edges far more often than with random floats.
  std::mt19937 rng(2024);
  std::uniform_int_distribution<int> g(0, 8), dir_pick(-1, 1), leaf_pick(1, 100);
  for (int round = 0; round < 12; ++round) {
    Scene s;
    s.materials.push_back(Material{});
    s.triangles.push_back(Triangle{Vec3{0, 0, 0}, Vec3{0.125f, 0, 0}, Vec3{0, 0.125f, 0}, 0});
    s.triangles.push_back(Triangle{Vec3{1, 1, 1}, Vec3{0.875f, 1, 1}, Vec3{1, 0.875f, 1}, 0});
    auto q = [&] { return Vec3{g(rng) / 8.f, g(rng) / 8.f, g(rng) / 8.f}; };
    for (int i = 0; i < 300; ++i) s.triangles.push_back(Triangle{q(), q(), q(), 0});  // some degenerate
    for (int i = 0; i < 20; ++i) s.spheres.push_back(Sphere{q(), 0.125f, 0});
    const std::uint32_t leaves = std::uint32_t(leaf_pick(rng));
    const Partition p = build_partition(s, leaves);
    INFO("round " << round << ", " << leaves << " leaves: " << p.report.summary());
    REQUIRE(p.leaves.size() == leaves);
    check_coverage(s, p, unsigned(round));
    std::vector<Ray> rays = test_rays(p, 500, unsigned(round) + 100);
    for (int i = 0; i < 1500; ++i) {
      Vec3 d{float(dir_pick(rng)), float(dir_pick(rng)), float(dir_pick(rng))};
      if (!(length(d) > 0.f)) d = Vec3{0, -0.f, 1};
      const Vec3 o = q() * 1.25f - Vec3{0.125f, 0.125f, 0.125f};
      rays.push_back(Ray{o, normalize(d)});
    }
    const std::size_t exact = check_binning(p, rays);
    CHECK(exact > rays.size() / 2);  // the rest miss the scene or only touch it
  }
}

TEST_CASE("exact triangle clipping drops references to leaves a triangle does not reach") {
  // Long thin diagonal triangles: their boxes cover many leaves the triangles never enter.
  Scene s;
  s.materials.push_back(Material{});
  std::mt19937 rng(81);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  for (int i = 0; i < 300; ++i) {
    const Vec3 a{u(rng), u(rng), u(rng)}, b{u(rng), u(rng), u(rng)};
    s.triangles.push_back(Triangle{a, b, a + Vec3{0.01f, 0.01f, 0.f}, 0});
  }
  PartitionOptions o;
  o.leaf_count = 64;
  const Partition exact = build_partition(s, o);
  o.exact_triangle_clipping = false;
  const Partition boxes = build_partition(s, o);
  INFO("exact: " << exact.report.summary() << "\nboxes: " << boxes.report.summary());
  CHECK(exact.report.total_references < boxes.report.total_references * 9 / 10);
  check_coverage(s, exact, 82);
  check_coverage(s, boxes, 83);
  check_binning(exact, test_rays(exact, 1000, 84));
}

TEST_CASE("first leaf agrees with an independent point location in double precision") {
  // Reference that shares no code with the walk or intersect_box: enter the root box in double, step
  // a little (delta) past the entry and find the leaf box containing that point. Rays whose point lies
  // within 2*delta of a leaf face (the ray may cross a plane right after entering) or that graze the
  // root are skipped as ties; the rest must agree exactly.
  const Scene s = random_triangles(3000, 91);
  const Partition p = build_partition(s, 64);
  const KdTreeView v = p.view();
  std::mt19937 rng(92);
  const double scale = length(p.bounds.extent());
  const double delta = 1e-5 * scale;
  std::size_t compared = 0, skipped = 0;
  for (int i = 0; i < 20000; ++i) {
    const Ray ray{random_in(rng, p.bounds, 0.2f), random_unit(rng)};
    double t0 = 0.0, t1 = 1e300;
    for (int a = 0; a < 3; ++a) {
      const double o = ray.origin[a], d = ray.direction[a];
      const double ta = (double(p.bounds.lo[a]) - o) / d, tb = (double(p.bounds.hi[a]) - o) / d;
      t0 = std::max(t0, std::min(ta, tb));
      t1 = std::min(t1, std::max(ta, tb));
    }
    const LeafEntry got = first_leaf(v, ray, nullptr);
    if (t1 - t0 < 4 * delta) {  // misses, or grazes the root: the float walk may see a touch
      if (t1 < t0 - 4 * delta) REQUIRE(got.leaf == kNoLeaf);
      ++skipped;
      continue;
    }
    const double tp = t0 + delta;
    double q[3];
    for (int a = 0; a < 3; ++a) q[a] = double(ray.origin[a]) + tp * double(ray.direction[a]);
    std::uint32_t found = kNoLeaf;
    bool near_face = false;
    for (std::uint32_t l = 0; l < p.leaves.size(); ++l) {
      const AABB& b = p.leaves[l].box;
      bool inside = true;
      for (int a = 0; a < 3; ++a) inside = inside && q[a] >= b.lo[a] && q[a] <= b.hi[a];
      if (!inside) continue;
      found = l;
      for (int a = 0; a < 3; ++a) near_face = near_face || q[a] - b.lo[a] < 2 * delta || b.hi[a] - q[a] < 2 * delta;
    }
    if (near_face) {
      ++skipped;
      continue;
    }
    INFO("ray " << i);
    REQUIRE(found != kNoLeaf);
    REQUIRE(got.leaf == found);
    REQUIRE(double(got.t_enter) == Approx(t0).margin(1e-5 * scale));
    ++compared;
  }
  INFO("compared " << compared << ", skipped " << skipped);
  CHECK(compared > 5000);  // the rest mostly start outside and miss (or, rarely, tie)
}
