// ReceiveBuffer: a bound reserved as address space, memory held only where messages wrote.
#include <catch2/catch.hpp>

#include "frontend/launch/process_tree.hpp"
#include "rank/receive_buffer.hpp"

#include <unistd.h>

#include <cstring>
#include <vector>

using gisim::ReceiveBuffer;

namespace {
constexpr std::size_t kMiB = 1024 * 1024;
std::uint64_t my_resident_bytes() { return gisim::process_tree_resident_bytes(getpid()); }
}  // namespace

TEST_CASE("a receive buffer reserves its bound without holding it, and holds what messages wrote") {
  ReceiveBuffer buffer;
  const std::uint64_t before = my_resident_bytes();
  REQUIRE(before > 0);
  buffer.reserve(1024 * kMiB);  // a slave's bound: every photon of a frame
  CHECK(buffer.capacity() >= 1024 * kMiB);
  CHECK(buffer.held_bytes() == 0);
  // A 3 MiB message lands: about 3 MiB more resident, not the gigabyte bound (nothing zeroed it).
  std::memset(buffer.data(), 0x5a, 3 * kMiB);
  buffer.note_received(3 * kMiB);
  const std::uint64_t after = my_resident_bytes();
  CHECK(after - before >= 3 * kMiB);
  CHECK(after - before < 64 * kMiB);
  CHECK(buffer.held_bytes() == 3 * kMiB);
  // Smaller messages keep the high-water mark; the bytes are there to read.
  buffer.note_received(100);
  CHECK(buffer.held_bytes() == 3 * kMiB);
  CHECK(buffer.data()[3 * kMiB - 1] == 0x5a);
}

TEST_CASE("a receive buffer grows its reservation geometrically and keeps it for smaller bounds") {
  ReceiveBuffer buffer;
  const std::size_t page = std::size_t(sysconf(_SC_PAGE_SIZE));
  buffer.reserve(page);
  CHECK(buffer.capacity() == page);
  std::uint8_t* const first = buffer.data();
  buffer.reserve(page / 2);  // fits: the same reservation
  CHECK(buffer.data() == first);
  buffer.note_received(page);
  buffer.reserve(page + 1);  // a larger bound: at least twice the old one, and nothing held yet
  CHECK(buffer.capacity() >= 2 * page);
  CHECK(buffer.held_bytes() == 0);
  ReceiveBuffer moved = std::move(buffer);
  CHECK(moved.capacity() >= 2 * page);
  CHECK(buffer.capacity() == 0);
  CHECK(buffer.data() == nullptr);
}

TEST_CASE("receive buffers of bounds below a page share pages and still count a page held") {
  const std::size_t page = std::size_t(sysconf(_SC_PAGE_SIZE));
  constexpr std::size_t kBuffers = 4096, kBound = 72;  // a slave's bound in the 16,384-slave worst case
  const std::uint64_t before = my_resident_bytes();
  std::vector<ReceiveBuffer> buffers(kBuffers);
  for (auto& b : buffers) {
    b.reserve(kBound);
    CHECK(b.capacity() >= kBound);
    std::memset(b.data(), 0x5a, kBound);
    b.note_received(kBound);
  }
  // A page each would be 16 MiB at 4 KiB pages; packed, well under a quarter of that.
  CHECK(my_resident_bytes() - before < kBuffers * page / 4);
  CHECK(buffers.front().held_bytes() == page);  // the memory figure a rank reports is unchanged
  buffers.front().reserve(page);                // outgrowing the heap block moves to a mapping
  CHECK(buffers.front().capacity() == page);
  CHECK(buffers.front().held_bytes() == 0);
}
