#pragma once
// Wire formats for photons (master <-> slave) and hits (slave -> master), with byte counts for the
// traffic model. Little-endian byte order (x86 hosts and CUDA devices); records are packed, unaligned.
//
// Float format (lossless except the hit normal):
//   photon, 48 bytes: origin 3xf32 | direction 3xf32 | power 3xf32 | t_min f32 | id u32 | bounce u16 | flags u16
//   hit,    44 bytes: position 3xf32 | incoming 3xf32 | power 3xf32 | photon_id u32 | bounce u16 | flags u16
//     (the hit normal is not sent: it is -incoming's side of the surface and the estimate only needs
//      incoming; unpack sets normal = -incoming)
// Compact, Jensen-style format:
//   hit,    20 bytes: position 3xf32 | power RGBE 4 bytes | incoming as (theta, phi) 2 bytes | bounce u8 | flags u8
//     (no photon id, no normal: unpack sets photon_id = 0, normal = -incoming)
//   photon, 24 bytes: resume point 3xf32 | power RGBE | direction (theta, phi) | id u32 | bounce u8 | flags u8
//     A photon in flight needs its id (4 bytes), because its random numbers are keyed by it; the origin
//     sent is the resume point origin + t_min*direction and t_min becomes 0. Its direction is quantised,
//     so a photon sent compactly follows a slightly different path than one sent as floats:
//     "partitioned equals whole, bit for bit" holds with the float format only.
//   Bounce saturates at 255 in the compact formats.
// Quantisation (asserted by tests/core/test_wire_format.cpp):
//   RGBE: shared exponent of the largest channel, 8-bit rounded mantissas: every channel's absolute error
//     <= max(r, g, b) / 255 (relative error of the largest channel <= 1/255 = 0.39 %); channels below
//     max/510 may decode to 0. Zero and negative or non-finite power encode as 0.
//   Direction: theta = acos(z) in 256 bins on [0, pi], phi = atan2(y, x) in 256 bins on [-pi, pi).
//     Hits' incoming direction (used only by the front-face filter) is decoded at the bin centre:
//     angular error <= 0.79 degrees (half the diagonal of an equatorial bin).
//     A photon's direction is decoded at a point spread uniformly in solid angle over its bin, chosen
//     by a Philox hash of (photon id, bounce): angular error <= 1.58 degrees (a whole bin diagonal).
//     Why: decoded at the centre, every photon of a point or spot light that falls in one bin flew
//     along one ray and landed on one spot (1e6 photons over a plane: 455,903 distinct hit positions
//     fell to 26,875, k = 10 RMS error 0.32 -> 10.1). Spread over the bin, an isotropic source
//     decodes to an isotropic source again, and a re-sent photon (same id, bounce, bin) decodes to
//     the same direction, so hand-offs do not make it wander.
#include "hd.hpp"
#include "kd_walk.hpp"
#include "photon.hpp"
#include "rng.hpp"
#include "work_counters.hpp"

#include <cstdint>
#include <cstring>
#include <vector>

namespace gisim {

enum class WireFormat : std::uint8_t { Float = 0, Compact = 1 };

constexpr std::size_t kFloatPhotonBytes = 48;
constexpr std::size_t kFloatHitBytes = 44;
constexpr std::size_t kCompactPhotonBytes = 24;
constexpr std::size_t kCompactHitBytes = 20;
constexpr float kRgbeMaxRelativeError = 1.f / 255.f;
constexpr float kDirectionMaxErrorRad = 0.79f * 3.14159265358979f / 180.f;        // hits (bin centre)
constexpr float kPhotonDirectionMaxErrorRad = 1.58f * 3.14159265358979f / 180.f;  // photons (spread in the bin)
// Where a compact photon lands: its resume point is sent as float32, so the only positional error
// is its direction's. At flight length L the decoded ray lies within 2 L sin(1.58 deg / 2) = 0.0276 L
// of the sent one (2.76 cm per metre), on a surface hit at incidence i up to that / cos(i). A light
// narrower than the angular bound (a spot's half-angle below it) is widened to the bins it falls in.
constexpr float kPhotonSpreadPerLength = 0.02757f;          // 2 sin(kPhotonDirectionMaxErrorRad / 2), length per length
constexpr std::uint32_t kDirectionSpreadKey = 0x73707264u;  // "sprd": a Philox key no photon path uses

inline std::size_t photon_bytes(WireFormat f) {
  return f == WireFormat::Float ? kFloatPhotonBytes : kCompactPhotonBytes;
}
inline std::size_t hit_bytes(WireFormat f) { return f == WireFormat::Float ? kFloatHitBytes : kCompactHitBytes; }

// ---- per-record bodies (host+device) ----

GISIM_HD inline void rgbe_encode(Vec3 c, std::uint8_t out[4]) {
  float r = (c.x > 0.f && is_finite(c.x)) ? c.x : 0.f;
  float g = (c.y > 0.f && is_finite(c.y)) ? c.y : 0.f;
  float b = (c.z > 0.f && is_finite(c.z)) ? c.z : 0.f;
  const float m = fmaxf(r, fmaxf(g, b));
  if (!(m > 1e-38f)) {
    out[0] = out[1] = out[2] = out[3] = 0;
    return;
  }
  int e;
  frexpf(m, &e);  // m = f * 2^e, f in [0.5, 1)
  float scale = ldexpf(1.f, 8 - e);
  if (floorf(m * scale + 0.5f) > 255.f) {
    ++e;
    scale = ldexpf(1.f, 8 - e);
  }
  if (e < -127) {
    out[0] = out[1] = out[2] = out[3] = 0;
    return;
  }
  if (e > 127) e = 127;  // clamps absurd powers
  out[0] = static_cast<std::uint8_t>(fminf(255.f, floorf(r * scale + 0.5f)));
  out[1] = static_cast<std::uint8_t>(fminf(255.f, floorf(g * scale + 0.5f)));
  out[2] = static_cast<std::uint8_t>(fminf(255.f, floorf(b * scale + 0.5f)));
  out[3] = static_cast<std::uint8_t>(e + 128);
}

GISIM_HD inline Vec3 rgbe_decode(const std::uint8_t in[4]) {
  if (in[3] == 0 && in[0] == 0 && in[1] == 0 && in[2] == 0) return Vec3{0.f, 0.f, 0.f};
  const float f = ldexpf(1.f, static_cast<int>(in[3]) - 128 - 8);
  return Vec3{in[0] * f, in[1] * f, in[2] * f};
}

GISIM_HD inline void direction_encode(Vec3 d, std::uint8_t out[2]) {
  const float pi = 3.14159265358979f;
  const float z = fminf(1.f, fmaxf(-1.f, d.z));
  const float theta = acosf(z);
  const float phi = atan2f(d.y, d.x);  // [-pi, pi]
  int it = static_cast<int>(theta * (256.f / pi));
  it = it < 0 ? 0 : (it > 255 ? 255 : it);
  int ip = static_cast<int>(floorf((phi + pi) * (256.f / (2.f * pi))));
  ip = ip & 255;  // phi = pi wraps to bin 0 (same direction)
  out[0] = static_cast<std::uint8_t>(it);
  out[1] = static_cast<std::uint8_t>(ip);
}

GISIM_HD inline Vec3 direction_decode(const std::uint8_t in[2]) {
  const float pi = 3.14159265358979f;
  const float theta = (in[0] + 0.5f) * (pi / 256.f);
  const float phi = (in[1] + 0.5f) * (2.f * pi / 256.f) - pi;
  const float s = sinf(theta);
  return Vec3{s * cosf(phi), s * sinf(phi), cosf(theta)};
}

// A direction inside bin `in`, uniform in solid angle over the bin for uniform u1, u2 in [0, 1).
GISIM_HD inline Vec3 direction_decode_in_bin(const std::uint8_t in[2], float u1, float u2) {
  const float pi = 3.14159265358979f;
  const float z0 = cosf(in[0] * (pi / 256.f)), z1 = cosf((in[0] + 1) * (pi / 256.f));
  const float z = z0 + (z1 - z0) * u1;
  const float phi = (in[1] + u2) * (2.f * pi / 256.f) - pi;
  const float s = sqrtf(fmaxf(0.f, 1.f - z * z));
  return Vec3{s * cosf(phi), s * sinf(phi), z};
}

// The photon decode: spread keyed by (id, bounce), so the same record always decodes the same way.
GISIM_HD inline Vec3 photon_direction_decode(const std::uint8_t in[2], std::uint32_t id, std::uint32_t bounce) {
  const Uniform4 u = rng_uniform4(RngKey{kDirectionSpreadKey, kDirectionSpreadKey, id, bounce}, 0);
  // kept 0.1 % clear of the bin's edges, so re-encoding lands in the same bin despite rounding
  return direction_decode_in_bin(in, 0.001f + 0.998f * u.u[0], 0.001f + 0.998f * u.u[1]);
}

GISIM_HD inline void put_f32(std::uint8_t*& p, float v) {
  std::memcpy(p, &v, 4);
  p += 4;
}
GISIM_HD inline void put_vec(std::uint8_t*& p, Vec3 v) {
  put_f32(p, v.x);
  put_f32(p, v.y);
  put_f32(p, v.z);
}
GISIM_HD inline void put_u32(std::uint8_t*& p, std::uint32_t v) {
  std::memcpy(p, &v, 4);
  p += 4;
}
GISIM_HD inline void put_u16(std::uint8_t*& p, std::uint16_t v) {
  std::memcpy(p, &v, 2);
  p += 2;
}
GISIM_HD inline float get_f32(const std::uint8_t*& p) {
  float v;
  std::memcpy(&v, p, 4);
  p += 4;
  return v;
}
GISIM_HD inline Vec3 get_vec(const std::uint8_t*& p) {
  Vec3 v;
  v.x = get_f32(p);
  v.y = get_f32(p);
  v.z = get_f32(p);
  return v;
}
GISIM_HD inline std::uint32_t get_u32(const std::uint8_t*& p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  p += 4;
  return v;
}
GISIM_HD inline std::uint16_t get_u16(const std::uint8_t*& p) {
  std::uint16_t v;
  std::memcpy(&v, p, 2);
  p += 2;
  return v;
}
GISIM_HD inline std::uint8_t saturate_u8(std::uint16_t v) { return static_cast<std::uint8_t>(v > 255 ? 255 : v); }

GISIM_HD inline void pack_photon(const Photon& ph, WireFormat f, std::uint8_t* p) {
  if (f == WireFormat::Float) {
    put_vec(p, ph.origin);
    put_vec(p, ph.direction);
    put_vec(p, ph.power);
    put_f32(p, ph.t_min);
    put_u32(p, ph.id);
    put_u16(p, ph.bounce);
    put_u16(p, ph.flags);
  } else {
    put_vec(p, ph.origin + ph.direction * ph.t_min);
    rgbe_encode(ph.power, p);
    p += 4;
    direction_encode(ph.direction, p);
    p += 2;
    put_u32(p, ph.id);
    *p++ = saturate_u8(ph.bounce);
    *p++ = saturate_u8(ph.flags);
  }
}

GISIM_HD inline Photon unpack_photon(const std::uint8_t* p, WireFormat f) {
  Photon ph;
  if (f == WireFormat::Float) {
    ph.origin = get_vec(p);
    ph.direction = get_vec(p);
    ph.power = get_vec(p);
    ph.t_min = get_f32(p);
    ph.id = get_u32(p);
    ph.bounce = get_u16(p);
    ph.flags = get_u16(p);
  } else {
    ph.origin = get_vec(p);
    ph.power = rgbe_decode(p);
    p += 4;
    const std::uint8_t* dir = p;
    p += 2;
    ph.id = get_u32(p);
    ph.bounce = *p++;
    ph.direction = photon_direction_decode(dir, ph.id, ph.bounce);
    ph.flags = *p++;
    ph.t_min = 0.f;
  }
  return ph;
}

GISIM_HD inline void pack_hit(const Hit& h, WireFormat f, std::uint8_t* p) {
  if (f == WireFormat::Float) {
    put_vec(p, h.position);
    put_vec(p, h.incoming);
    put_vec(p, h.power);
    put_u32(p, h.photon_id);
    put_u16(p, h.bounce);
    put_u16(p, h.flags);
  } else {
    put_vec(p, h.position);
    rgbe_encode(h.power, p);
    p += 4;
    direction_encode(h.incoming, p);
    p += 2;
    *p++ = saturate_u8(h.bounce);
    *p++ = saturate_u8(h.flags);
  }
}

GISIM_HD inline Hit unpack_hit(const std::uint8_t* p, WireFormat f) {
  Hit h;
  if (f == WireFormat::Float) {
    h.position = get_vec(p);
    h.incoming = get_vec(p);
    h.power = get_vec(p);
    h.photon_id = get_u32(p);
    h.bounce = get_u16(p);
    h.flags = get_u16(p);
  } else {
    h.position = get_vec(p);
    h.power = rgbe_decode(p);
    p += 4;
    h.incoming = direction_decode(p);
    p += 2;
    h.bounce = *p++;
    h.flags = *p++;
    h.photon_id = 0;
  }
  h.normal = -h.incoming;
  return h;
}

// The photon as the rank it is sent to unpacks it. Float: the photon itself (the format is lossless).
// Compact: origin at the resume point, t_min = 0, power and direction as decoded. Whoever picks the
// receiver by the photon's ray must pick it by this ray, or the receiver gets photons whose ray does
// not enter its leaf.
GISIM_HD inline Photon as_received(const Photon& p, WireFormat f) {
  if (f == WireFormat::Float) return p;
  std::uint8_t record[kCompactPhotonBytes];
  pack_photon(p, f, record);
  return unpack_photon(record, f);
}

// The leaf a photon sent in format f enters as its receiver decodes it: the first along its ray when
// fresh, else the next after its t_min (kd_walk.hpp). Float: exactly the binning of the float ray.
GISIM_HD inline LeafEntry leaf_entered_on_arrival(const KdTreeView& tree, const Photon& p, bool fresh, WireFormat f,
                                                  WorkCounters* counters) {
  const Photon q = as_received(p, f);
  const Ray ray{q.origin, q.direction};
  return fresh ? first_leaf(tree, ray, counters) : next_leaf(tree, ray, q.t_min, counters);
}

// ---- buffers (host) ----
// The number of records of `record_bytes` in a buffer of `bytes`; throws std::invalid_argument naming
// `what` when the size is not a whole number of records.
std::size_t whole_records(std::size_t bytes, std::size_t record_bytes, const char* what);

// Calls visit(photon) for each photon record of a buffer, in order, with no vector in between (the
// master bins returned photons straight from the wire). Throws and counts as unpack_photons.
template <class Visit>
void for_each_photon(const std::uint8_t* data, std::size_t bytes, WireFormat f, WorkCounters& c, Visit&& visit) {
  const std::size_t rb = photon_bytes(f), n = whole_records(bytes, rb, "photons");
  for (std::size_t i = 0; i < n; ++i) visit(unpack_photon(data + i * rb, f));
  c.bytes_packed += bytes;
}

// Appends n records to out; counts bytes_packed.
void pack_photons(const Photon* photons, std::size_t n, WireFormat f, std::vector<std::uint8_t>& out, WorkCounters& c);
void pack_hits(const Hit* hits, std::size_t n, WireFormat f, std::vector<std::uint8_t>& out, WorkCounters& c);
// Appends the records of a buffer; throws std::invalid_argument when its size is not a whole number of
// records. Counts bytes_packed (bytes read).
void unpack_photons(const std::uint8_t* data, std::size_t bytes, WireFormat f, std::vector<Photon>& out,
                    WorkCounters& c);
void unpack_hits(const std::uint8_t* data, std::size_t bytes, WireFormat f, std::vector<Hit>& out, WorkCounters& c);

}  // namespace gisim
