#include "lbvh.hpp"

#include <algorithm>
#include <cstdlib>
#include <new>
#include <stdexcept>
#include <string>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace gisim {

namespace {
constexpr std::size_t kHugePage = std::size_t{2} << 20;
constexpr std::size_t kHugeThreshold = std::size_t{4} << 20;  // below this, the ordinary heap
}  // namespace

void* bvh_allocate(std::size_t bytes) {
  if (bytes < kHugeThreshold) {
    void* p = ::operator new (bytes, std::align_val_t{64});
    return p;
  }
  const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
  void* p = std::aligned_alloc(kHugePage, rounded);
  if (!p) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  madvise(p, rounded, MADV_HUGEPAGE);  // advice only: failure leaves ordinary pages
#endif
  return p;
}

void bvh_deallocate(void* p, std::size_t bytes) {
  if (bytes < kHugeThreshold) {
    ::operator delete (p, std::align_val_t{64});
    return;
  }
  std::free(p);
}

GeometryView geometry_view(const Scene& scene) {
  return GeometryView{scene.triangles.data(), static_cast<std::uint32_t>(scene.triangles.size()), scene.spheres.data(),
                      static_cast<std::uint32_t>(scene.spheres.size())};
}

namespace {

// Leading zeros of a 32-bit word, 32 for zero (__builtin_clz(0) is undefined).
int clz32(std::uint32_t x) { return x == 0 ? 32 : __builtin_clz(x); }

struct Node2 {
  AABB box[2];
  BvhRef child[2];
};

struct Builder {
  const std::vector<std::uint64_t>& keys;  // (morton << 32) | local index, sorted
  const std::vector<AABB>& boxes;          // by local index
  std::vector<Node2> nodes2;
  int max_depth = 0;

  std::uint32_t code(std::size_t i) const { return static_cast<std::uint32_t>(keys[i] >> 32); }

  // Builds the binary tree over sorted range [first, last]; returns its reference and writes its box.
  BvhRef build(std::uint32_t first, std::uint32_t last, int depth, AABB* box_out) {
    max_depth = std::max(max_depth, depth);
    const std::uint32_t count = last - first + 1;
    if (count <= kBvhLeafSize) {
      AABB b;
      for (std::uint32_t i = first; i <= last; ++i) b.expand(boxes[static_cast<std::uint32_t>(keys[i])]);
      *box_out = b;
      return BvhRef{first, count};
    }
    std::uint32_t split;
    const std::uint32_t cf = code(first), cl = code(last);
    if (cf == cl) {
      split = first + (count / 2) - 1;
    } else {
      // Highest differing bit; the last index whose code shares the prefix above and including it.
      const int prefix = clz32(cf ^ cl);
      std::uint32_t lo = first, hi = last;  // code(lo) has the prefix, code(hi) does not
      while (hi - lo > 1) {
        const std::uint32_t mid = lo + (hi - lo) / 2;
        if (clz32(cf ^ code(mid)) > prefix) lo = mid;
        else hi = mid;
      }
      split = lo;
    }
    const std::uint32_t index = static_cast<std::uint32_t>(nodes2.size());
    nodes2.push_back(Node2{});
    AABB lb, rb;
    const BvhRef l = build(first, split, depth + 1, &lb);
    const BvhRef r = build(split + 1, last, depth + 1, &rb);
    Node2& n = nodes2[index];
    n.box[0] = lb;
    n.box[1] = rb;
    n.child[0] = l;
    n.child[1] = r;
    AABB b = lb;
    b.expand(rb);
    *box_out = b;
    return BvhRef{index, 0};
  }
};

// Collapses binary node `n2` into an 8-wide node appended to out; returns its index.
struct Collapser {
  const std::vector<Node2>& n2;
  std::vector<BvhNode, BvhAllocator<BvhNode>>& out;
  int max_depth = 0;

  std::uint32_t collapse(std::uint32_t i2, int depth) {
    max_depth = std::max(max_depth, depth);
    AABB box[kBvhWidth];
    BvhRef ref[kBvhWidth];
    int n = 2;
    box[0] = n2[i2].box[0];
    box[1] = n2[i2].box[1];
    ref[0] = n2[i2].child[0];
    ref[1] = n2[i2].child[1];
    while (n < kBvhWidth) {  // open the interior child of largest surface area
      int pick = -1;
      float area = -1.f;
      for (int c = 0; c < n; ++c)
        if (ref[c].count == 0 && box[c].surface_area() > area) {
          area = box[c].surface_area();
          pick = c;
        }
      if (pick < 0) break;
      const Node2& m = n2[ref[pick].index];
      box[pick] = m.box[0];
      ref[pick] = m.child[0];
      box[n] = m.box[1];
      ref[n] = m.child[1];
      ++n;
    }
    const std::uint32_t index = static_cast<std::uint32_t>(out.size());
    out.push_back(BvhNode{});
    BvhRef final_ref[kBvhWidth];
    for (int c = 0; c < kBvhWidth; ++c) {
      if (c >= n) {
        final_ref[c] = BvhRef{0, kBvhNoChild};
        continue;
      }
      final_ref[c] = ref[c].count == 0 ? BvhRef{collapse(ref[c].index, depth + 1), 0} : ref[c];
    }
    BvhNode& node = out[index];
    for (int c = 0; c < kBvhWidth; ++c) {
      AABB b = box[c < n ? c : 0];
      if (c >= n)
        b = AABB{Vec3{INFINITY, INFINITY, INFINITY}, Vec3{-INFINITY, -INFINITY, -INFINITY}};  // missed by every ray
      node.lo_x[c] = b.lo.x;
      node.lo_y[c] = b.lo.y;
      node.lo_z[c] = b.lo.z;
      node.hi_x[c] = b.hi.x;
      node.hi_y[c] = b.hi.y;
      node.hi_z[c] = b.hi.z;
      node.child[c] = final_ref[c];
    }
    return index;
  }
};

// Collapses the binary tree under nodes2[root] into out.nodes and out.root; `who` names the caller in
// the error thrown when the tree is too deep for the traversal stack.
void collapse_into(const std::vector<Node2>& nodes2, std::uint32_t root, Lbvh& out, const char* who) {
  // An 8-wide node takes in about three binary nodes (a node with c children, c - 1 of them): reserve
  // for that, and give back what a fuller tree left unused, so the slave memory counted is the tree's.
  out.nodes.reserve(nodes2.size() / 3 + 1);
  Collapser c{nodes2, out.nodes};
  out.root = BvhRef{c.collapse(root, 1), 0};
  if (out.nodes.capacity() > out.nodes.size() + out.nodes.size() / 4) out.nodes.shrink_to_fit();
  if ((kBvhWidth - 1) * c.max_depth + 1 > kBvhStackSize)
    throw std::runtime_error(std::string(who) + ": depth " + std::to_string(c.max_depth) +
                             " exceeds the traversal stack");
}

}  // namespace

Lbvh build_lbvh(const GeometryView& g, const std::vector<std::uint32_t>& prim_ids, WorkCounters& counters) {
  Lbvh out;
  const std::size_t n = prim_ids.size();
  counters.bvh_primitives_built += n;
  if (n == 0) return out;
  if (n > 0xffffffffu) throw std::invalid_argument("build_lbvh: too many primitives");
  const std::uint32_t total = g.triangle_count + g.sphere_count;
  std::vector<AABB> boxes(n);
  AABB centres;
  for (std::size_t i = 0; i < n; ++i) {
    if (prim_ids[i] >= total)
      throw std::invalid_argument("build_lbvh: primitive id " + std::to_string(prim_ids[i]) + " out of range");
    boxes[i] = primitive_bounds(g, prim_ids[i]);
    // fminf/fmaxf in bounds_of drop NaN, so check the primitive itself.
    bool finite;
    if (prim_ids[i] < g.triangle_count) {
      const Triangle& t = g.triangles[prim_ids[i]];
      finite = all_finite(t.v0) && all_finite(t.v1) && all_finite(t.v2);
    } else {
      const Sphere& sp = g.spheres[prim_ids[i] - g.triangle_count];
      finite = all_finite(sp.center) && is_finite(sp.radius) && sp.radius >= 0.f;
    }
    if (!finite || !all_finite(boxes[i].lo) || !all_finite(boxes[i].hi))
      throw std::invalid_argument("build_lbvh: primitive " + std::to_string(prim_ids[i]) + " has non-finite bounds");
    centres.expand(boxes[i].centre());
    out.bounds.expand(boxes[i]);
  }
  const Vec3 ext = centres.extent();
  const Vec3 inv{ext.x > 0.f ? 1.f / ext.x : 0.f, ext.y > 0.f ? 1.f / ext.y : 0.f, ext.z > 0.f ? 1.f / ext.z : 0.f};
  std::vector<std::uint64_t> keys(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 c = (boxes[i].centre() - centres.lo) * inv;
    keys[i] = (static_cast<std::uint64_t>(morton3_30(c.x, c.y, c.z)) << 32) | static_cast<std::uint32_t>(i);
  }
  // Ties in the code are ordered by the caller's order; sort the ids first so the tree (and the counted
  // work) depends only on the set of primitives, not on the order they were listed in.
  std::vector<std::uint32_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<std::uint32_t>(i);
  if (!std::is_sorted(prim_ids.begin(), prim_ids.end())) {
    std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return prim_ids[a] < prim_ids[b]; });
    std::vector<std::uint32_t> rank(n);
    for (std::size_t r = 0; r < n; ++r) rank[order[r]] = static_cast<std::uint32_t>(r);
    // re-key with the rank in id order as the tie-breaker, then map back
    std::vector<AABB> sorted_boxes(n);
    for (std::size_t i = 0; i < n; ++i) {
      sorted_boxes[rank[i]] = boxes[i];
      keys[i] = (keys[i] & 0xffffffff00000000ull) | rank[i];
    }
    boxes.swap(sorted_boxes);
  }
  std::sort(keys.begin(), keys.end());
  Builder b{keys, boxes, {}};
  b.nodes2.reserve(2 * (n / kBvhLeafSize + 1));
  AABB root_box;
  const BvhRef root2 = b.build(0, static_cast<std::uint32_t>(n - 1), 1, &root_box);
  if (root2.count > 0) {
    out.root = root2;
  } else {
    collapse_into(b.nodes2, root2.index, out, "build_lbvh");
  }
  out.prim_ids.resize(n);
  out.prims.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t local = static_cast<std::uint32_t>(keys[i]);
    const std::uint32_t id = prim_ids[order[local]];
    out.prim_ids[i] = id;
    out.prims[i] = pack_primitive(g, id);
  }
  return out;
}

void collapse_binary_lbvh(const std::vector<BinaryBvhNode>& binary, Lbvh& out) {
  out.nodes.clear();
  out.root = BvhRef{};
  out.bounds = AABB{};
  if (binary.empty()) return;
  out.bounds = binary[0].box;
  if (binary[0].count > 0) {
    out.root = BvhRef{binary[0].right_or_first, binary[0].count};
    return;
  }
  // Interior binary nodes, renumbered in depth-first order, as the Collapser's Node2 records.
  std::vector<std::uint32_t> index(binary.size(), 0);
  std::uint32_t interior = 0;
  for (std::size_t i = 0; i < binary.size(); ++i)
    if (binary[i].count == 0) index[i] = interior++;
  std::vector<Node2> nodes2(interior);
  auto ref_of = [&](std::uint32_t i) {
    return binary[i].count > 0 ? BvhRef{binary[i].right_or_first, binary[i].count} : BvhRef{index[i], 0};
  };
  for (std::size_t i = 0; i < binary.size(); ++i) {
    if (binary[i].count > 0) continue;
    const std::uint32_t left = std::uint32_t(i) + 1, right = binary[i].right_or_first;
    Node2& n = nodes2[index[i]];
    n.box[0] = binary[left].box;
    n.box[1] = binary[right].box;
    n.child[0] = ref_of(left);
    n.child[1] = ref_of(right);
  }
  collapse_into(nodes2, 0, out, "collapse_binary_lbvh");
}

Lbvh build_lbvh_all(const GeometryView& g, WorkCounters& counters) {
  std::vector<std::uint32_t> ids(g.triangle_count + g.sphere_count);
  for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = static_cast<std::uint32_t>(i);
  return build_lbvh(g, ids, counters);
}

}  // namespace gisim
