// A slave's share may hold no spheres or no triangles: encoding and decoding it must not pass a null
// pointer to memcpy (issue 14: UBSan, "null pointer passed as argument 2", in every physical run
// where a leaf had no spheres). The sanitize preset (tools/sanitize_tests.sh) makes that a failure.
#include <catch2/catch.hpp>

#include "common/partition_message.hpp"

using namespace gisim;

TEST_CASE("a share without spheres, triangles or materials round-trips") {
  SlavePartition p;
  p.leaf_box.lo = Vec3{-1.f, -2.f, -3.f};
  p.leaf_box.hi = Vec3{1.f, 2.f, 3.f};
  const SlavePartition empty = decode_partition(encode_partition(p));
  CHECK(empty.triangles.empty());
  CHECK(empty.spheres.empty());
  CHECK(empty.materials.empty());
  CHECK(empty.leaf_box.hi.z == 3.f);
  p.triangles.push_back(Triangle{Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}, 0});
  const SlavePartition one = decode_partition(encode_partition(p));
  REQUIRE(one.triangles.size() == 1);
  CHECK(one.triangles[0].v1.x == 1.f);
  CHECK(one.spheres.empty());
  CHECK_THROWS(decode_partition(std::vector<std::uint8_t>(5, 0)));
}
