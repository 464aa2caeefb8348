#include <catch2/catch.hpp>

#include "bounce.hpp"
#include "emission.hpp"
#include "photon_map.hpp"
#include "rng.hpp"
#include "sampling.hpp"
#include "test_scenes.hpp"

#include <cmath>

using namespace gisim;
using namespace gisim::testing;

namespace {
float uni(std::uint32_t i, std::uint32_t d) { return rng_uniform(RngKey{5, 5, i, 0}, d); }

std::vector<Hit> random_hits(std::uint32_t n) {
  std::vector<Hit> hits(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    Hit& h = hits[i];
    if (i % 10 == 0 && i > 0) {
      h.position = hits[i - 1].position;  // exact duplicates: ties in distance
    } else if (i % 3 == 0) {
      h.position = Vec3{std::floor(uni(i, 0) * 8), std::floor(uni(i, 1) * 8), 0.f};  // a lattice: many equal distances
    } else {
      h.position = Vec3{uni(i, 0) * 8, uni(i, 1) * 8, uni(i, 2) * 0.5f};
    }
    h.incoming = sample_sphere(uni(i, 3), uni(i, 4));
    h.normal = -h.incoming;
    h.power = Vec3{1, 1, 1};
    h.photon_id = i;
  }
  return hits;
}
}  // namespace

TEST_CASE("photon map: k-NN equals brute force with exact order and all k neighbours") {
  const std::vector<Hit> input = random_hits(20000);
  const PhotonMap map(input);
  REQUIRE(map.size() == input.size());
  std::vector<Neighbour> got;
  WorkCounters wc;
  for (std::uint32_t qi = 0; qi < 600; ++qi) {
    Vec3 q{uni(qi + 50000, 0) * 9 - 0.5f, uni(qi + 50000, 1) * 9 - 0.5f, uni(qi + 50000, 2) * 0.5f};
    if (qi % 4 == 0) q = Vec3{std::floor(q.x), std::floor(q.y), 0.f};  // on lattice points: many ties
    const std::uint32_t k = std::vector<std::uint32_t>{1, 2, 8, 50, 333}[qi % 5];
    const Vec3 n = sample_sphere(uni(qi + 50000, 3), uni(qi + 50000, 4));
    const Vec3* filter = (qi % 2) ? &n : nullptr;
    map.knn(q, k, filter, got, wc);
    const std::vector<Neighbour> ref = brute_force_knn(map.hits(), q, k, filter);
    REQUIRE(got.size() == ref.size());
    CHECK(got.size() == k);
    bool same = true;
    for (std::size_t i = 0; i < got.size(); ++i)
      same = same && got[i].index == ref[i].index && got[i].dist2 == ref[i].dist2;
    CHECK(same);
    for (std::size_t i = 1; i < got.size(); ++i) CHECK(got[i - 1].dist2 <= got[i].dist2);
  }
  CHECK(wc.knn_queries == 600u);
  CHECK(wc.knn_nodes_visited > 600u);
  // more than there are
  const PhotonMap small(random_hits(5));
  small.knn({0, 0, 0}, 50, nullptr, got, wc);
  CHECK(got.size() == 5u);
  const PhotonMap empty(std::vector<Hit>{});
  empty.knn({0, 0, 0}, 5, nullptr, got, wc);
  CHECK(got.empty());
  std::vector<Hit> bad = random_hits(3);
  bad[1].position.y = NAN;
  CHECK_THROWS(PhotonMap(bad));
}

TEST_CASE("photon map: sphere furnace irradiance is Phi/(4 pi R^2) (1 - a^B)/(1 - a) everywhere") {
  const float a = 0.5f, R = 2.f;
  const std::uint32_t B = 3;
  Scene s;
  add_material(s, MaterialKind::Diffuse, {a, a, a});
  const Vec3 c{1, -2, 0.5f};
  s.spheres.push_back(Sphere{c, R, 0});
  Light L;
  L.position = c;
  L.power = {1, 1, 1};
  s.lights.push_back(L);
  WorkCounters wc;
  const WholeScene w = build_whole_scene(s, wc);
  const SceneView sv = w.scene_view(s);
  const std::uint32_t N = 200000;
  const LightTable lt = build_light_table(s.lights, N);
  std::vector<Hit> hits;
  Hit buf[8];
  for (std::uint32_t i = 0; i < N; ++i) {
    Photon p = emit_photon(lt.view(), 8, 1, i);
    const BounceResult r = bounce_whole_scene(p, w.leaf_view(), sv, BounceParams{8, 1, B}, buf, 8, wc);
    hits.insert(hits.end(), buf, buf + r.hits_written);
  }
  const PhotonMap map(hits);
  const double E = 1.0 / (4 * M_PI * R * R) * (1 - std::pow(a, B)) / (1 - a);
  std::vector<Neighbour> scratch;
  for (std::uint32_t k : {8u, 50u}) {
    const std::uint32_t M = k == 8 ? 2000 : 300;
    double sum = 0, sum2 = 0;
    for (std::uint32_t j = 0; j < M; ++j) {
      const Vec3 d = sample_sphere(uni(j + 90000, 0), uni(j + 90000, 1));
      const Vec3 q = c + d * R;
      const IrradianceEstimate est = map.irradiance(q, -d, k, scratch, wc);
      REQUIRE(est.found == k);
      const double rel = est.irradiance.x / E;
      sum += rel;
      sum2 += rel * rel;
    }
    const double mean = sum / M, sd = std::sqrt(sum2 / M - mean * mean);
    const double expected_sd = 1 / std::sqrt(k - 2.0);
    // Mean of M nearly independent estimates: sigma expected_sd / sqrt(M); 5 sigma. At k = 8 this is
    // 4.6 %, well under the 14 % bias k/(k-1) of the k/(pi r^2) form, so that bug would fail here.
    INFO("k = " << k << " mean E/E_exact = " << mean << " relative sd " << sd << " (expected " << expected_sd << ")");
    CHECK(std::fabs(mean - 1) < 5 * expected_sd / std::sqrt(double(M)));
    // The spread matches 1/sqrt(k-2) (sd of an sd estimate ~ 1/sqrt(2M): 1.6 % to 4 %; allow 20 %).
    CHECK(std::fabs(sd / expected_sd - 1) < 0.2);
    // Outside-facing normal: the front-face filter rejects every nearby hit (they all arrive from
    // inside), so only far-away photons qualify and the estimate collapses.
    const Vec3 q = c + Vec3{0, 0, R};
    const IrradianceEstimate out = map.irradiance(q, Vec3{0, 0, 1}, k, scratch, wc);
    CHECK(out.irradiance.x < 0.05 * E);
  }
}

TEST_CASE("photon map: thin wall estimates do not leak through") {
  // Two sets of hits at the same plane z = 0: 1000 arriving from above (power 1), 1000 from below (power 3).
  std::vector<Hit> hits;
  for (std::uint32_t i = 0; i < 2000; ++i) {
    Hit h;
    h.position = {uni(i, 0), uni(i, 1), 0.f};
    const bool above = i < 1000;
    h.incoming = above ? Vec3{0, 0, -1} : Vec3{0, 0, 1};
    h.normal = -h.incoming;
    h.power = above ? Vec3{1, 1, 1} : Vec3{3, 3, 3};
    hits.push_back(h);
  }
  const PhotonMap map(hits);
  std::vector<Neighbour> s;
  WorkCounters wc;
  const IrradianceEstimate up = map.irradiance({0.5f, 0.5f, 0}, {0, 0, 1}, 30, s, wc);
  for (const Neighbour& n : s) CHECK(map.hits()[n.index].incoming.z < 0.f);
  const IrradianceEstimate down = map.irradiance({0.5f, 0.5f, 0}, {0, 0, -1}, 30, s, wc);
  for (const Neighbour& n : s) CHECK(map.hits()[n.index].incoming.z > 0.f);
  // densities equal, powers 1 and 3: estimates about 1000 and 3000 W/m^2 (relative sd 1/sqrt(28))
  CHECK(up.irradiance.x == Approx(1000).epsilon(5 / std::sqrt(28.0)));
  CHECK(down.irradiance.x == Approx(3000).epsilon(5 / std::sqrt(28.0)));
}
