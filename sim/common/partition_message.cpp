#include "common/partition_message.hpp"

#include <cstring>
#include <stdexcept>

namespace gisim {

namespace {

template <class T>
void append(std::vector<std::uint8_t>& out, const T* data, std::size_t n) {
  const std::uint64_t count = n;
  const std::size_t at = out.size();
  out.resize(at + sizeof count + n * sizeof(T));
  std::memcpy(out.data() + at, &count, sizeof count);
  // An empty vector's data() may be null, and memcpy from null is undefined even for 0 bytes.
  if (n > 0) std::memcpy(out.data() + at + sizeof count, data, n * sizeof(T));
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
