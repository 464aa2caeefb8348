#pragma once
// A frame's photon map on disk (`.hits`), documented in docs/photon_map_format.md; tools/read_photon_map.py
// reads it too.
//
//   header, 32 bytes, little-endian:
//     magic       8 bytes  "GSPMAP01"
//     version     u32      1
//     record      u32      44 (bytes per hit)
//     hits        u64      number of records that follow
//     emitted     u64      photons emitted in the frame (0: unknown); the growing_k rule needs it
//   records: hits x 44 bytes in the float wire format (wire_format.hpp): position 3xf32 | incoming
//     3xf32 | power 3xf32 (watts) | photon_id u32 | bounce u16 | flags u16
// Sorted by (photon id, bounce), so maps from runs on different slave counts (or back ends) compare
// byte for byte.
#include "photon.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace gisim {

struct PhotonMapFile {
  std::vector<Hit> hits;
  std::uint64_t emitted = 0;  // 0: unknown
};

void write_photon_map(const std::vector<Hit>& hits, const std::string& path, std::uint64_t emitted = 0);
// Throws std::runtime_error naming the file for a missing, truncated or foreign file.
PhotonMapFile read_photon_map_file(const std::string& path);
std::vector<Hit> read_photon_map(const std::string& path);

}  // namespace gisim
