#include <catch2/catch.hpp>

#include "bounce.hpp"
#include "emission.hpp"
#include "test_scenes.hpp"

#include <cmath>
#include <cstring>
#include <map>

using namespace gisim;
using namespace gisim::testing;

namespace {

struct Traced {
  std::vector<Hit> hits;
  Photon last;
  BounceOutcome outcome;
};

Traced trace_whole(const WholeScene& w, const SceneView& sv, const BounceParams& bp, Photon p, WorkCounters& wc) {
  Traced t;
  t.hits.resize(bp.max_bounces + 1);
  const BounceResult r =
      bounce_whole_scene(p, w.leaf_view(), sv, bp, t.hits.data(), static_cast<std::uint32_t>(t.hits.size()), wc);
  t.hits.resize(r.hits_written);
  t.last = p;
  t.outcome = r.outcome;
  return t;
}

bool same_bits(const Hit& a, const Hit& b) {
  return std::memcmp(&a.position, &b.position, sizeof(Vec3)) == 0 &&
         std::memcmp(&a.incoming, &b.incoming, sizeof(Vec3)) == 0 &&
         std::memcmp(&a.normal, &b.normal, sizeof(Vec3)) == 0 && std::memcmp(&a.power, &b.power, sizeof(Vec3)) == 0 &&
         a.photon_id == b.photon_id && a.bounce == b.bounce && a.flags == b.flags;
}

// Stand-in for the SAH k-d partition: the padded scene box cut at given planes into a grid of boxes;
// each box's BVH holds the primitives whose bounds overlap it (closed intervals); the next box along
// a ray is found by brute force: the box with the smallest entry among those whose exit lies beyond
// the photon's t_min.
struct StandInPartition {
  std::vector<AABB> boxes;
  std::vector<Lbvh> bvhs;

  static std::vector<float> cuts(float lo, float hi, std::vector<float> inner) {
    std::vector<float> c{lo};
    for (float x : inner) c.push_back(x);
    c.push_back(hi);
    return c;
  }
  StandInPartition(const Scene& s, const AABB& outer, std::vector<float> xs, std::vector<float> ys,
                   std::vector<float> zs, WorkCounters& wc) {
    const GeometryView g = geometry_view(s);
    const auto cx = cuts(outer.lo.x, outer.hi.x, xs), cy = cuts(outer.lo.y, outer.hi.y, ys),
               cz = cuts(outer.lo.z, outer.hi.z, zs);
    for (std::size_t i = 0; i + 1 < cx.size(); ++i)
      for (std::size_t j = 0; j + 1 < cy.size(); ++j)
        for (std::size_t k = 0; k + 1 < cz.size(); ++k) {
          AABB b;
          b.lo = {cx[i], cy[j], cz[k]};
          b.hi = {cx[i + 1], cy[j + 1], cz[k + 1]};
          std::vector<std::uint32_t> ids;
          for (std::uint32_t p = 0; p < s.primitive_count(); ++p) {
            const AABB pb = primitive_bounds(g, p);
            if (pb.lo.x <= b.hi.x && pb.hi.x >= b.lo.x && pb.lo.y <= b.hi.y && pb.hi.y >= b.lo.y && pb.lo.z <= b.hi.z &&
                pb.hi.z >= b.lo.z)
              ids.push_back(p);
          }
          boxes.push_back(b);
          bvhs.push_back(build_lbvh(g, ids, wc));
        }
  }
  int next_box(const Photon& p) const {
    int best = -1;
    float best_t0 = FLT_MAX;
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      float t0, t1;
      if (intersect_box(boxes[i], Ray{p.origin, p.direction}, 0.f, FLT_MAX, &t0, &t1) && t1 > p.t_min && t0 < best_t0) {
        best = static_cast<int>(i);
        best_t0 = t0;
      }
    }
    return best;
  }
  // Bounces a photon leaf by leaf with hand-offs; counts hand-offs.
  Traced trace(const SceneView& sv, const BounceParams& bp, Photon p, WorkCounters& wc, int& handoffs) const {
    Traced t;
    std::vector<Hit> buf(bp.max_bounces + 1);
    for (int guard = 0; guard < 10000; ++guard) {
      const int b = next_box(p);
      if (b < 0) {
        t.outcome = BounceOutcome::Escaped;
        t.last = p;
        return t;
      }
      const BounceResult r = bounce_photon(p, LeafView{boxes[b], bvhs[b].view()}, sv, bp, buf.data(),
                                           static_cast<std::uint32_t>(buf.size()), wc);
      t.hits.insert(t.hits.end(), buf.begin(), buf.begin() + r.hits_written);
      if (r.outcome != BounceOutcome::LeftLeaf) {
        t.outcome = r.outcome;
        t.last = p;
        return t;
      }
      ++handoffs;
    }
    FAIL("photon handed on forever");
    return t;
  }
};

}  // namespace

TEST_CASE("bounce: sphere furnace stores (1 - a^B)/(1 - a) photons per emitted photon") {
  for (float a : {0.3f, 0.5f, 0.9f}) {
    for (std::uint32_t B : {1u, 3u, 10u}) {
      Scene s;
      add_material(s, MaterialKind::Diffuse, {a, a, a});
      s.spheres.push_back(Sphere{{1, 2, 3}, 2.f, 0});
      s.lights.push_back(point_at({1, 2, 3}));
      WorkCounters wc;
      const WholeScene w = build_whole_scene(s, wc);
      const SceneView sv = w.scene_view(s);
      const std::uint32_t N = 100000;
      const LightTable lt = build_light_table(s.lights, N);
      const BounceParams bp{11, 0, B};
      std::uint64_t stored = 0;
      std::map<BounceOutcome, std::uint64_t> outcomes;
      for (std::uint32_t i = 0; i < N; ++i) {
        const Traced t = trace_whole(w, sv, bp, emit_photon(lt.view(), 11, 0, i), wc);
        stored += t.hits.size();
        outcomes[t.outcome]++;
        for (const Hit& h : t.hits) {
          REQUIRE(std::fabs(length(h.position - Vec3{1, 2, 3}) - 2.f) < 1e-5f);
          REQUIRE(dot(h.incoming, h.normal) < 0.f);
          REQUIRE(h.power.x == 1.f / N);  // grey albedo: power kept exactly
        }
      }
      // K = min(G, B); E[K] = sum_{j<=B} a^(j-1); E[K^2] = sum (2j - 1) a^(j-1)
      double m = 0, m2 = 0;
      for (std::uint32_t j = 1; j <= B; ++j) {
        m += std::pow(a, j - 1.0);
        m2 += (2.0 * j - 1) * std::pow(a, j - 1.0);
      }
      const double sigma = std::sqrt((m2 - m * m) / N);
      INFO("a = " << a << " B = " << B << " stored/emitted = " << double(stored) / N << " expected " << m);
      CHECK(m == Approx((1 - std::pow(a, B)) / (1 - a)));
      CHECK(std::fabs(double(stored) / N - m) <= 5 * sigma + 1e-12);
      CHECK(outcomes[BounceOutcome::Escaped] == 0u);
      CHECK(outcomes[BounceOutcome::Absorbed] + outcomes[BounceOutcome::CutAtLimit] == N);  // nothing lost
      CHECK(wc.hits_stored == stored);
    }
  }
}

TEST_CASE("bounce: glass slab at normal incidence transmits (1 - R0)/(1 + R0) of photons") {
  Scene s;
  const std::uint32_t glass = add_material(s, MaterialKind::Glass, {1, 1, 1}, 1.5f);
  add_quad(s, {-50, -50, 0}, {-50, 50, 0}, {50, 50, 0}, {50, -50, 0}, glass);  // z = 0, outward -z
  add_quad(s, {-50, -50, 1}, {50, -50, 1}, {50, 50, 1}, {-50, 50, 1}, glass);  // z = 1, outward +z
  Light L;
  L.kind = LightKind::Spot;
  L.position = {0.3f, 0.2f, -1.f};
  L.direction = {0, 0, 1};
  L.cos_cutoff = 1.f;  // a beam: every photon exactly along +z
  s.lights.push_back(L);
  WorkCounters wc;
  const WholeScene w = build_whole_scene(s, wc);
  const SceneView sv = w.scene_view(s);
  const std::uint32_t N = 200000;
  const LightTable lt = build_light_table(s.lights, N);
  const BounceParams bp{5, 0, 200};
  std::uint64_t through = 0, back = 0, other = 0;
  for (std::uint32_t i = 0; i < N; ++i) {
    const Traced t = trace_whole(w, sv, bp, emit_photon(lt.view(), 5, 0, i), wc);
    CHECK(t.hits.empty());
    if (t.outcome != BounceOutcome::Escaped) ++other;
    else if (t.last.direction.z > 0.f) ++through;
    else ++back;
    REQUIRE(t.last.power.x == 1.f / N);  // clear glass: no loss
  }
  const double R0 = 0.04, T = (1 - R0) / (1 + R0);
  const double sigma = std::sqrt(T * (1 - T) / N);
  INFO("transmitted " << double(through) / N << " expected " << T << " sigma " << sigma);
  CHECK(std::fabs(double(through) / N - T) < 5 * sigma);
  CHECK(other == 0u);
  CHECK(through + back == N);
}

TEST_CASE("bounce: first hits per triangle of a plane match Van Oosterom-Strackee solid angles") {
  Scene s;
  add_material(s, MaterialKind::Diffuse, {0, 0, 0});
  const int G = 8;
  const float L = 2.f, h = 1.f;
  for (int i = 0; i < G; ++i)
    for (int j = 0; j < G; ++j) {
      const float x0 = -L + 2 * L * i / G, x1 = -L + 2 * L * (i + 1) / G;
      const float y0 = -L + 2 * L * j / G, y1 = -L + 2 * L * (j + 1) / G;
      add_quad(s, {x0, y0, 0}, {x1, y0, 0}, {x1, y1, 0}, {x0, y1, 0}, 0);
    }
  const Vec3 light{0.3f, -0.2f, h};
  s.lights.push_back(point_at(light));
  WorkCounters wc;
  const WholeScene w = build_whole_scene(s, wc);
  const SceneView sv = w.scene_view(s);
  const std::uint32_t N = 400000;
  const LightTable lt = build_light_table(s.lights, N);
  std::vector<double> count(s.triangles.size() + 1, 0.0);
  const GeometryView g = geometry_view(s);
  std::uint64_t stored = 0;
  for (std::uint32_t i = 0; i < N; ++i) {
    Photon p = emit_photon(lt.view(), 3, 0, i);
    const ClosestHit ch = bvh_closest_hit(w.bvh.view(), g, Ray{p.origin, p.direction}, 0.f, FLT_MAX, wc);
    count[ch.prim == kNoPrimitive ? s.triangles.size() : ch.prim] += 1;
    Hit hit[2];
    const BounceResult r = bounce_whole_scene(p, w.leaf_view(), sv, BounceParams{3, 0, 4}, hit, 2, wc);
    stored += r.hits_written;
    if (ch.prim != kNoPrimitive) CHECK(r.outcome == BounceOutcome::Absorbed);  // albedo 0
  }
  double chi2 = 0, expected_total = 0;
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    const Triangle& tr = s.triangles[t];
    double a[3] = {tr.v0.x - light.x, tr.v0.y - light.y, tr.v0.z - light.z};
    double b[3] = {tr.v1.x - light.x, tr.v1.y - light.y, tr.v1.z - light.z};
    double c[3] = {tr.v2.x - light.x, tr.v2.y - light.y, tr.v2.z - light.z};
    auto dotd = [](const double* u, const double* v) { return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]; };
    const double bxc[3] = {b[1] * c[2] - b[2] * c[1], b[2] * c[0] - b[0] * c[2], b[0] * c[1] - b[1] * c[0]};
    const double la = std::sqrt(dotd(a, a)), lb = std::sqrt(dotd(b, b)), lc = std::sqrt(dotd(c, c));
    const double num = std::fabs(dotd(a, bxc));
    const double den = la * lb * lc + dotd(a, b) * lc + dotd(a, c) * lb + dotd(b, c) * la;
    const double omega = 2 * std::atan2(num, den);
    const double e = N * omega / (4 * M_PI);
    expected_total += e;
    chi2 += (count[t] - e) * (count[t] - e) / e;
  }
  const double e_miss = N - expected_total;
  chi2 += (count.back() - e_miss) * (count.back() - e_miss) / e_miss;
  const double df = static_cast<double>(s.triangles.size());  // bins - 1
  INFO("chi2 = " << chi2 << " with " << df << " degrees of freedom");
  CHECK(chi2 < df + 6 * std::sqrt(2 * df));
  CHECK(stored == static_cast<std::uint64_t>(N - count.back()));
}

namespace {
// A scene full of specular things inside a diffuse room with an opening.
Scene specular_zoo() {
  Scene s = cornell_with_spheres();
  const std::uint32_t mirror = add_material(s, MaterialKind::Mirror, {0.9f, 1.0f, 0.8f});
  const std::uint32_t glass = add_material(s, MaterialKind::Glass, {0.9f, 0.95f, 1.0f}, 1.7f);
  const std::uint32_t glass_clear = add_material(s, MaterialKind::Glass, {1, 1, 1}, 1.33f);
  for (int i = 0; i < 12; ++i)
    s.spheres.push_back(Sphere{{60.f + 40.f * i, 60.f + 35.f * (i % 5), 80.f + 30.f * (i % 7)},
                               15.f + 3.f * (i % 4),
                               i % 3 == 0 ? mirror : (i % 3 == 1 ? glass : glass_clear)});
  // a glass prism (closed tetrahedron, outward winding) and a thin double-sided glass pane
  const Vec3 A{200, 200, 300}, B{300, 200, 300}, C{250, 200, 390}, D{250, 300, 330};
  s.triangles.push_back(Triangle{A, C, B, glass});
  s.triangles.push_back(Triangle{A, B, D, glass});
  s.triangles.push_back(Triangle{B, C, D, glass});
  s.triangles.push_back(Triangle{C, A, D, glass});
  add_quad(s, {100, 300, 100}, {200, 300, 100}, {200, 400, 150}, {100, 400, 150}, mirror);
  s.lights.push_back(point_at({278, 300, 200}, {10, 20, 30}));
  Light sp;
  sp.kind = LightKind::Spot;
  sp.position = {500, 500, 50};
  sp.direction = normalize(Vec3{-1, -1, 1});
  sp.cos_cutoff = 0.9f;
  sp.power = {5, 5, 5};
  s.lights.push_back(sp);
  return s;
}
}  // namespace

TEST_CASE("bounce: no photon gains power and no NaN or Inf in specular scenes") {
  const Scene s = specular_zoo();
  WorkCounters wc;
  const WholeScene w = build_whole_scene(s, wc);
  const SceneView sv = w.scene_view(s);
  const std::uint32_t N = 100000;
  const LightTable lt = build_light_table(s.lights, N);
  const BounceParams bp{21, 4, 8};
  std::map<BounceOutcome, std::uint64_t> outcomes;
  std::uint64_t bad = 0, hits = 0;
  for (std::uint32_t i = 0; i < N; ++i) {
    const Photon p0 = emit_photon(lt.view(), 21, 4, i);
    const Traced t = trace_whole(w, sv, bp, p0, wc);
    outcomes[t.outcome]++;
    Vec3 prev = p0.power;
    for (const Hit& h : t.hits) {
      ++hits;
      if (!all_finite(h.position) || !all_finite(h.power) || !all_finite(h.incoming) || !all_finite(h.normal)) ++bad;
      if (h.power.x > prev.x || h.power.y > prev.y || h.power.z > prev.z) ++bad;
      if (!(dot(h.incoming, h.normal) < 0.f)) ++bad;
      if (std::fabs(length(h.incoming) - 1.f) > 1e-5f || std::fabs(length(h.normal) - 1.f) > 1e-5f) ++bad;
      prev = h.power;
    }
    if (t.last.power.x > prev.x || t.last.power.y > prev.y || t.last.power.z > prev.z) ++bad;
    if (!all_finite(t.last.power) || !all_finite(t.last.direction) || !all_finite(t.last.origin)) ++bad;
    if (t.last.flags & kPhotonFlagNumericalError) ++bad;
  }
  INFO("hits " << hits << " escaped " << outcomes[BounceOutcome::Escaped] << " absorbed "
               << outcomes[BounceOutcome::Absorbed] << " cut " << outcomes[BounceOutcome::CutAtLimit]);
  CHECK(bad == 0u);
  CHECK(hits > N / 2);
  CHECK(outcomes[BounceOutcome::Escaped] + outcomes[BounceOutcome::Absorbed] + outcomes[BounceOutcome::CutAtLimit] ==
        N);
  CHECK(outcomes[BounceOutcome::Escaped] > 0u);  // the open front lets some out
  CHECK(outcomes[BounceOutcome::CutAtLimit] > 0u);
}

TEST_CASE("bounce: partitioned bouncing with hand-offs equals whole-scene bouncing bit for bit") {
  Scene s = specular_zoo();
  s.lights.push_back(point_at({278.f, 274.4f, 279.6f}, {3, 3, 3}));  // on the 2x2x2 cut point below
  WorkCounters wc;
  const WholeScene w = build_whole_scene(s, wc);
  const SceneView sv = w.scene_view(s);
  const AABB outer = w.box;
  struct Cut {
    std::vector<float> xs, ys, zs;
  };
  // 2x2x2 through the middle (and the point light), and 3x1x2 with planes in block faces and a wall.
  const std::vector<Cut> layouts = {
      {{278.f}, {274.4f}, {279.6f}}, {{150.f, 290.f}, {}, {250.f}}, {{556.f * 0.37f}, {330.f}, {}}};
  const std::uint32_t N = 20000;
  const LightTable lt = build_light_table(s.lights, N);
  const BounceParams bp{77, 2, 12};
  for (const Cut& c : layouts) {
    const StandInPartition part(s, outer, c.xs, c.ys, c.zs, wc);
    std::uint64_t mismatches = 0, hits = 0;
    int handoffs = 0;
    for (std::uint32_t i = 0; i < N; ++i) {
      const Photon p = emit_photon(lt.view(), 77, 2, i);
      const Traced a = trace_whole(w, sv, bp, p, wc);
      const Traced b = part.trace(sv, bp, p, wc, handoffs);
      bool same = a.outcome == b.outcome && a.hits.size() == b.hits.size() && a.last.bounce == b.last.bounce &&
                  std::memcmp(&a.last.power, &b.last.power, sizeof(Vec3)) == 0 &&
                  std::memcmp(&a.last.direction, &b.last.direction, sizeof(Vec3)) == 0 &&
                  std::memcmp(&a.last.origin, &b.last.origin, sizeof(Vec3)) == 0;
      for (std::size_t k = 0; same && k < a.hits.size(); ++k) same = same_bits(a.hits[k], b.hits[k]);
      if (!same) ++mismatches;
      hits += a.hits.size();
    }
    INFO("boxes " << part.boxes.size() << " hand-offs " << handoffs << " hits " << hits);
    CHECK(mismatches == 0u);
    CHECK(handoffs > static_cast<int>(N));  // the partition is really exercised
  }
}

TEST_CASE("bounce: no self-intersection far from the origin (coordinates near 1e5)") {
  Scene s;
  const std::uint32_t wall = add_material(s, MaterialKind::Diffuse, {0.9f, 0.9f, 0.9f});
  const std::uint32_t mirror = add_material(s, MaterialKind::Mirror, {0.95f, 0.95f, 0.95f});
  const std::uint32_t glass = add_material(s, MaterialKind::Glass, {1, 1, 1}, 1.5f);
  const Vec3 lo{1e5f, 1e5f, 1e5f}, hi{1e5f + 100.f, 1e5f + 100.f, 1e5f + 100.f};
  add_room(s, lo, hi, wall);
  const Vec3 cm{1e5f + 30.f, 1e5f + 50.f, 1e5f + 50.f}, cg{1e5f + 70.f, 1e5f + 50.f, 1e5f + 50.f};
  s.spheres.push_back(Sphere{cm, 10.f, mirror});
  s.spheres.push_back(Sphere{cg, 10.f, glass});
  s.lights.push_back(point_at({1e5f + 50.f, 1e5f + 80.f, 1e5f + 50.f}));
  WorkCounters wc;
  const WholeScene w = build_whole_scene(s, wc);
  const SceneView sv = w.scene_view(s);
  const std::uint32_t N = 20000;
  const LightTable lt = build_light_table(s.lights, N);
  // Identify the surface an interaction point lies on: wall 0..5, mirror sphere 6, glass sphere 7.
  // A wall is known from the stored hit's normal (walls are the only diffuse surfaces); a specular
  // interaction point from its distance to the spheres.
  auto wall_of = [&](const Hit& h) {
    for (int a = 0; a < 3; ++a) {
      if (h.normal[a] == 1.f && std::fabs(h.position[a] - lo[a]) < 0.05f) return 2 * a;
      if (h.normal[a] == -1.f && std::fabs(h.position[a] - hi[a]) < 0.05f) return 2 * a + 1;
    }
    return -1;
  };
  auto sphere_of = [&](Vec3 p) {
    if (std::fabs(length(p - cm) - 10.f) < 0.5f) return 6;
    if (std::fabs(length(p - cg) - 10.f) < 0.5f) return 7;
    return -1;
  };
  std::uint64_t escaped = 0, nowhere = 0, repeated = 0, interactions = 0;
  for (std::uint32_t i = 0; i < N; ++i) {
    Photon p = emit_photon(lt.view(), 1, 0, i);
    int prev = -2;
    // One interaction per call (limit raised step by step): the same path as an uninterrupted run.
    for (std::uint32_t limit = 1; limit <= 30; ++limit) {
      Hit hb[2];
      const BounceResult r = bounce_whole_scene(p, w.leaf_view(), sv, BounceParams{1, 0, limit}, hb, 2, wc);
      if (r.outcome == BounceOutcome::Escaped) {
        ++escaped;
        break;
      }
      if (r.interactions == 0) break;
      ++interactions;
      // where the interaction happened: the stored hit, else (specular) the new origin
      const int sfc = r.hits_written ? wall_of(hb[0]) : sphere_of(p.origin);
      if (sfc < 0) ++nowhere;
      if (sfc == prev && sfc != 7) ++repeated;  // a plane or a convex mirror cannot be hit twice in a row
      prev = sfc;
      if (r.outcome != BounceOutcome::CutAtLimit) break;
    }
  }
  INFO("interactions " << interactions);
  CHECK(escaped == 0u);  // the room is closed: a leak would be a missed wall
  CHECK(nowhere == 0u);
  CHECK(repeated == 0u);
  CHECK(interactions > 5u * N);
}

TEST_CASE("bounce: thin double-sided wall stores hits on the side they arrive from") {
  Scene s;
  add_material(s, MaterialKind::Diffuse, {0.5f, 0.5f, 0.5f});
  add_quad(s, {-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}, 0);  // z = 0, normal +z
  s.lights.push_back(point_at({0, 0, 0.5f}));
  s.lights.push_back(point_at({0, 0, -0.5f}));
  WorkCounters wc;
  const WholeScene w = build_whole_scene(s, wc);
  const SceneView sv = w.scene_view(s);
  const std::uint32_t N = 20000;
  const LightTable lt = build_light_table(s.lights, N);
  std::uint64_t above = 0, below = 0;
  for (std::uint32_t i = 0; i < N; ++i) {
    const Photon p0 = emit_photon(lt.view(), 2, 0, i);
    const Traced t = trace_whole(w, sv, BounceParams{2, 0, 5}, p0, wc);
    for (const Hit& h : t.hits) {
      CHECK(h.incoming.z * h.normal.z < 0.f);
      const bool from_above = p0.origin.z > 0.f;
      CHECK(h.normal.z == (from_above ? 1.f : -1.f));  // a single wall: each photon stays on its side
      (from_above ? above : below)++;
    }
  }
  CHECK(above > N / 8);
  CHECK(below > N / 8);
}

TEST_CASE("bounce: a full hit buffer stops before the interaction and resuming gives the same hits") {
  const Scene s = cornell_with_spheres();
  WorkCounters wc;
  const WholeScene w = build_whole_scene(s, wc);
  const SceneView sv = w.scene_view(s);
  const LightTable lt = build_light_table(s.lights, 1000);
  const BounceParams bp{4, 0, 10};
  for (std::uint32_t i = 0; i < 1000; ++i) {
    const Photon p0 = emit_photon(lt.view(), 4, 0, i);
    const Traced ref = trace_whole(w, sv, bp, p0, wc);
    Photon p = p0;
    std::vector<Hit> got;
    BounceResult r;
    for (int guard = 0; guard < 100; ++guard) {
      Hit one;
      r = bounce_whole_scene(p, w.leaf_view(), sv, bp, &one, 1, wc);
      got.insert(got.end(), &one, &one + r.hits_written);
      if (r.outcome != BounceOutcome::HitBufferFull) break;
      // the photon was left before the interaction that needed the slot
    }
    CHECK(r.outcome == ref.outcome);
    REQUIRE(got.size() == ref.hits.size());
    for (std::size_t k = 0; k < got.size(); ++k) CHECK(same_bits(got[k], ref.hits[k]));
  }
}

TEST_CASE("bounce: photons starting exactly on a leaf boundary are handed on, not lost") {
  // Two leaves sharing the face x = 0; a diffuse wall at x = +-5 in each.
  Scene s;
  add_material(s, MaterialKind::Diffuse, {0.f, 0.f, 0.f});
  add_quad(s, {5, -5, -5}, {5, 5, -5}, {5, 5, 5}, {5, -5, 5}, 0);
  add_quad(s, {-5, -5, -5}, {-5, -5, 5}, {-5, 5, 5}, {-5, 5, -5}, 0);
  WorkCounters wc;
  const WholeScene w = build_whole_scene(s, wc);
  const SceneView sv = w.scene_view(s);
  const StandInPartition part(s, w.box, {0.f}, {}, {}, wc);
  REQUIRE(part.boxes.size() == 2u);
  const BounceParams bp{1, 0, 4};
  for (float dx : {1.f, -1.f}) {
    for (float dy : {0.f, 0.3f}) {
      Photon p;
      p.origin = {0.f, 0.25f, -0.5f};  // on the shared face
      p.direction = normalize(Vec3{dx, dy, 0.1f});
      p.power = {1, 1, 1};
      // Each leaf on its own: the one the ray points away from hands the photon on at once.
      for (std::size_t b = 0; b < 2; ++b) {
        Photon q = p;
        Hit h[4];
        const BounceResult r = bounce_photon(q, LeafView{part.boxes[b], part.bvhs[b].view()}, sv, bp, h, 4, wc);
        const bool towards = (dx > 0) == (part.boxes[b].lo.x >= 0.f);
        if (towards) {
          CHECK(r.outcome == BounceOutcome::Absorbed);
          REQUIRE(r.hits_written == 1u);
          CHECK(std::fabs(h[0].position.x - 5.f * dx) < 1e-5f);
        } else {
          CHECK(r.outcome == BounceOutcome::LeftLeaf);
          CHECK(r.hits_written == 0u);
          CHECK(q.t_min <= 1e-6f);
        }
      }
      int handoffs = 0;
      const Traced t = part.trace(sv, bp, p, wc, handoffs);
      CHECK(t.outcome == BounceOutcome::Absorbed);
      REQUIRE(t.hits.size() == 1u);
      CHECK(std::fabs(t.hits[0].position.x - 5.f * dx) < 1e-5f);
      CHECK(handoffs <= 1);
    }
  }
}
