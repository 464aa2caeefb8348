// Density-estimate rules and the failure cases of the k-NN estimate, at the level of the photon map:
// the compact wire format's direction lattice, k < 3, coincident photons, open edges and corners,
// and the 1/sqrt(N) fall of the error when k grows with N.
#include <catch2/catch.hpp>

#include "analytic_irradiance.hpp"
#include "density_rule.hpp"
#include "emission.hpp"
#include "photon_map.hpp"
#include "rng.hpp"
#include "sampling.hpp"
#include "surface_disc.hpp"
#include "test_scenes.hpp"
#include "wire_format.hpp"

#include <cmath>
#include <set>
#include <tuple>

using namespace gisim;
using namespace gisim::testing;

namespace {
float uni(std::uint32_t i, std::uint32_t d) { return rng_uniform(RngKey{77, 3, i, 0}, d); }

// Photons of one light (point or spot at height 1 over the plane y = 0) sent once through the wire
// format, then flown straight to the plane: the map a slave would store for direct light.
std::vector<Hit> direct_hits_on_plane(const Light& light, std::uint32_t photons, WireFormat wire) {
  const LightTable table = build_light_table({light}, photons);
  std::vector<Hit> hits;
  for (std::uint32_t i = 0; i < photons; ++i) {
    Photon p = emit_photon(table.view(), 9, 0, i);
    std::uint8_t rec[kFloatPhotonBytes];
    pack_photon(p, wire, rec);
    p = unpack_photon(rec, wire);
    if (!(p.direction.y < 0.f)) continue;
    Hit h;
    h.position = p.origin + p.direction * (-p.origin.y / p.direction.y);
    h.position.y = 0.f;
    h.incoming = p.direction;
    h.normal = Vec3{0, 1, 0};
    h.power = p.power;
    h.photon_id = p.id;
    hits.push_back(h);
  }
  return hits;
}

struct MapError {
  double rms = 0;
  std::size_t distinct = 0, hits = 0;
};

MapError plane_error(const Light& light, std::uint32_t photons, WireFormat wire, float half_width, std::uint32_t k) {
  const std::vector<Hit> hits = direct_hits_on_plane(light, photons, wire);
  MapError m;
  m.hits = hits.size();
  std::set<std::tuple<float, float>> spots;
  for (const Hit& h : hits) spots.insert({h.position.x, h.position.z});
  m.distinct = spots.size();
  const PhotonMap map(hits);
  std::vector<Neighbour> scratch;
  WorkCounters wc;
  double s2 = 0;
  int n = 0;
  for (int i = 0; i < 15; ++i)
    for (int j = 0; j < 15; ++j) {
      const Vec3 q{(i / 7.f - 1) * half_width, 0, (j / 7.f - 1) * half_width};
      const double exact =
          light.kind == LightKind::Point
              ? point_light_irradiance(light.position, light.power.x, q, {0, 1, 0})
              // spot: uniform over the cone's solid angle 2π(1 − cos_cutoff)
              : point_light_irradiance(light.position, light.power.x, q, {0, 1, 0}) * 2 / (1 - light.cos_cutoff);
      const double est = map.irradiance(q, {0, 1, 0}, k, scratch, wc).irradiance.x;
      s2 += (est / exact - 1) * (est / exact - 1);
      ++n;
    }
  m.rms = std::sqrt(s2 / n);
  return m;
}

Light point_light() {
  Light l;
  l.kind = LightKind::Point;
  l.position = {0, 1, 0};
  l.power = {1, 1, 1};
  return l;
}

Light spot_light() {
  Light l;
  l.kind = LightKind::Spot;
  l.position = {0, 1, 0};
  l.direction = {0, -1, 0};
  l.cos_cutoff = std::cos(30.f * 3.14159265f / 180.f);
  l.power = {1, 1, 1};
  return l;
}

// n uniform hits on the square [0, side]² of the plane z = 0, arriving from +z, total power n / side².
std::vector<Hit> uniform_square(std::uint32_t n, float side, std::uint32_t salt) {
  std::vector<Hit> hits(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    hits[i].position = Vec3{uni(i + salt, 0) * side, uni(i + salt, 1) * side, 0.f};
    hits[i].incoming = Vec3{0, 0, -1};
    hits[i].normal = Vec3{0, 0, 1};
    hits[i].power = Vec3{1, 1, 1};
  }
  return hits;
}
// Slope of log(RMS relative error) against log(N) for the rule on uniform squares of the given photon
// counts (unit square, E = N), at 200 points in its middle (no edges); salt picks the random streams.
double rms_slope_on_uniform_square(const DensityRule& rule, std::vector<std::uint32_t> counts, std::uint32_t salt,
                                   std::uint32_t dim) {
  std::vector<double> logn, loge;
  for (std::uint32_t n : counts) {
    const PhotonMap map(uniform_square(n, 1, salt * n));
    std::vector<Neighbour> s;
    WorkCounters wc;
    double s2 = 0;
    const int M = 200;
    for (int j = 0; j < M; ++j) {
      const Vec3 q{0.3f + 0.4f * uni(j, dim), 0.3f + 0.4f * uni(j, dim + 1), 0};
      const double e = estimate_irradiance(map, q, {0, 0, 1}, rule, n, s, wc).irradiance.x / n;
      s2 += (e - 1) * (e - 1);
    }
    logn.push_back(std::log(double(n)));
    loge.push_back(0.5 * std::log(s2 / M));
  }
  return (loge.back() - loge.front()) / (logn.back() - logn.front());
}
}  // namespace

TEST_CASE("density: compact-format maps of point and spot lights are within 1.5x the float map's error") {
  // 2e5 photons, k = 10, 15 x 15 points: the float map's RMS error is the k = 10 noise, 1/sqrt(8) ~ 0.35.
  // Decoded at the bin centre, the compact map piled the photons of one direction bin on one spot.
  for (const Light& light : {point_light(), spot_light()}) {
    const float half = light.kind == LightKind::Point ? 1.f : 0.4f;
    const MapError f = plane_error(light, 200000, WireFormat::Float, half, 10);
    const MapError c = plane_error(light, 200000, WireFormat::Compact, half, 10);
    INFO((light.kind == LightKind::Point ? "point" : "spot")
         << ": float RMS " << f.rms << " (" << f.distinct << " of " << f.hits << " positions distinct), compact RMS "
         << c.rms << " (" << c.distinct << " distinct)");
    CHECK(f.rms < 0.5);
    CHECK(c.rms < 1.5 * f.rms);
    CHECK(double(c.distinct) > 0.99 * double(c.hits));
  }
}

TEST_CASE("density: the compact photon direction stays in its bin and decodes the same way every time") {
  double worst = 0;
  for (std::uint32_t i = 0; i < 100000; ++i) {
    Photon p;
    p.direction = sample_sphere(uni(i, 5), uni(i, 6));
    p.id = i;
    p.bounce = std::uint16_t(i % 5);
    std::uint8_t rec[kCompactPhotonBytes];
    pack_photon(p, WireFormat::Compact, rec);
    const Photon q = unpack_photon(rec, WireFormat::Compact);
    const double c = std::max(-1.0, std::min(1.0, double(dot(p.direction, q.direction))));
    worst = std::max(worst, std::acos(c));
    std::uint8_t a[2], b[2];
    direction_encode(p.direction, a);
    direction_encode(q.direction, b);
    CHECK((a[0] == b[0] && a[1] == b[1]));  // still in the same bin: a re-sent photon keeps its direction
    std::uint8_t rec2[kCompactPhotonBytes];
    pack_photon(q, WireFormat::Compact, rec2);
    const Photon r = unpack_photon(rec2, WireFormat::Compact);
    CHECK(r.direction == q.direction);
  }
  CHECK(worst <= kPhotonDirectionMaxErrorRad);
  CHECK(worst > 1.0 * M_PI / 180);  // spread over the bin, not at its centre
}

TEST_CASE("density: k below 3 is refused") {
  const PhotonMap map(uniform_square(100, 1, 0));
  std::vector<Neighbour> s;
  WorkCounters wc;
  CHECK_THROWS_WITH(map.irradiance({0.5f, 0.5f, 0}, {0, 0, 1}, 2, s, wc), Catch::Contains("k >= 3"));
  CHECK_NOTHROW(map.irradiance({0.5f, 0.5f, 0}, {0, 0, 1}, 3, s, wc));
  DensityRule r;
  r.k = 2;
  CHECK(density_rule_problem(r).find("allowed k >= 3") != std::string::npos);
  r.k = 3;
  CHECK(density_rule_problem(r).empty());
  r.kind = DensityRuleKind::FixedRadius;
  CHECK(!density_rule_problem(r).empty());  // radius 0
}

TEST_CASE("density: coincident photons grow to the next distinct radius instead of returning 0") {
  // 40 hits on one spot, 400 spread uniformly: r_10 = 0 at the spot.
  std::vector<Hit> hits = uniform_square(400, 1, 100);
  for (int i = 0; i < 40; ++i) {
    Hit h = hits[0];
    h.position = Vec3{0.5f, 0.5f, 0};
    hits.push_back(h);
  }
  const PhotonMap map(hits);
  std::vector<Neighbour> s;
  WorkCounters wc;
  const IrradianceEstimate e = map.irradiance({0.5f, 0.5f, 0}, {0, 0, 1}, 10, s, wc);
  CHECK(e.coincident);
  CHECK(e.radius > 0.f);
  CHECK(e.found > 40u);
  // the 40 stacked photons, and no more than a few spread ones, inside the first positive distance
  CHECK(e.irradiance.x >= 0.9999 * 40 / (M_PI * e.radius * e.radius));
  CHECK(std::isfinite(e.irradiance.x));
  // a map that is one spot only: power on a point, an unbounded irradiance there, said so (never 0)
  std::vector<Hit> one(5, hits.back());
  for (std::uint32_t k : {3u, 5u, 50u}) {
    const IrradianceEstimate z = PhotonMap(one).irradiance({0.5f, 0.5f, 0}, {0, 0, 1}, k, s, wc);
    CHECK(z.coincident);
    CHECK(z.radius == 0.f);
    CHECK(z.found == 5u);
    CHECK(std::isinf(z.irradiance.x));
    CHECK(z.irradiance.x > 0.f);
  }
}

TEST_CASE("density: open edges and corners bias k-NN low, and clipping the disc to the surface corrects it") {
  // A 2 x 2 open floor under uniform light: E = N / 4 everywhere on it.
  Scene floor;
  add_material(floor, MaterialKind::Diffuse, {0, 0, 0});
  add_quad(floor, {0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}, 0);
  const std::uint32_t N = 200000, k = 50;
  const PhotonMap map(uniform_square(N, 2, 7));
  const double exact = N / 4.0;
  std::vector<Neighbour> s;
  WorkCounters wc;
  auto mean_bias = [&](std::vector<Vec3> points, bool corrected) {
    double sum = 0;
    for (Vec3 q : points) {
      const IrradianceEstimate e = map.irradiance(q, {0, 0, 1}, k, s, wc);
      const double area = corrected ? disc_area_on_surface(floor, q, {0, 0, 1}, e.radius) : M_PI * e.radius * e.radius;
      sum += e.power_sum.x / area / exact - 1;
    }
    return sum / double(points.size());
  };
  std::vector<Vec3> edges, corners, inside;
  for (int i = 0; i < 40; ++i) {
    const float t = 0.2f + 1.6f * i / 39.f;
    edges.insert(edges.end(), {Vec3{t, 0, 0}, Vec3{t, 2, 0}, Vec3{0, t, 0}, Vec3{2, t, 0}});
    inside.push_back(Vec3{t, 1, 0});
  }
  corners = {Vec3{0, 0, 0}, Vec3{2, 0, 0}, Vec3{0, 2, 0}, Vec3{2, 2, 0}};
  const double edge = mean_bias(edges, false), corner = mean_bias(corners, false), mid = mean_bias(inside, false);
  const double edge_c = mean_bias(edges, true), corner_c = mean_bias(corners, true);
  INFO("bias: edge " << edge << " -> " << edge_c << ", corner " << corner << " -> " << corner_c << ", inside " << mid);
  // Half (three quarters) of the disc hangs off the floor: -1/2 and -3/4, from the geometry alone.
  CHECK(edge == Approx(-0.5).margin(0.05));
  CHECK(corner == Approx(-0.75).margin(0.08));
  CHECK(std::fabs(mid) < 0.03);
  CHECK(std::fabs(edge_c) < 0.03);
  CHECK(std::fabs(corner_c) < 0.15);  // 4 points, k = 50: one estimate's sd is 14 %
}

TEST_CASE("density: disc area on a triangle matches the geometry") {
  const double a[2] = {0, 0}, b[2] = {10, 0}, c[2] = {0, 10};
  const double inside[2][2] = {{-5, -5}, {5, -5}};
  (void)inside;
  // centre at a right-angle corner: a quarter disc
  CHECK(disc_triangle_area(1, a, b, c) == Approx(M_PI / 4).epsilon(1e-9));
  // centre far inside: the whole disc
  const double a2[2] = {-5, -5}, b2[2] = {10, -5}, c2[2] = {-5, 10};
  CHECK(disc_triangle_area(1, a2, b2, c2) == Approx(M_PI).epsilon(1e-9));
  // disc larger than the triangle: the triangle's area
  CHECK(disc_triangle_area(100, a, b, c) == Approx(50).epsilon(1e-9));
  // centre on an edge's midpoint: half a disc
  const double a3[2] = {-5, 0}, b3[2] = {5, 0}, c3[2] = {0, 8};
  CHECK(disc_triangle_area(1, a3, b3, c3) == Approx(M_PI / 2).epsilon(1e-9));
}

TEST_CASE("density: with k growing like N the error falls like 1 over sqrt(N)") {
  DensityRule rule;
  rule.kind = DensityRuleKind::GrowingK;
  rule.k = 8;
  rule.reference_photons = 4000;
  rule.exponent = 1;
  CHECK(neighbours_for(rule, 64000) == 128u);
  const double slope = rms_slope_on_uniform_square(rule, {4000u, 16000u, 64000u}, 1, 11);
  INFO("RMS error slope against N: " << slope);
  CHECK(slope == Approx(-0.5).margin(0.12));
  // fixed k = 8 on the same maps does not improve: the noise 1/sqrt(6) stays
  rule.kind = DensityRuleKind::FixedK;
  CHECK(neighbours_for(rule, 64000) == 8u);
}

TEST_CASE("density: fixed radius gathers every photon in the disc") {
  const PhotonMap map(uniform_square(100000, 1, 3));
  DensityRule rule;
  rule.kind = DensityRuleKind::FixedRadius;
  rule.radius = 0.05f;
  std::vector<Neighbour> s;
  WorkCounters wc;
  const IrradianceEstimate e = estimate_irradiance(map, {0.5f, 0.5f, 0}, {0, 0, 1}, rule, 1e5, s, wc);
  CHECK(e.radius == 0.05f);
  CHECK(e.found == Approx(100000 * M_PI * 0.0025).margin(5 * std::sqrt(100000 * M_PI * 0.0025)));
  CHECK(e.irradiance.x == Approx(1e5).epsilon(0.15));
  std::vector<Neighbour> brute = brute_force_knn(map.hits(), {0.5f, 0.5f, 0}, 1u << 30, nullptr);
  std::size_t inside = 0;
  for (const auto& nb : brute) inside += nb.dist2 <= 0.05f * 0.05f;
  CHECK(e.found == inside);
}

TEST_CASE("density: closed forms agree with direct integration") {
  // area light: a 0.2 x 0.2 quad at height 1 facing down, integrated by a 400 x 400 midpoint rule
  const Vec3 corner{-0.1f, 1, -0.1f}, eu{0.2f, 0, 0}, ev{0, 0, 0.2f};  // cross(eu, ev) = -y: emits down
  for (Vec3 q : {Vec3{0, 0, 0}, Vec3{0.5f, 0, 0.2f}}) {
    const double L = 1.0 / (M_PI * 0.04);
    double sum = 0;
    const int M = 400;
    for (int i = 0; i < M; ++i)
      for (int j = 0; j < M; ++j) {
        const Vec3 p = corner + eu * ((i + 0.5f) / M) + ev * ((j + 0.5f) / M);
        const Vec3 d = p - q;
        const double r2 = dot(d, d), c1 = d.y / std::sqrt(r2), c2 = d.y / std::sqrt(r2);
        sum += L * c1 * c2 / r2 * (0.04 / (M * M));
      }
    CHECK(area_light_irradiance(corner, eu, ev, false, 1.0, q, {0, 1, 0}) == Approx(sum).epsilon(1e-4));
  }
  // glass slab far from the axis reduces to the point light times the slab's transmission at normal
  // incidence near the axis; on the axis with t -> 0 the slab disappears but for Fresnel
  GlassSlab thin{1.5, 0.5, 0.5 + 1e-7};
  const double T0 = (1 - 0.04) * (1 - 0.04);
  const double all_pairs = T0 / (1 - 0.04 * 0.04);  // (1 - R)² Σ R^(2k)
  CHECK(glass_slab_floor_irradiance(1, 1, thin, 3, {0, 0, 0}) ==
        Approx(all_pairs * point_light_irradiance({0, 1, 0}, 1, {0, 0, 0}, {0, 1, 0})).epsilon(1e-5));
  const double F = fresnel_unpolarised(1 / std::sqrt(1 + 0.1), 1 / 1.5);
  CHECK(glass_slab_floor_irradiance(1, 1, thin, 3, {0.3f, 0, 0.1f}) ==
        Approx((1 - F) * (1 - F) / (1 - F * F) * point_light_irradiance({0, 1, 0}, 1, {0.3f, 0, 0.1f}, {0, 1, 0}))
            .epsilon(1e-4));
  CHECK(sphere_furnace_irradiance(1, 2, 0.5, 3) == Approx(1.75 / (16 * M_PI)));
}

TEST_CASE(
    "density: a shrinking radius (progressive schedule) gathers N^alpha photons and its noise falls like "
    "N^(-alpha/2)") {
  DensityRule rule;
  rule.kind = DensityRuleKind::ShrinkingRadius;
  rule.radius = 0.1f;
  rule.reference_photons = 4000;
  rule.alpha = 2.0 / 3.0;
  CHECK(density_rule_problem(rule).empty());
  CHECK(radius_for(rule, 4000) == Approx(0.1));
  CHECK(radius_for(rule, 4000 * 64) == Approx(0.1 * std::pow(64.0, -1.0 / 6)));
  const double slope = rms_slope_on_uniform_square(rule, {4000u, 32000u, 256000u}, 3, 13);
  INFO("RMS error slope against N: " << slope);
  CHECK(slope == Approx(-1.0 / 3).margin(0.1));
  rule.alpha = 1;
  CHECK(!density_rule_problem(rule).empty());
}
