#pragma once
// Photon buffers between kernels as structure-of-arrays streams.
//
// Layout (one stream per field, n entries each, photon i at index i in every stream):
//   origin_x, origin_y, origin_z      float   12 B/photon
//   direction_x, direction_y, direction_z  float  12 B/photon
//   power_r, power_g, power_b         float   12 B/photon
//   t_min                             float    4 B/photon
//   id                                uint32   4 B/photon
//   bounce, flags                     uint16   2 + 2 B/photon
// 48 bytes per photon in all, the fields of core::Photon. Why SoA: the paper streams photon
// origins, directions and powers to the device; a warp's 32 threads then read 32 consecutive floats
// of one stream (one 128-byte transaction per field) instead of 32 strided 48-byte records, and a
// kernel that needs only some fields (binning reads origin, direction, t_min) touches only those.
// Hits stay array-of-structures core::Hit records (written once, read by the photon map builder).
//
// load_photon / store_photon are GISIM_HD: the CUDA kernels and their CPU twins use the same ones.
#include "hd.hpp"
#include "photon.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace gisim::kernels {

constexpr std::size_t kSoaBytesPerPhoton = 10 * sizeof(float) + sizeof(std::uint32_t) + 2 * sizeof(std::uint16_t);

// Non-owning pointers to the streams (host or device memory).
struct PhotonSoA {
  float* ox = nullptr;
  float* oy = nullptr;
  float* oz = nullptr;
  float* dx = nullptr;
  float* dy = nullptr;
  float* dz = nullptr;
  float* pr = nullptr;
  float* pg = nullptr;
  float* pb = nullptr;
  float* t_min = nullptr;
  std::uint32_t* id = nullptr;
  std::uint16_t* bounce = nullptr;
  std::uint16_t* flags = nullptr;
  std::uint32_t count = 0;
};

GISIM_HD inline Photon load_photon(const PhotonSoA& s, std::uint32_t i) {
  Photon p;
  p.origin = Vec3{s.ox[i], s.oy[i], s.oz[i]};
  p.direction = Vec3{s.dx[i], s.dy[i], s.dz[i]};
  p.power = Vec3{s.pr[i], s.pg[i], s.pb[i]};
  p.t_min = s.t_min[i];
  p.id = s.id[i];
  p.bounce = s.bounce[i];
  p.flags = s.flags[i];
  return p;
}

GISIM_HD inline void store_photon(const PhotonSoA& s, std::uint32_t i, const Photon& p) {
  s.ox[i] = p.origin.x;
  s.oy[i] = p.origin.y;
  s.oz[i] = p.origin.z;
  s.dx[i] = p.direction.x;
  s.dy[i] = p.direction.y;
  s.dz[i] = p.direction.z;
  s.pr[i] = p.power.x;
  s.pg[i] = p.power.y;
  s.pb[i] = p.power.z;
  s.t_min[i] = p.t_min;
  s.id[i] = p.id;
  s.bounce[i] = p.bounce;
  s.flags[i] = p.flags;
}

// Host-side owner: the ten float streams in one vector (stream k at k * count), then the integers.
struct PhotonStreams {
  std::vector<float> floats;  // 10 * count
  std::vector<std::uint32_t> id;
  std::vector<std::uint16_t> bounce;
  std::vector<std::uint16_t> flags;

  std::uint32_t size() const { return static_cast<std::uint32_t>(id.size()); }
  void resize(std::uint32_t n) {
    floats.assign(std::size_t(10) * n, 0.f);
    id.assign(n, 0u);
    bounce.assign(n, 0u);
    flags.assign(n, 0u);
  }
  PhotonSoA view() {
    PhotonSoA v;
    const std::size_t n = id.size();
    float* f = floats.data();
    v.ox = f;
    v.oy = f + n;
    v.oz = f + 2 * n;
    v.dx = f + 3 * n;
    v.dy = f + 4 * n;
    v.dz = f + 5 * n;
    v.pr = f + 6 * n;
    v.pg = f + 7 * n;
    v.pb = f + 8 * n;
    v.t_min = f + 9 * n;
    v.id = id.data();
    v.bounce = bounce.data();
    v.flags = flags.data();
    v.count = static_cast<std::uint32_t>(n);
    return v;
  }
  Photon get(std::uint32_t i) { return load_photon(view(), i); }
  void set(std::uint32_t i, const Photon& p) { store_photon(view(), i, p); }
  static PhotonStreams from(const std::vector<Photon>& photons) {
    PhotonStreams s;
    s.resize(static_cast<std::uint32_t>(photons.size()));
    const PhotonSoA v = s.view();
    for (std::uint32_t i = 0; i < v.count; ++i) store_photon(v, i, photons[i]);
    return s;
  }
  // Into a vector the caller keeps (a frame loop reuses it: no allocation and first touch per frame).
  void to_photons(std::vector<Photon>& out) {
    out.resize(id.size());
    const PhotonSoA v = view();
    for (std::uint32_t i = 0; i < v.count; ++i) out[i] = load_photon(v, i);
  }
  std::vector<Photon> to_photons() {
    std::vector<Photon> out;
    to_photons(out);
    return out;
  }
};

}  // namespace gisim::kernels
