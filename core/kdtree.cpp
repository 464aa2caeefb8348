#include "kdtree.hpp"

#include <algorithm>
#include <cmath>
#include <queue>
#include <sstream>
#include <stdexcept>

namespace gisim {

namespace {

// A primitive reference during the build: its bounds clipped to the node box.
struct Ref {
  float lo[3];
  float hi[3];
  std::uint32_t id;
};

struct BuildLeaf {
  AABB box;
  std::vector<Ref> refs;
  std::uint32_t node = 0;
  std::uint32_t depth = 0;
  std::uint32_t bad_refines = 0;
  std::uint64_t seq = 0;  // creation order, for deterministic ties
};

double area_of(const AABB& b) {
  if (b.empty()) return 0.0;
  const double ex = double(b.hi.x) - b.lo.x, ey = double(b.hi.y) - b.lo.y, ez = double(b.hi.z) - b.lo.z;
  return 2.0 * (ex * ey + ey * ez + ez * ex);
}

struct SplitChoice {
  bool found = false;
  int axis = 0;
  float plane = 0.f;
  double cost = 0.0;
};

// A plane strictly inside (lo, hi) at fraction f, computed without overflow for huge boxes.
bool interior_plane(float lo, float hi, double f, float* out) {
  const float p = float(double(lo) * (1.0 - f) + double(hi) * f);
  if (!(p > lo && p < hi)) return false;
  *out = p;
  return true;
}

// Binned SAH over the clipped reference bounds. Cost in units of intersection_cost, relative to the
// node area (constant factors dropped; bad-refine compares with the leaf cost on the same scale).
SplitChoice best_sah_split(const BuildLeaf& leaf, const PartitionOptions& opt, std::vector<std::uint32_t>& start,
                           std::vector<std::uint32_t>& end) {
  SplitChoice best;
  const int k = opt.bins;
  const double parent_area = area_of(leaf.box);
  if (parent_area <= 0.0 && leaf.refs.empty()) return best;
  for (int axis = 0; axis < 3; ++axis) {
    const double lo = leaf.box.lo[axis], hi = leaf.box.hi[axis];
    if (!(hi > lo)) continue;
    const double scale = double(k) / (hi - lo);
    std::fill(start.begin(), start.end(), 0u);
    std::fill(end.begin(), end.end(), 0u);
    for (const Ref& r : leaf.refs) {
      double b0 = (double(r.lo[axis]) - lo) * scale;
      double b1 = (double(r.hi[axis]) - lo) * scale;
      b0 = b0 < 0.0 ? 0.0 : (b0 > k - 1 ? k - 1 : b0);
      b1 = b1 < 0.0 ? 0.0 : (b1 > k - 1 ? k - 1 : b1);
      ++start[std::size_t(b0)];
      ++end[std::size_t(b1)];
    }
    // Plane i (1..k-1) lies between bins i-1 and i: left = starts in bins < i, right = ends in bins >= i.
    std::uint32_t n_left = 0, n_right = std::uint32_t(leaf.refs.size());
    for (int i = 1; i < k; ++i) {
      n_left += start[std::size_t(i - 1)];
      n_right -= end[std::size_t(i - 1)];
      float plane = 0.f;
      if (!interior_plane(leaf.box.lo[axis], leaf.box.hi[axis], double(i) / k, &plane)) continue;
      AABB l = leaf.box, r = leaf.box;
      l.hi[axis] = plane;
      r.lo[axis] = plane;
      const double cost =
          parent_area > 0.0
              ? opt.traversal_cost + opt.intersection_cost * (area_of(l) * n_left + area_of(r) * n_right) / parent_area
              : opt.traversal_cost + opt.intersection_cost * 0.5 * (n_left + n_right);
      if (!best.found || cost < best.cost) {
        best.found = true;
        best.axis = axis;
        best.plane = plane;
        best.cost = cost;
      }
    }
  }
  return best;
}

// Spatial median of the longest axis with positive extent (forced split).
SplitChoice median_split(const BuildLeaf& leaf) {
  SplitChoice s;
  const Vec3 e = leaf.box.extent();
  int order[3] = {0, 1, 2};
  std::stable_sort(order, order + 3, [&](int a, int b) { return e[a] > e[b]; });
  for (int axis : order) {
    float plane = 0.f;
    if (interior_plane(leaf.box.lo[axis], leaf.box.hi[axis], 0.5, &plane)) {
      s.found = true;
      s.axis = axis;
      s.plane = plane;
      return s;
    }
  }
  return s;
}

// Tightens a straddling triangle's reference bounds to the part of the triangle inside `box`
// (Sutherland-Hodgman in double against the box grown by a few float ulps, bounds rounded outward,
// then intersected with the box and the previous bounds). Returns false when the triangle does not
// reach the box at all; a triangle touching the box keeps a reference (conservative).
bool clip_triangle_to_box(const Triangle& t, const AABB& box, Ref* r) {
  double poly[2][12][3];
  int n = 3;
  const Vec3 v[3] = {t.v0, t.v1, t.v2};
  for (int i = 0; i < 3; ++i)
    for (int a = 0; a < 3; ++a) poly[0][i][a] = v[i][a];
  int cur = 0;
  for (int a = 0; a < 3 && n > 0; ++a) {
    const double lo = box.lo[a], hi = box.hi[a];
    const double margin = 4.0 * FLT_EPSILON * std::max({std::fabs(lo), std::fabs(hi), hi - lo});
    for (int side = 0; side < 2 && n > 0; ++side) {
      const double plane = side == 0 ? lo - margin : hi + margin;
      const double sign = side == 0 ? 1.0 : -1.0;  // inside: sign * (x - plane) >= 0
      const int nxt = 1 - cur;
      int m = 0;
      for (int i = 0; i < n; ++i) {
        const double* p = poly[cur][i];
        const double* q = poly[cur][(i + 1) % n];
        const double dp = sign * (p[a] - plane), dq = sign * (q[a] - plane);
        if (dp >= 0) {
          for (int k = 0; k < 3; ++k) poly[nxt][m][k] = p[k];
          ++m;
        }
        if ((dp >= 0) != (dq >= 0)) {
          const double f = dp / (dp - dq);
          for (int k = 0; k < 3; ++k) poly[nxt][m][k] = p[k] + (q[k] - p[k]) * f;
          poly[nxt][m][a] = plane;
          ++m;
        }
      }
      n = m;
      cur = nxt;
    }
  }
  if (n == 0) return false;
  for (int a = 0; a < 3; ++a) {
    double lo = poly[cur][0][a], hi = lo;
    for (int i = 1; i < n; ++i) {
      lo = std::min(lo, poly[cur][i][a]);
      hi = std::max(hi, poly[cur][i][a]);
    }
    float flo = float(lo), fhi = float(hi);
    if (double(flo) > lo) flo = std::nextafter(flo, -FLT_MAX);
    if (double(fhi) < hi) fhi = std::nextafter(fhi, FLT_MAX);
    flo = std::max({flo, box.lo[a], r->lo[a]});
    fhi = std::min({fhi, box.hi[a], r->hi[a]});
    if (flo > fhi) return false;
    r->lo[a] = flo;
    r->hi[a] = fhi;
  }
  return true;
}

struct QueueItem {
  int tier;  // 1: refinable (SAH), 0: only a forced split
  double key;
  std::uint64_t seq;
  std::uint32_t index;
  bool operator<(const QueueItem& o) const {  // max-heap: higher tier, higher key, then lower seq
    if (tier != o.tier) return tier < o.tier;
    if (key != o.key) return key < o.key;
    return seq > o.seq;
  }
};

bool triangle_degenerate(const Triangle& t) {
  const double ax = double(t.v1.x) - t.v0.x, ay = double(t.v1.y) - t.v0.y, az = double(t.v1.z) - t.v0.z;
  const double bx = double(t.v2.x) - t.v0.x, by = double(t.v2.y) - t.v0.y, bz = double(t.v2.z) - t.v0.z;
  const double cx = ay * bz - az * by, cy = az * bx - ax * bz, cz = ax * by - ay * bx;
  return cx * cx + cy * cy + cz * cz == 0.0;
}

// Optimal contiguous assignment: the smallest bottleneck B such that the leaves split into at most
// `slaves` runs each of weight <= B; then runs are cut further (only lowering loads) until every slave
// has at least one leaf.
void assign_slaves(std::vector<KdLeaf>& leaves, std::uint32_t slaves) {
  const std::size_t n = leaves.size();
  std::uint64_t lo = 0, hi = 0;
  for (const auto& l : leaves) {
    lo = std::max<std::uint64_t>(lo, l.primitive_count);
    hi += l.primitive_count;
  }
  auto runs_needed = [&](std::uint64_t cap) {
    std::uint32_t runs = 1;
    std::uint64_t acc = 0;
    for (const auto& l : leaves) {
      if (acc + l.primitive_count > cap) {
        ++runs;
        acc = 0;
      }
      acc += l.primitive_count;
    }
    return runs;
  };
  while (lo < hi) {
    const std::uint64_t mid = lo + (hi - lo) / 2;
    if (runs_needed(mid) <= slaves) hi = mid;
    else lo = mid + 1;
  }
  const std::uint64_t cap = lo;
  std::uint32_t slave = 0;
  std::uint64_t acc = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) {
      const std::size_t leaves_left = n - i;                  // including leaf i
      const std::uint32_t slaves_after = slaves - slave - 1;  // slaves not yet given a leaf
      const bool must_advance = leaves_left == slaves_after;  // one leaf left per remaining slave
      const bool want_advance = slaves_after > 0 && acc + leaves[i].primitive_count > cap;
      if (must_advance || want_advance) {
        ++slave;
        acc = 0;
      }
    }
    leaves[i].slave = slave;
    acc += leaves[i].primitive_count;
  }
}

}  // namespace

std::string BuildReport::summary() const {
  std::ostringstream s;
  s << "k-d partition: " << valid_primitives << " of " << input_primitives << " primitives used";
  if (!dropped_non_finite.empty()) s << ", " << dropped_non_finite.size() << " dropped (NaN/Inf coordinates)";
  if (!dropped_degenerate.empty()) s << ", " << dropped_degenerate.size() << " dropped (zero area or radius)";
  s << "; " << total_references << " references (" << straddling_references << " straddling), " << bad_refines
    << " bad refines, " << forced_splits << " forced splits, depth " << max_depth << " (SAH bound " << depth_bound
    << ")";
  return s.str();
}

std::vector<std::uint32_t> Partition::primitives_of_leaf(std::uint32_t leaf) const {
  const KdLeaf& l = leaves.at(leaf);
  return std::vector<std::uint32_t>(leaf_primitives.begin() + l.first_primitive,
                                    leaf_primitives.begin() + l.first_primitive + l.primitive_count);
}

std::vector<std::uint32_t> Partition::leaves_of_slave(std::uint32_t slave) const {
  std::vector<std::uint32_t> out;
  for (std::uint32_t i = 0; i < leaves.size(); ++i)
    if (leaves[i].slave == slave) out.push_back(i);
  return out;
}

std::vector<std::uint32_t> Partition::primitives_of_slave(std::uint32_t slave) const {
  std::vector<std::uint32_t> out;
  for (std::uint32_t leaf : leaves_of_slave(slave)) {
    const KdLeaf& l = leaves[leaf];
    out.insert(out.end(), leaf_primitives.begin() + l.first_primitive,
               leaf_primitives.begin() + l.first_primitive + l.primitive_count);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

namespace {

// `triangles` (may be null) are the first `triangle_count` primitives: their straddling references
// are clipped exactly (clip_triangle_to_box) instead of box against box.
Partition build_impl(const std::vector<AABB>& bounds, const std::vector<bool>& degenerate, const Triangle* triangles,
                     std::size_t triangle_count, const PartitionOptions& opt) {
  if (opt.leaf_count < 1 || opt.leaf_count > (1u << 24))
    throw std::invalid_argument("build_partition: leaf_count must be in [1, 16777216]");
  if (opt.slave_count > opt.leaf_count)
    throw std::invalid_argument("build_partition: slave_count must be in [0, leaf_count] (0 = one per leaf)");
  if (opt.bins < 4 || opt.bins > 256) throw std::invalid_argument("build_partition: bins must be in [4, 256]");
  if (!degenerate.empty() && degenerate.size() != bounds.size())
    throw std::invalid_argument("build_partition: degenerate flags must match the bounds");

  Partition part;
  BuildReport& rep = part.report;
  rep.input_primitives = bounds.size();

  // 1. Filter first: NaN would make every comparison below meaningless (and sorting UB).
  BuildLeaf root;
  root.refs.reserve(bounds.size());
  for (std::uint32_t i = 0; i < bounds.size(); ++i) {
    const AABB& b = bounds[i];
    if (!all_finite(b.lo) || !all_finite(b.hi)) {
      rep.dropped_non_finite.push_back(i);
      continue;
    }
    if ((!degenerate.empty() && degenerate[i]) || b.empty()) {
      rep.dropped_degenerate.push_back(i);
      continue;
    }
    Ref r;
    for (int a = 0; a < 3; ++a) {
      r.lo[a] = b.lo[a];
      r.hi[a] = b.hi[a];
    }
    r.id = i;
    root.refs.push_back(r);
    root.box.expand(b);
  }
  rep.valid_primitives = root.refs.size();
  part.bounds = root.box;
  const double n_valid = double(std::max<std::size_t>(rep.valid_primitives, 1));
  rep.depth_bound = std::size_t(std::lround(8.0 + 1.3 * std::log2(n_valid)));
  const std::uint32_t depth_bound = std::uint32_t(std::min<std::size_t>(rep.depth_bound, kKdMaxDepth));

  part.nodes.emplace_back();  // root, a leaf for now
  std::vector<BuildLeaf> pending;
  pending.push_back(std::move(root));
  std::priority_queue<QueueItem> queue;
  std::uint64_t seq = 0;
  auto enqueue = [&](std::uint32_t index) {
    const BuildLeaf& l = pending[index];
    QueueItem q;
    q.index = index;
    q.seq = l.seq;
    const bool refinable =
        l.depth < depth_bound && l.bad_refines < std::uint32_t(opt.max_bad_refines) && l.refs.size() >= 2;
    q.tier = refinable ? 1 : 0;
    // Forced splits only make up the leaf count: prefer big leaves with few references, since each
    // reference of the split leaf is duplicated when no plane separates them.
    q.key = refinable ? area_of(l.box) * double(l.refs.size()) : area_of(l.box) / (1.0 + double(l.refs.size()));
    if (l.depth >= std::uint32_t(kKdMaxDepth)) {  // never split past the traversal stack bound
      q.tier = -1;
      q.key = -1.0;
    }
    queue.push(q);
  };
  enqueue(0);

  std::vector<std::uint32_t> start(std::size_t(opt.bins)), end(std::size_t(opt.bins));
  std::uint32_t leaf_total = 1;
  while (leaf_total < opt.leaf_count && !queue.empty()) {
    const QueueItem q = queue.top();
    queue.pop();
    if (q.key < 0.0) {  // everything left is at the hard depth bound
      queue.push(q);
      break;
    }
    BuildLeaf& leaf = pending[q.index];
    SplitChoice split;
    bool bad = false;
    if (q.tier == 1) {
      split = best_sah_split(leaf, opt, start, end);
      if (split.found) {
        const double leaf_cost = opt.intersection_cost * double(leaf.refs.size());
        bad = split.cost >= leaf_cost;
      }
    }
    if (!split.found) {
      split = median_split(leaf);
      if (!split.found) {  // a box with no extent left on any axis: cannot be split
        QueueItem dead = q;
        dead.key = -1.0;
        dead.tier = -1;
        queue.push(dead);
        continue;
      }
      ++rep.forced_splits;
    }
    if (bad) ++rep.bad_refines;

    BuildLeaf left, right;
    left.box = leaf.box;
    right.box = leaf.box;
    left.box.hi[split.axis] = split.plane;
    right.box.lo[split.axis] = split.plane;
    left.depth = right.depth = leaf.depth + 1;
    left.bad_refines = right.bad_refines = leaf.bad_refines + (bad ? 1u : 0u);
    left.seq = ++seq;
    right.seq = ++seq;
    const int ax = split.axis;
    const float p = split.plane;
    std::size_t nl = 0, nr = 0;
    for (const Ref& r : leaf.refs) {
      const bool flat_in_plane = r.lo[ax] == p && r.hi[ax] == p;
      nl += (r.lo[ax] < p || flat_in_plane) ? 1 : 0;
      nr += (r.hi[ax] > p || flat_in_plane) ? 1 : 0;
    }
    left.refs.reserve(nl);
    right.refs.reserve(nr);
    for (const Ref& r : leaf.refs) {
      const bool flat_in_plane = r.lo[ax] == p && r.hi[ax] == p;
      const bool to_left = r.lo[ax] < p || flat_in_plane, to_right = r.hi[ax] > p || flat_in_plane;
      const bool clip = to_left && to_right && !flat_in_plane && r.id < triangle_count;
      if (to_left) {
        Ref c = r;
        if (c.hi[ax] > p) c.hi[ax] = p;
        if (!clip || clip_triangle_to_box(triangles[r.id], left.box, &c)) left.refs.push_back(c);
      }
      if (to_right) {
        Ref c = r;
        if (c.lo[ax] < p) c.lo[ax] = p;
        if (!clip || clip_triangle_to_box(triangles[r.id], right.box, &c)) right.refs.push_back(c);
      }
    }
    std::vector<Ref>().swap(leaf.refs);

    // Turn the leaf's node into an interior node with two new leaf nodes.
    const std::uint32_t node = leaf.node;
    const std::uint32_t child = std::uint32_t(part.nodes.size());
    part.nodes.emplace_back();
    part.nodes.emplace_back();
    part.nodes[node].split = p;
    part.nodes[node].meta = (child << 2) | std::uint32_t(ax);
    left.node = child;
    right.node = child + 1;
    // `leaf` is reused for the left child; the right child is appended.
    const std::uint32_t right_index = std::uint32_t(pending.size());
    pending[q.index] = std::move(left);
    pending.push_back(std::move(right));
    enqueue(q.index);
    enqueue(right_index);
    ++leaf_total;
  }

  if (leaf_total < opt.leaf_count) {
    std::ostringstream m;
    m << "build_partition: cannot make " << opt.leaf_count << " leaves, only " << leaf_total
      << " (no valid primitive, or every leaf reached depth " << kKdMaxDepth << "); " << rep.valid_primitives
      << " valid primitives of " << rep.input_primitives;
    throw std::runtime_error(m.str());
  }

  // 2. Flatten: leaves numbered depth first (lower side first).
  std::vector<std::uint32_t> node_to_pending(part.nodes.size(), kNoLeaf);
  for (std::uint32_t i = 0; i < pending.size(); ++i) node_to_pending[pending[i].node] = i;
  std::vector<std::uint32_t> stack{0u};
  std::vector<char> referenced(bounds.size(), 0);
  std::size_t distinct = 0;
  while (!stack.empty()) {
    const std::uint32_t node = stack.back();
    stack.pop_back();
    KdNode& n = part.nodes[node];
    if (!n.is_leaf()) {
      stack.push_back(n.payload() + 1);  // upper side popped after the lower side
      stack.push_back(n.payload());
      continue;
    }
    BuildLeaf& b = pending[node_to_pending[node]];
    KdLeaf leaf;
    leaf.box = b.box;
    leaf.depth = b.depth;
    leaf.first_primitive = std::uint32_t(part.leaf_primitives.size());
    leaf.primitive_count = std::uint32_t(b.refs.size());
    const std::size_t first = part.leaf_primitives.size();
    for (const Ref& r : b.refs) {
      part.leaf_primitives.push_back(r.id);
      if (!referenced[r.id]) {
        referenced[r.id] = 1;
        ++distinct;
      }
    }
    std::sort(part.leaf_primitives.begin() + std::ptrdiff_t(first), part.leaf_primitives.end());
    rep.max_depth = std::max<std::size_t>(rep.max_depth, b.depth);
    rep.max_leaf_references = std::max<std::size_t>(rep.max_leaf_references, b.refs.size());
    std::vector<Ref>().swap(b.refs);
    n.meta = (std::uint32_t(part.leaves.size()) << 2) | 3u;
    part.leaves.push_back(leaf);
  }
  rep.total_references = part.leaf_primitives.size();
  rep.straddling_references = rep.total_references - distinct;
  part.slave_count = opt.slave_count == 0 ? std::uint32_t(part.leaves.size()) : opt.slave_count;
  if (part.slave_count > part.leaves.size()) part.slave_count = std::uint32_t(part.leaves.size());
  assign_slaves(part.leaves, part.slave_count);
  return part;
}

}  // namespace

Partition build_partition_from_bounds(const std::vector<AABB>& bounds, const std::vector<bool>& degenerate,
                                      const PartitionOptions& options) {
  return build_impl(bounds, degenerate, nullptr, 0, options);
}

Partition build_partition(const Scene& scene, const PartitionOptions& options) {
  std::vector<AABB> bounds;
  std::vector<bool> degenerate;
  bounds.reserve(scene.primitive_count());
  degenerate.reserve(scene.primitive_count());
  for (const Triangle& t : scene.triangles) {
    // bounds_of uses fminf/fmaxf, which skip a NaN coordinate: test the vertices themselves.
    const bool finite = all_finite(t.v0) && all_finite(t.v1) && all_finite(t.v2);
    AABB b = bounds_of(t);
    if (!finite) b.lo = b.hi = Vec3{NAN, NAN, NAN};
    bounds.push_back(b);
    degenerate.push_back(finite && triangle_degenerate(t));
  }
  for (const Sphere& s : scene.spheres) {
    AABB b = bounds_of(s);
    if (!is_finite(s.radius) || !all_finite(s.center)) {
      b.lo = b.hi = Vec3{NAN, NAN, NAN};
      degenerate.push_back(false);
    } else {
      degenerate.push_back(!(s.radius > 0.f));
    }
    bounds.push_back(b);
  }
  if (!options.exact_triangle_clipping) return build_impl(bounds, degenerate, nullptr, 0, options);
  return build_impl(bounds, degenerate, scene.triangles.data(), scene.triangles.size(), options);
}

SlaveScene extract_slave_scene(const Scene& full, const Partition& partition, std::uint32_t slave) {
  if (slave >= partition.slave_count) throw std::invalid_argument("extract_slave_scene: slave out of range");
  SlaveScene out;
  out.scene.materials = full.materials;
  out.scene.lights = full.lights;
  out.scene.camera = full.camera;
  out.scene.source = full.source;
  // Ascending ids put every triangle before every sphere, as the Scene id convention wants.
  out.global_id = partition.primitives_of_slave(slave);
  const std::size_t nt = full.triangles.size();
  for (std::uint32_t id : out.global_id) {
    if (id < nt) out.scene.triangles.push_back(full.triangles[id]);
    else out.scene.spheres.push_back(full.spheres.at(id - nt));
  }
  return out;
}

Partition build_partition(const Scene& scene, std::uint32_t leaf_count) {
  PartitionOptions o;
  o.leaf_count = leaf_count;
  return build_partition(scene, o);
}

}  // namespace gisim
