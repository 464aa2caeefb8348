#include "photon_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace gisim {

namespace {
bool neighbour_less(const Neighbour& a, const Neighbour& b) {
  return a.dist2 < b.dist2 || (a.dist2 == b.dist2 && a.index < b.index);
}
constexpr float kPiF = 3.14159265358979323846f;
}  // namespace

PhotonMap::PhotonMap(std::vector<Hit> hits) {
  for (std::size_t i = 0; i < hits.size(); ++i)
    if (!all_finite(hits[i].position))
      throw std::invalid_argument("photon map: hit " + std::to_string(i) + " has a non-finite position");
  if (hits.size() >= 0xffffffffu) throw std::invalid_argument("photon map: too many hits");
  // Built on contiguous (position, index) records: nth_element then moves the data it compares
  // instead of chasing indices (1M hits: cache misses dominated the build).
  std::vector<BuildPoint> pts(hits.size());
  for (std::size_t i = 0; i < hits.size(); ++i)
    pts[i] = BuildPoint{{hits[i].position.x, hits[i].position.y, hits[i].position.z}, static_cast<std::uint32_t>(i)};
  nodes_.reserve(2 * (hits.size() / kPhotonMapLeafSize + 1));
  if (!hits.empty()) build(0, static_cast<std::uint32_t>(hits.size()), pts);
  hits_.resize(hits.size());
  x_.resize(hits.size());
  y_.resize(hits.size());
  z_.resize(hits.size());
  for (std::size_t i = 0; i < hits.size(); ++i) {
    hits_[i] = hits[pts[i].index];
    x_[i] = pts[i].p[0];
    y_[i] = pts[i].p[1];
    z_[i] = pts[i].p[2];
  }
}

std::uint32_t PhotonMap::build(std::uint32_t begin, std::uint32_t end, std::vector<BuildPoint>& pts) {
  const std::uint32_t idx = static_cast<std::uint32_t>(nodes_.size());
  nodes_.push_back(Node{});
  Node n;
  n.begin = begin;
  n.end = end;
  if (end - begin <= kPhotonMapLeafSize) {
    n.axis = 3;
    nodes_[idx] = n;
    return idx;
  }
  float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (std::uint32_t i = begin; i < end; ++i)
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], pts[i].p[a]);
      hi[a] = std::max(hi[a], pts[i].p[a]);
    }
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if (hi[a] - lo[a] > hi[axis] - lo[axis]) axis = a;
  const std::uint32_t mid = begin + (end - begin) / 2;
  std::nth_element(pts.begin() + begin, pts.begin() + mid, pts.begin() + end,
                   [axis](const BuildPoint& a, const BuildPoint& b) {
                     return a.p[axis] < b.p[axis] || (a.p[axis] == b.p[axis] && a.index < b.index);
                   });
  n.axis = static_cast<std::uint32_t>(axis);
  n.split = pts[mid].p[axis];  // left range <= split <= right range
  n.left = build(begin, mid, pts);
  n.right = build(mid, end, pts);
  nodes_[idx] = n;
  return idx;
}

void PhotonMap::knn(Vec3 q, std::uint32_t k, const Vec3* front_normal, std::vector<Neighbour>& out,
                    WorkCounters& counters) const {
  out.clear();
  counters.knn_queries += 1;
  if (k == 0) return;
  search(q, k, INFINITY, front_normal, out, counters);
}

void PhotonMap::within(Vec3 q, float radius, const Vec3* front_normal, std::vector<Neighbour>& out,
                       WorkCounters& counters) const {
  out.clear();
  counters.knn_queries += 1;
  search(q, 0, radius * radius, front_normal, out, counters);
}

void PhotonMap::search(Vec3 q, std::uint32_t k, float max_dist2, const Vec3* front_normal, std::vector<Neighbour>& out,
                       WorkCounters& counters) const {
  if (nodes_.empty()) return;
  // k > 0: max-heap on (dist2, index), out.front() is the current k-th; k = 0: plain list
  float worst = max_dist2;
  std::uint64_t visited = 0;
  std::uint32_t stack[128];
  float stack_d2[128];
  int sp = 0;
  stack[sp] = 0;
  stack_d2[sp++] = 0.f;
  while (sp > 0) {
    --sp;
    const std::uint32_t ni = stack[sp];
    if (stack_d2[sp] > worst) continue;
    ++visited;
    const Node& n = nodes_[ni];
    if (n.axis == 3) {
      for (std::uint32_t i = n.begin; i < n.end; ++i) {
        const float d2 = distance2(q, x_[i], y_[i], z_[i]);
        if (d2 > worst) continue;
        if (front_normal && !(dot(hits_[i].incoming, *front_normal) < 0.f)) continue;
        const Neighbour cand{d2, i};
        if (k == 0) {
          out.push_back(cand);
        } else if (out.size() < k) {
          out.push_back(cand);
          std::push_heap(out.begin(), out.end(), neighbour_less);
          if (out.size() == k) worst = out.front().dist2;
        } else if (neighbour_less(cand, out.front())) {
          std::pop_heap(out.begin(), out.end(), neighbour_less);
          out.back() = cand;
          std::push_heap(out.begin(), out.end(), neighbour_less);
          worst = out.front().dist2;
        }
      }
      continue;
    }
    const float diff = q[static_cast<int>(n.axis)] - n.split;
    const float d2 = diff * diff;
    const std::uint32_t near_child = diff < 0.f ? n.left : n.right;
    const std::uint32_t far_child = diff < 0.f ? n.right : n.left;
    // far first on the stack so near is processed next; far keeps its plane bound for a later skip
    stack[sp] = far_child;
    stack_d2[sp++] = d2;
    stack[sp] = near_child;
    stack_d2[sp++] = 0.f;
  }
  counters.knn_nodes_visited += visited;
  std::sort(out.begin(), out.end(), neighbour_less);
}

IrradianceEstimate PhotonMap::estimate(const std::vector<Neighbour>& used, float r2) const {
  IrradianceEstimate e;
  e.found = static_cast<std::uint32_t>(used.size());
  e.radius = std::sqrt(r2);
  double s[3] = {0, 0, 0};
  for (const Neighbour& nb : used) {
    const Vec3 p = hits_[nb.index].power;
    s[0] += p.x;
    s[1] += p.y;
    s[2] += p.z;
  }
  e.power_sum = Vec3{static_cast<float>(s[0]), static_cast<float>(s[1]), static_cast<float>(s[2])};
  if (!(r2 > 0.f)) return e;
  const double inv = 1.0 / (static_cast<double>(kPiF) * r2);
  e.irradiance = Vec3{static_cast<float>(s[0] * inv), static_cast<float>(s[1] * inv), static_cast<float>(s[2] * inv)};
  return e;
}

IrradianceEstimate PhotonMap::irradiance(Vec3 q, Vec3 n, std::uint32_t k, std::vector<Neighbour>& scratch,
                                         WorkCounters& counters) const {
  if (k < kMinDensityNeighbours)
    throw std::invalid_argument("photon map: k = " + std::to_string(k) +
                                " neighbours; the k-NN estimate needs k >= 3 (its variance is infinite below)");
  knn(q, k, &n, scratch, counters);
  if (scratch.size() < 2) {
    IrradianceEstimate e;
    e.found = static_cast<std::uint32_t>(scratch.size());
    return e;
  }
  std::size_t last = scratch.size() - 1;  // the k-th: its distance is r_k, its power is not counted
  bool coincident = false;
  if (!(scratch[last].dist2 > 0.f)) {
    // r_k = 0: grow until a neighbour lies at a positive distance (or the map runs out)
    coincident = true;
    for (std::uint32_t grown = 2 * k;; grown *= 2) {
      knn(q, grown, &n, scratch, counters);
      const auto first_apart =
          std::find_if(scratch.begin(), scratch.end(), [](const Neighbour& nb) { return nb.dist2 > 0.f; });
      if (first_apart != scratch.end()) {
        last = static_cast<std::size_t>(first_apart - scratch.begin());
        break;
      }
      if (scratch.size() < grown) {  // all matching hits sit on q: power on a point, unbounded irradiance
        IrradianceEstimate e = estimate(scratch, 0.f);
        const auto unbounded = [](float power) { return power > 0.f ? std::numeric_limits<float>::infinity() : 0.f; };
        e.irradiance = Vec3{unbounded(e.power_sum.x), unbounded(e.power_sum.y), unbounded(e.power_sum.z)};
        e.coincident = true;
        return e;
      }
    }
  }
  const float r2 = scratch[last].dist2;
  scratch.resize(last);
  IrradianceEstimate e = estimate(scratch, r2);
  e.found = static_cast<std::uint32_t>(last + 1);
  e.coincident = coincident;
  return e;
}

IrradianceEstimate PhotonMap::irradiance_within(Vec3 q, Vec3 n, float radius, std::vector<Neighbour>& scratch,
                                                WorkCounters& counters) const {
  if (!(radius > 0.f) || !std::isfinite(radius))
    throw std::invalid_argument("photon map: gather radius " + std::to_string(radius) +
                                " is not a positive finite length");
  within(q, radius, &n, scratch, counters);
  return estimate(scratch, radius * radius);
}

std::vector<Neighbour> brute_force_knn(const std::vector<Hit>& hits, Vec3 q, std::uint32_t k,
                                       const Vec3* front_normal) {
  std::vector<Neighbour> all;
  for (std::size_t i = 0; i < hits.size(); ++i) {
    if (front_normal && !(dot(hits[i].incoming, *front_normal) < 0.f)) continue;
    all.push_back(Neighbour{distance2(q, hits[i].position.x, hits[i].position.y, hits[i].position.z),
                            static_cast<std::uint32_t>(i)});
  }
  std::sort(all.begin(), all.end(), neighbour_less);
  if (all.size() > k) all.resize(k);
  return all;
}

}  // namespace gisim
