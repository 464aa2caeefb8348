#include <catch2/catch.hpp>

#include "kdtree.hpp"
#include "rng.hpp"
#include "sampling.hpp"
#include "test_scenes.hpp"
#include "wire_format.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>

using namespace gisim;

namespace {
float uni(std::uint32_t i, std::uint32_t d) { return rng_uniform(RngKey{12, 0, i, 0}, d); }

Photon random_photon(std::uint32_t i) {
  Photon p;
  p.origin = {uni(i, 0) * 1000 - 500, uni(i, 1) * 1e5f, -uni(i, 2)};
  p.direction = sample_sphere(uni(i, 3), uni(i, 4));
  // powers over many decades, channels differing by up to 1e4
  const float base = std::exp2(uni(i, 5) * 80 - 60);
  p.power = Vec3{base * (0.0001f + uni(i, 6)), base * (0.0001f + uni(i, 7)), base * (0.0001f + uni(i, 8))};
  p.t_min = (i % 3) ? 0.f : uni(i, 9) * 10;
  p.id = i * 2654435761u;
  p.bounce = static_cast<std::uint16_t>(i % 40);
  p.flags = static_cast<std::uint16_t>(i % 3);
  return p;
}

Hit random_hit(std::uint32_t i) {
  const Photon p = random_photon(i);
  Hit h;
  h.position = p.origin;
  h.incoming = p.direction;
  h.normal = -p.direction;
  h.power = p.power;
  h.photon_id = p.id;
  h.bounce = p.bounce;
  h.flags = p.flags;
  return h;
}

double angle(Vec3 a, Vec3 b) {
  const double c = (double(a.x) * b.x + double(a.y) * b.y + double(a.z) * b.z) /
                   std::sqrt((double(a.x) * a.x + double(a.y) * a.y + double(a.z) * a.z) *
                             (double(b.x) * b.x + double(b.y) * b.y + double(b.z) * b.z));
  // atan2 form would be better near 0; acos of a clamped cosine is fine at the 1e-3 rad scale tested
  return std::acos(std::min(1.0, std::max(-1.0, c)));
}
}  // namespace

TEST_CASE("wire format: record sizes") {
  CHECK(photon_bytes(WireFormat::Float) == 48u);
  CHECK(hit_bytes(WireFormat::Float) == 44u);
  CHECK(hit_bytes(WireFormat::Compact) == 20u);  // Jensen's compact photon size
  CHECK(photon_bytes(WireFormat::Compact) == 24u);
  std::vector<Photon> ph(10);
  std::vector<Hit> hs(10);
  std::vector<std::uint8_t> buf;
  WorkCounters wc;
  pack_photons(ph.data(), ph.size(), WireFormat::Compact, buf, wc);
  pack_hits(hs.data(), hs.size(), WireFormat::Float, buf, wc);
  CHECK(buf.size() == 10u * 24u + 10u * 44u);
  CHECK(wc.bytes_packed == buf.size());
  std::vector<Hit> back;
  CHECK_THROWS(unpack_hits(buf.data(), 43, WireFormat::Float, back, wc));
}

TEST_CASE("wire format: float format round-trips photons and hits bit for bit") {
  std::vector<Photon> ph;
  std::vector<Hit> hs;
  for (std::uint32_t i = 0; i < 2000; ++i) {
    ph.push_back(random_photon(i));
    hs.push_back(random_hit(i));
  }
  std::vector<std::uint8_t> bp, bh;
  WorkCounters wc;
  pack_photons(ph.data(), ph.size(), WireFormat::Float, bp, wc);
  pack_hits(hs.data(), hs.size(), WireFormat::Float, bh, wc);
  std::vector<Photon> ph2;
  std::vector<Hit> hs2;
  unpack_photons(bp.data(), bp.size(), WireFormat::Float, ph2, wc);
  unpack_hits(bh.data(), bh.size(), WireFormat::Float, hs2, wc);
  CHECK(wc.bytes_packed == 2 * (bp.size() + bh.size()));
  REQUIRE(ph2.size() == ph.size());
  REQUIRE(hs2.size() == hs.size());
  for (std::size_t i = 0; i < ph.size(); ++i) {
    CHECK(std::memcmp(&ph[i].origin, &ph2[i].origin, 12) == 0);
    CHECK(std::memcmp(&ph[i].direction, &ph2[i].direction, 12) == 0);
    CHECK(std::memcmp(&ph[i].power, &ph2[i].power, 12) == 0);
    CHECK(std::memcmp(&ph[i].t_min, &ph2[i].t_min, 4) == 0);
    CHECK((ph[i].id == ph2[i].id && ph[i].bounce == ph2[i].bounce && ph[i].flags == ph2[i].flags));
    CHECK(std::memcmp(&hs[i].position, &hs2[i].position, 12) == 0);
    CHECK(std::memcmp(&hs[i].incoming, &hs2[i].incoming, 12) == 0);
    CHECK(std::memcmp(&hs[i].power, &hs2[i].power, 12) == 0);
    CHECK(hs2[i].normal == -hs[i].incoming);
    CHECK((hs[i].photon_id == hs2[i].photon_id && hs[i].bounce == hs2[i].bounce && hs[i].flags == hs2[i].flags));
  }
}

TEST_CASE("wire format: compact quantisation errors stay within the documented bounds") {
  double max_rel = 0, max_abs_rel_to_max = 0, max_angle = 0;
  std::vector<Vec3> dirs;
  for (std::uint32_t i = 0; i < 200000; ++i) dirs.push_back(sample_sphere(uni(i, 20), uni(i, 21)));
  // poles, axes, bin edges and phi = +-pi
  for (Vec3 d :
       {Vec3{0, 0, 1}, Vec3{0, 0, -1}, Vec3{1, 0, 0}, Vec3{-1, 0, 0}, Vec3{-1, -0.f, 0}, Vec3{0, 1, 0}, Vec3{0, -1, 0}})
    dirs.push_back(d);
  for (Vec3 d : dirs) {
    std::uint8_t b[2];
    direction_encode(d, b);
    max_angle = std::max(max_angle, angle(d, direction_decode(b)));
  }
  for (std::uint32_t i = 0; i < 200000; ++i) {
    const Vec3 c = random_photon(i).power;
    std::uint8_t b[4];
    rgbe_encode(c, b);
    const Vec3 d = rgbe_decode(b);
    const double m = std::max(c.x, std::max(c.y, c.z));
    const int mc = c.x == m ? 0 : (c.y == m ? 1 : 2);
    max_rel = std::max(max_rel, std::fabs(d[mc] - c[mc]) / m);
    for (int k = 0; k < 3; ++k) max_abs_rel_to_max = std::max(max_abs_rel_to_max, std::fabs(double(d[k]) - c[k]) / m);
  }
  WARN("compact format measured: largest-channel relative error " << max_rel << ", any channel error / max channel "
                                                                  << max_abs_rel_to_max << ", direction error "
                                                                  << max_angle * 180 / M_PI << " degrees");
  CHECK(max_rel <= kRgbeMaxRelativeError);
  CHECK(max_abs_rel_to_max <= kRgbeMaxRelativeError);
  CHECK(max_angle <= kDirectionMaxErrorRad);
  CHECK(max_angle > 0.7 * M_PI / 180);  // the bound is tight: not a vacuous test
  // special powers
  std::uint8_t b[4];
  rgbe_encode({0, 0, 0}, b);
  CHECK(rgbe_decode(b) == Vec3{0, 0, 0});
  rgbe_encode({NAN, -1, 2}, b);
  CHECK(rgbe_decode(b).x == 0.f);
  CHECK(rgbe_decode(b).z == 2.f);  // 2 is exact in RGBE
  // compact photon: resume point, id and bounce carried
  Photon p = random_photon(3);
  p.t_min = 2.5f;
  std::uint8_t rec[kCompactPhotonBytes];
  pack_photon(p, WireFormat::Compact, rec);
  const Photon q = unpack_photon(rec, WireFormat::Compact);
  const Vec3 resume = p.origin + p.direction * p.t_min;
  CHECK(q.origin == resume);
  CHECK(q.t_min == 0.f);
  CHECK(q.id == p.id);
  CHECK(q.bounce == p.bounce);
  CHECK(angle(q.direction, p.direction) <= kPhotonDirectionMaxErrorRad);  // photons: spread over the bin
  CHECK(std::fabs(length(q.direction) - 1.f) < 1e-6f);
}

TEST_CASE("wire format: a compact photon's direction and landing point stay within the documented bounds") {
  // Measured over many photons: the decoded direction against the sent one, and how far apart the
  // decoded and the sent ray are one unit of length past the resume point.
  double max_angle = 0, max_spread = 0;
  for (std::uint32_t i = 0; i < 400000; ++i) {
    Photon p = random_photon(i);
    p.origin = Vec3{uni(i, 10) * 20 - 10, uni(i, 11) * 20 - 10, uni(i, 12) * 20 - 10};  // metres
    const Photon q = as_received(p, WireFormat::Compact);
    const Vec3 resume = p.origin + p.direction * p.t_min;
    CHECK(q.origin == resume);  // positions travel as float32: no error of their own
    max_angle = std::max(max_angle, angle(q.direction, p.direction));
    const Vec3 gap = (q.origin + q.direction) - (resume + p.direction);
    max_spread = std::max(max_spread, double(length(gap)));
  }
  WARN("compact photon measured: direction error up to " << max_angle * 180 / M_PI << " degrees, landing point up to "
                                                         << max_spread * 100 << " cm per metre of flight");
  CHECK(max_angle <= kPhotonDirectionMaxErrorRad);
  CHECK(max_angle > 0.9 * kPhotonDirectionMaxErrorRad);  // the bound is nearly reached: not vacuous
  CHECK(max_spread <= kPhotonSpreadPerLength);
  CHECK(max_spread > 0.9 * kPhotonSpreadPerLength);
  // The float format is lossless: what the receiver unpacks is the photon itself, bit for bit.
  for (std::uint32_t i = 0; i < 1000; ++i) {
    const Photon p = random_photon(i), q = as_received(p, WireFormat::Float);
    CHECK(std::memcmp(&p.origin, &q.origin, 12) == 0);
    CHECK(std::memcmp(&p.direction, &q.direction, 12) == 0);
    CHECK(std::memcmp(&p.t_min, &q.t_min, 4) == 0);
  }
}

TEST_CASE("wire format: a compact photon binned by its decoded ray enters the leaf it is sent to") {
  // A point light 1 m over a flat 20 m x 20 m plane cut into 8 leaves: every leaf box is flat, so a
  // ray meets one leaf's box only where it crosses that leaf's footprint.
  Scene s;
  const std::uint32_t black = testing::add_material(s, MaterialKind::Diffuse, Vec3{0, 0, 0});
  testing::add_quad(s, Vec3{-10, 0, -10}, Vec3{-10, 0, 10}, Vec3{10, 0, 10}, Vec3{10, 0, -10}, black);
  const Partition part = build_partition(s, 8);
  REQUIRE(part.leaves.size() == 8);
  const KdTreeView tree = part.view();
  std::size_t by_float_ray_missed = 0, by_decoded_ray_missed = 0, binned = 0, rebinned = 0;
  for (std::uint32_t i = 0; i < 200000; ++i) {
    Photon p;
    p.origin = Vec3{0.f, 1.f, 0.f};
    p.direction = sample_sphere(uni(i, 30), uni(i, 31));
    p.id = i;
    const Photon q = as_received(p, WireFormat::Compact);
    const Ray decoded{q.origin, q.direction};
    float t0, t1;
    const LeafEntry old_rule = first_leaf(tree, Ray{p.origin, p.direction}, nullptr);
    if (old_rule.leaf != kNoLeaf && !intersect_box(part.leaves[old_rule.leaf].box, decoded, 0.f, FLT_MAX, &t0, &t1))
      ++by_float_ray_missed;
    const LeafEntry e = leaf_entered_on_arrival(tree, p, true, WireFormat::Compact, nullptr);
    if (e.leaf == kNoLeaf) continue;
    ++binned;
    if (e.leaf != old_rule.leaf) ++rebinned;
    if (!intersect_box(part.leaves[e.leaf].box, decoded, 0.f, FLT_MAX, &t0, &t1)) ++by_decoded_ray_missed;
  }
  INFO(binned << " photons binned, " << rebinned << " to another leaf than their float ray's");
  CHECK(by_float_ray_missed > 100);  // the old rule sent these to a slave whose leaf they miss
  CHECK(by_decoded_ray_missed == 0);
  CHECK(rebinned > 0);
  // Float: the very binning of the float ray.
  for (std::uint32_t i = 0; i < 1000; ++i) {
    Photon p;
    p.origin = Vec3{0.f, 1.f, 0.f};
    p.direction = sample_sphere(uni(i, 30), uni(i, 31));
    CHECK(leaf_entered_on_arrival(tree, p, true, WireFormat::Float, nullptr).leaf ==
          first_leaf(tree, Ray{p.origin, p.direction}, nullptr).leaf);
  }
}
