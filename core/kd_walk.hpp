#pragma once
// Master binning over the SAH k-d partition: the per-photon part, GISIM_HD, shared by the CPU and
// CUDA back ends. Flat arrays, no pointers between nodes, no allocation, fixed-size stack, nothing
// from the host-only build API, so a .cu file can include this header without kdtree.hpp (the
// device-code compile check is tests/core/kd_walk_device_compile.cu). Built by build_partition.
#include "geometry.hpp"
#include "hd.hpp"
#include "work_counters.hpp"

#include <cfloat>
#include <cstdint>

namespace gisim {

constexpr std::uint32_t kNoLeaf = 0xFFFFFFFFu;
constexpr int kKdMaxDepth = 48;  // hard bound on tree depth = traversal stack size

// 8 bytes. Interior: meta = (first_child << 2) | axis, children at first_child and first_child + 1
// (lower side first). Leaf: meta = (leaf_id << 2) | 3, split unused.
struct KdNode {
  float split = 0.f;
  std::uint32_t meta = 3u;
  GISIM_HD bool is_leaf() const { return (meta & 3u) == 3u; }
  GISIM_HD int axis() const { return int(meta & 3u); }
  GISIM_HD std::uint32_t payload() const { return meta >> 2; }
};

struct KdLeaf {
  AABB box;
  std::uint32_t first_primitive = 0;  // into Partition::leaf_primitives
  std::uint32_t primitive_count = 0;
  std::uint32_t slave = 0;  // 0-based slave index (rank = slave + 1 in the MPI program)
  std::uint32_t depth = 0;
};

// What the device needs: plain pointers into the Partition's arrays.
struct KdTreeView {
  const KdNode* nodes = nullptr;
  std::uint32_t node_count = 0;
  const KdLeaf* leaves = nullptr;
  std::uint32_t leaf_count = 0;
  AABB bounds;
};

struct LeafEntry {
  std::uint32_t leaf = kNoLeaf;  // kNoLeaf: the ray misses the scene bounds within [t_min, t_max]
  float t_enter = 0.f;           // parametric interval of the ray inside the leaf
  float t_exit = 0.f;
};

// The first leaf the ray enters at or after t_min (the paper's "closest node"); a ray starting
// inside a leaf gets that leaf with t_enter = t_min. Rules for points on a split plane: the side the
// ray moves into; a ray lying in the plane (zero direction component) takes the lower side. With
// skip_empty, leaves without primitives are passed over. Counts kd_nodes_visited.
GISIM_HD inline LeafEntry first_leaf(const KdTreeView& tree, const Ray& ray, float t_min, float t_max,
                                     WorkCounters* counters, bool skip_empty = false) {
  LeafEntry out;
  float t0 = 0.f, t1 = 0.f;
  if (tree.node_count == 0 || tree.bounds.empty() || !intersect_box(tree.bounds, ray, t_min, t_max, &t0, &t1))
    return out;
  struct Item {
    std::uint32_t node;
    float t0, t1;
  };
  Item stack[kKdMaxDepth + 1];
  int sp = 0;
  std::uint32_t node = 0;
  std::uint64_t visited = 0;
  for (;;) {
    ++visited;
    const KdNode n = tree.nodes[node];
    if (n.is_leaf()) {
      const std::uint32_t leaf = n.payload();
      if (!skip_empty || tree.leaves[leaf].primitive_count > 0) {
        out.leaf = leaf;
        out.t_enter = t0;
        out.t_exit = t1;
        break;
      }
      if (sp == 0) break;
      --sp;
      node = stack[sp].node;
      t0 = stack[sp].t0;
      t1 = stack[sp].t1;
      continue;
    }
    const int axis = n.axis();
    const float o = ray.origin[axis];
    const float d = ray.direction[axis];
    const float s = n.split;
    const std::uint32_t lower = n.payload(), upper = lower + 1;
    // Same expressions as intersect_box, so plane crossings and box entries are the same floats, and
    // the same notion of parallel (1/d not finite: +0, -0 or denormal d).
    const float inv = 1.f / d;
    if (!is_finite(inv)) {  // parallel to the plane: never crosses it; in the plane: lower side
      node = o <= s ? lower : upper;
      continue;
    }
    const float t_split = (s - o) * inv;
    const std::uint32_t first = d > 0.f ? lower : upper;
    const std::uint32_t second = d > 0.f ? upper : lower;
    if (t_split <= t0) {
      node = second;
    } else if (t_split >= t1) {
      node = first;
    } else {
      stack[sp].node = second;
      stack[sp].t0 = t_split;
      stack[sp].t1 = t1;
      ++sp;
      node = first;
      t1 = t_split;
    }
  }
  if (counters) counters->kd_nodes_visited += visited;
  return out;
}

GISIM_HD inline LeafEntry first_leaf(const KdTreeView& tree, const Ray& ray, WorkCounters* counters) {
  return first_leaf(tree, ray, 0.f, FLT_MAX, counters);
}

// The t at which a ray inside `leaf` leaves that leaf's box (slab exit, scaled by 1+2*gamma(3) as in
// intersect_box, so it lies at or just past the shared face). Returns t_from if the ray does not
// overlap the box after t_from.
GISIM_HD inline float leaf_exit(const KdTreeView& tree, std::uint32_t leaf, const Ray& ray, float t_from) {
  float t0 = 0.f, t1 = 0.f;
  if (leaf >= tree.leaf_count || !intersect_box(tree.leaves[leaf].box, ray, t_from, FLT_MAX, &t0, &t1)) return t_from;
  return t1;
}

// Hand-off of a photon that left a partition: the first leaf entered at or after t_from (usually
// t_from = leaf_exit(...) of the leaf it left). kNoLeaf when it leaves the scene. Always makes
// progress: a zero-length overlap with the scene bounds at t_from (the ray is on the boundary, leaving)
// counts as leaving, so walking leaf_exit/next_leaf visits each leaf at most once and terminates.
GISIM_HD inline LeafEntry next_leaf(const KdTreeView& tree, const Ray& ray, float t_from, WorkCounters* counters,
                                    bool skip_empty = false) {
  LeafEntry e = first_leaf(tree, ray, t_from, FLT_MAX, counters, skip_empty);
  if (e.leaf != kNoLeaf && !(e.t_exit > e.t_enter)) e = LeafEntry{};
  return e;
}

}  // namespace gisim
