#include "common/photon_map_file.hpp"

#include "common/write_failure.hpp"
#include "json_reader.hpp"
#include "wire_format.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace gisim {

namespace {
constexpr char kMagic[8] = {'G', 'S', 'P', 'M', 'A', 'P', '0', '1'};
constexpr std::size_t kHeaderBytes = 32;
constexpr std::uint32_t kVersion = 1;
}  // namespace

void write_photon_map(const std::vector<Hit>& hits, const std::string& path, std::uint64_t emitted) {
  std::vector<Hit> sorted = hits;
  std::sort(sorted.begin(), sorted.end(), [](const Hit& a, const Hit& b) {
    return a.photon_id != b.photon_id ? a.photon_id < b.photon_id : a.bounce < b.bounce;
  });
  std::vector<std::uint8_t> bytes(kHeaderBytes);
  std::uint8_t* p = bytes.data();
  std::memcpy(p, kMagic, 8);
  p += 8;
  put_u32(p, kVersion);
  put_u32(p, static_cast<std::uint32_t>(kFloatHitBytes));
  const std::uint64_t n = sorted.size();
  std::memcpy(p, &n, 8);
  std::memcpy(p + 8, &emitted, 8);
  WorkCounters unused;
  pack_hits(sorted.data(), sorted.size(), WireFormat::Float, bytes, unused);
  // a temporary name, renamed when whole: an interrupted write leaves no complete-looking map
  const std::string partial = path + ".partial";
  {
    std::ofstream out(partial, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    out.flush();
    if (!out) throw_write_failure(path, "photon map");
  }
  if (std::rename(partial.c_str(), path.c_str()) != 0) throw_write_failure(path, "photon map");
}

PhotonMapFile read_photon_map_file(const std::string& path) {
  require_regular_file(path);  // a FIFO would block the open, a folder fail mid-read
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot read photon map");
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() < kHeaderBytes || std::memcmp(bytes.data(), kMagic, 8) != 0)
    throw std::runtime_error(path + ": not a gisim photon map (no \"GSPMAP01\" header)");
  const std::uint8_t* p = bytes.data() + 8;
  const std::uint32_t version = get_u32(p), record = get_u32(p);
  std::uint64_t n = 0;
  PhotonMapFile f;
  std::memcpy(&n, p, 8);
  std::memcpy(&f.emitted, p + 8, 8);
  if (version != kVersion || record != kFloatHitBytes)
    throw std::runtime_error(path + ": photon map version " + std::to_string(version) + " with " +
                             std::to_string(record) + "-byte records; this gisim reads version 1, 44-byte records");
  const std::size_t record_bytes = bytes.size() - kHeaderBytes;
  if (record_bytes % kFloatHitBytes != 0 || record_bytes / kFloatHitBytes != n)  // no product to overflow
    throw std::runtime_error(path + ": photon map header says " + std::to_string(n) + " hits but the file holds " +
                             std::to_string(bytes.size() - kHeaderBytes) + " record bytes (truncated?)");
  WorkCounters unused;
  unpack_hits(bytes.data() + kHeaderBytes, bytes.size() - kHeaderBytes, WireFormat::Float, f.hits, unused);
  for (std::size_t i = 0; i < f.hits.size(); ++i) {
    const Hit& h = f.hits[i];
    for (const auto& [v, what] :
         {std::pair{h.position, "position"}, {h.incoming, "direction"}, {h.normal, "normal"}, {h.power, "power"}})
      if (!(std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z)))
        throw std::runtime_error(path + ": hit " + std::to_string(i) + " (photon " + std::to_string(h.photon_id) +
                                 ") has a non-finite " + what + "; a photon map gisim wrote holds finite numbers only");
  }
  return f;
}

std::vector<Hit> read_photon_map(const std::string& path) { return read_photon_map_file(path).hits; }

}  // namespace gisim
