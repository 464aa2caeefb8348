#pragma once
// Linear BVH (Lauterbach et al. 2009 / Karras 2012 topology) over a subset of a scene's primitives:
// a slave's leaf, rebuilt every frame.
//
// Build (host): 30-bit Morton code (10 bits per axis) of each primitive's bounds centre, normalised to
// the bounds of the centres; sort by (code, primitive id); split every range at the highest bit where
// the codes of its ends differ (the radix-tree split of Karras 2012; equal codes split at the middle);
// // ranges of <= kBvhLeafSize primitives become leaves. The binary tree is then collapsed into an 8-wide
// one (each node takes up to eight descendants, opening the child of largest surface area first):
// a 256-byte node holds its children's boxes (structure of arrays) and, per child, an interior node
// index or a leaf's range of primitives. A third of the binary depth means fewer dependent cache
// misses, which bound traversal on large scenes (8-wide: 21.9 nodes and leaves entered per ray on the
// 1M-triangle benchmark scene, 4-wide: 31.5). Nodes are stored depth first in one flat array.
//
// Traversal: bvh_traversal.hpp.
#include "geometry.hpp"
#include "hd.hpp"
#include "scene.hpp"
#include "work_counters.hpp"

#include <cfloat>
#include <cstdint>
#include <cstring>
#include <vector>

namespace gisim {

constexpr std::uint32_t kBvhLeafSize = 4;
constexpr int kBvhWidth = 8;        // children per node of the collapsed tree
constexpr int kBvhStackSize = 128;  // kBvhWidth - 1 pushes per level; the build checks the bound
constexpr std::uint32_t kNoPrimitive = 0xffffffffu;

// A child reference: a leaf (count > 0: primitives [index, index + count) of the leaf order) or an
// interior node (count == 0: nodes[index]).
struct BvhRef {
  std::uint32_t index = 0;
  std::uint32_t count = 0;
};

constexpr std::uint32_t kBvhNoChild = 0xffffffffu;  // BvhRef::count of an unused child slot

struct alignas(64) BvhNode {
  float lo_x[kBvhWidth], lo_y[kBvhWidth], lo_z[kBvhWidth], hi_x[kBvhWidth], hi_y[kBvhWidth], hi_z[kBvhWidth];
  BvhRef child[kBvhWidth];  // unused slots have count == kBvhNoChild (and an empty box)

  GISIM_HD AABB box(int i) const {
    AABB b;
    b.lo = Vec3{lo_x[i], lo_y[i], lo_z[i]};
    b.hi = Vec3{hi_x[i], hi_y[i], hi_z[i]};
    return b;
  }
};

// A primitive copied into the BVH's leaf order, so a leaf's primitives are contiguous in memory
// (a 1M-triangle traversal is bound by cache misses). Triangle: a = v0, b = v1 - v0, c = v2 - v0
// (the edges intersect_triangle computes first, computed once here); sphere: a = centre, b.x = radius.
// Intersections are bit-identical to those with the scene's own primitives.
struct PackedPrim {
  Vec3 a, b, c;
  std::uint32_t id = 0;  // scene primitive id: < triangle_count is a triangle
};

struct BvhView {
  AABB root_box;
  BvhRef root;  // count == 0 with node_count == 0: empty
  const BvhNode* nodes = nullptr;
  const std::uint32_t* prim_ids = nullptr;  // scene primitive ids (triangles, then spheres), leaf order
  const PackedPrim* prims = nullptr;        // the same primitives' data, leaf order
  std::uint32_t node_count = 0;
};

// The scene's geometry as flat arrays, copyable to a device.
struct GeometryView {
  const Triangle* triangles = nullptr;
  std::uint32_t triangle_count = 0;
  const Sphere* spheres = nullptr;
  std::uint32_t sphere_count = 0;
};

GeometryView geometry_view(const Scene& scene);

// Host allocator for the large BVH arrays: 2 MiB-aligned blocks advised as transparent huge pages
// (Linux madvise mode). A 1M-triangle traversal touches ~60 MB at random: with 4 KiB pages nearly every
// node fetch is also a TLB miss. Small arrays use the ordinary heap.
void* bvh_allocate(std::size_t bytes);
void bvh_deallocate(void* p, std::size_t bytes);

template <class T>
struct BvhAllocator {
  using value_type = T;
  BvhAllocator() = default;
  template <class U>
  BvhAllocator(const BvhAllocator<U>&) {}
  T* allocate(std::size_t n) { return static_cast<T*>(bvh_allocate(n * sizeof(T))); }
  void deallocate(T* p, std::size_t n) { bvh_deallocate(p, n * sizeof(T)); }
  template <class U>
  bool operator==(const BvhAllocator<U>&) const {
    return true;
  }
  template <class U>
  bool operator!=(const BvhAllocator<U>&) const {
    return false;
  }
};

struct Lbvh {
  std::vector<BvhNode, BvhAllocator<BvhNode>> nodes;
  std::vector<std::uint32_t> prim_ids;
  std::vector<PackedPrim, BvhAllocator<PackedPrim>> prims;
  AABB bounds;  // of all its primitives (empty when none): the root box
  BvhRef root;

  BvhView view() const {
    return BvhView{bounds, root, nodes.data(), prim_ids.data(), prims.data(), static_cast<std::uint32_t>(nodes.size())};
  }
};

// Builds over the given primitive ids (need not be sorted; duplicates are the caller's error).
// Counts bvh_primitives_built. Throws std::invalid_argument for an id out of range or a primitive with
// non-finite bounds (sorting NaN keys would be undefined behaviour).
Lbvh build_lbvh(const GeometryView& geometry, const std::vector<std::uint32_t>& prim_ids, WorkCounters& counters);
// Over all primitives of the scene.
Lbvh build_lbvh_all(const GeometryView& geometry, WorkCounters& counters);

// A binary LBVH node as the level-parallel builders of kernels/ produce it, depth first: an interior
// node (count == 0) has its left child next and its right child at right_or_first; a leaf holds
// primitives [right_or_first, right_or_first + count) of the leaf order.
struct BinaryBvhNode {
  AABB box;
  std::uint32_t right_or_first = 0;
  std::uint32_t count = 0;
};

// Turns such a binary tree into `out`'s 8-wide nodes, root and bounds, exactly as build_lbvh
// collapses its own binary tree; out.prim_ids and out.prims must already be in leaf order.
void collapse_binary_lbvh(const std::vector<BinaryBvhNode>& binary, Lbvh& out);

// A primitive's data as the BVH's leaf order stores it (see PackedPrim); host and device builds share it.
GISIM_HD inline PackedPrim pack_primitive(const GeometryView& g, std::uint32_t id) {
  PackedPrim pp;
  pp.id = id;
  if (id < g.triangle_count) {
    pp.a = g.triangles[id].v0;
    pp.b = g.triangles[id].v1 - g.triangles[id].v0;
    pp.c = g.triangles[id].v2 - g.triangles[id].v0;
  } else {
    const Sphere& s = g.spheres[id - g.triangle_count];
    pp.a = s.center;
    pp.b = Vec3{s.radius, 0.f, 0.f};
    pp.c = Vec3{0.f, 0.f, 0.f};
  }
  return pp;
}

// 30-bit Morton code of a point with coordinates in [0, 1] (clamped).
GISIM_HD inline std::uint32_t morton3_30(float x, float y, float z) {
  auto spread = [](float v) -> std::uint32_t {
    v = fminf(fmaxf(v * 1024.f, 0.f), 1023.f);
    std::uint32_t b = static_cast<std::uint32_t>(v);
    b = (b * 0x00010001u) & 0xFF0000FFu;
    b = (b * 0x00000101u) & 0x0F00F00Fu;
    b = (b * 0x00000011u) & 0xC30C30C3u;
    b = (b * 0x00000005u) & 0x49249249u;
    return b;
  };
  return (spread(x) << 2) | (spread(y) << 1) | spread(z);
}

GISIM_HD inline AABB primitive_bounds(const GeometryView& g, std::uint32_t prim) {
  return prim < g.triangle_count ? bounds_of(g.triangles[prim]) : bounds_of(g.spheres[prim - g.triangle_count]);
}

GISIM_HD inline float intersect_primitive(const GeometryView& g, std::uint32_t prim, const Ray& ray, float t_min,
                                          float t_max) {
  return prim < g.triangle_count ? intersect_triangle(g.triangles[prim], ray, t_min, t_max)
                                 : intersect_sphere(g.spheres[prim - g.triangle_count], ray, t_min, t_max);
}

}  // namespace gisim
