#include "wire_format.hpp"

#include <stdexcept>
#include <string>

namespace gisim {

void pack_photons(const Photon* photons, std::size_t n, WireFormat f, std::vector<std::uint8_t>& out, WorkCounters& c) {
  const std::size_t rb = photon_bytes(f), start = out.size();
  out.resize(start + n * rb);
  for (std::size_t i = 0; i < n; ++i) pack_photon(photons[i], f, out.data() + start + i * rb);
  c.bytes_packed += n * rb;
}

void pack_hits(const Hit* hits, std::size_t n, WireFormat f, std::vector<std::uint8_t>& out, WorkCounters& c) {
  const std::size_t rb = hit_bytes(f), start = out.size();
  out.resize(start + n * rb);
  for (std::size_t i = 0; i < n; ++i) pack_hit(hits[i], f, out.data() + start + i * rb);
  c.bytes_packed += n * rb;
}

std::size_t whole_records(std::size_t bytes, std::size_t rb, const char* what) {
  if (bytes % rb != 0)
    throw std::invalid_argument(std::string("unpack ") + what + ": " + std::to_string(bytes) +
                                " bytes is not a multiple of the " + std::to_string(rb) + "-byte record");
  return bytes / rb;
}

void unpack_photons(const std::uint8_t* data, std::size_t bytes, WireFormat f, std::vector<Photon>& out,
                    WorkCounters& c) {
  for_each_photon(data, bytes, f, c, [&out](const Photon& p) { out.push_back(p); });
}

void unpack_hits(const std::uint8_t* data, std::size_t bytes, WireFormat f, std::vector<Hit>& out, WorkCounters& c) {
  const std::size_t rb = hit_bytes(f), n = whole_records(bytes, rb, "hits");
  for (std::size_t i = 0; i < n; ++i) out.push_back(unpack_hit(data + i * rb, f));
  c.bytes_packed += bytes;
}

}  // namespace gisim
