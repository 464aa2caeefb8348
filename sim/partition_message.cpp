#include "partition_message.hpp"

#include <cstring>
#include <stdexcept>

namespace gisim {

namespace {

template <class T>
void append(std::vector<std::uint8_t>& out, const T* data, std::size_t n) {
  const std::uint64_t count = n;
  const auto* c = reinterpret_cast<const std::uint8_t*>(&count);
  out.insert(out.end(), c, c + sizeof count);
  if (n == 0) return;  // data may be null: no pointer arithmetic on it
  const auto* d = reinterpret_cast<const std::uint8_t*>(data);
  out.insert(out.end(), d, d + n * sizeof(T));
}

template <class T>
std::vector<T> take(const std::vector<std::uint8_t>& in, std::size_t& at) {
  std::uint64_t count = 0;
  if (at + sizeof count > in.size()) throw std::runtime_error("partition message truncated");
  std::memcpy(&count, in.data() + at, sizeof count);
  at += sizeof count;
  if (at + count * sizeof(T) > in.size()) throw std::runtime_error("partition message truncated");
  std::vector<T> out(count);
  // An empty vector's data() may be null, and memcpy from or to null is undefined even for 0 bytes.
  if (count > 0) std::memcpy(out.data(), in.data() + at, count * sizeof(T));
  at += count * sizeof(T);
  return out;
}

}  // namespace

std::vector<std::uint8_t> encode_partition(const SlavePartition& p) {
  std::vector<std::uint8_t> out;
  append(out, &p.leaf_box, 1);
  append(out, p.triangles.data(), p.triangles.size());
  append(out, p.spheres.data(), p.spheres.size());
  append(out, p.materials.data(), p.materials.size());
  return out;
}

SlavePartition decode_partition(const std::vector<std::uint8_t>& bytes) {
  std::size_t at = 0;
  SlavePartition p;
  const auto box = take<AABB>(bytes, at);
  if (box.size() != 1) throw std::runtime_error("partition message without its leaf box");
  p.leaf_box = box[0];
  p.triangles = take<Triangle>(bytes, at);
  p.spheres = take<Sphere>(bytes, at);
  p.materials = take<SurfaceMaterial>(bytes, at);
  return p;
}

}  // namespace gisim
