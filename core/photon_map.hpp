#pragma once
// Photon map: a balanced k-d tree over stored hits with exact k-nearest-neighbour search and the
// density estimate of irradiance.
//
// Tree: median split on the axis of largest extent of each range (std::nth_element), ranges of at most
// kPhotonMapLeafSize hits are leaves; positions kept as flat x/y/z arrays in tree order.
// Search: exact. The result is the k hits with the smallest squared distance, computed in float as
// dx*dx + dy*dy + dz*dz (the same expression as brute_force_knn), sorted ascending by
// (distance², index in tree order) — ties included exactly. A far child is skipped only when
// (q[axis] - split)² > the current k-th distance², which in float still bounds every point beyond the
// plane from below (rounding is monotonic), so no neighbour is ever missed (Jensen's published
// heap bound misses the last 3–4; "equals brute force" tests catch that).
// Front-face filter: given a query normal n, only hits with dot(incoming, n) < 0 count (they arrived
// on the side n points to): thin walls do not leak light through.
// Estimate: E = (sum of the powers of the k−1 nearest) / (π r_k²), r_k the k-th distance: unbiased on a
// locally uniform density ((k−1)/(π r_k²) form; k/(π r_k²) over-estimates by k/(k−1)). Relative
// standard deviation 1/sqrt(k−2).
// Coincident photons: when the k-th distance is 0 (k or more hits on one spot, e.g. a quantised
// direction), the search grows to the first neighbour at a positive distance r and uses the hits
// inside it: E = (sum of the powers of those closer than r) / (π r²); the estimate says so
// (coincident = true) instead of returning 0. When every matching hit sits on the query point there
// is no distance to divide by: the power falls on a point and the irradiance there is unbounded,
// returned as +infinity per channel that gathered power (0 where none), coincident = true, radius 0.
// Fixed radius: E = (sum of the powers of the hits within r) / (π r²).
// k < 3 is refused (std::invalid_argument): the (k−1)/(π r_k²) estimate's variance is infinite there.
// Counts knn_queries and knn_nodes_visited.
#include "photon.hpp"
#include "work_counters.hpp"

#include <cstdint>
#include <vector>

namespace gisim {

constexpr std::uint32_t kPhotonMapLeafSize = 8;

struct Neighbour {
  float dist2 = 0.f;
  std::uint32_t index = 0;  // into PhotonMap::hits()
};

struct IrradianceEstimate {
  Vec3 irradiance;          // W/m² per channel (scene units: W per unit² of the scene's length)
  Vec3 power_sum;           // watts gathered; irradiance = power_sum / (π radius²)
  float radius = 0.f;       // r_k (or the fixed radius)
  std::uint32_t found = 0;  // neighbours used (k unless fewer matched; more when coincident)
  bool coincident = false;  // r_k was 0: grown to the next distinct distance
};

// Smallest k the k-NN estimate accepts (k - 2 > 0: finite variance).
constexpr std::uint32_t kMinDensityNeighbours = 3;

class PhotonMap {
 public:
  PhotonMap() = default;
  // Throws std::invalid_argument for a hit with a non-finite position.
  explicit PhotonMap(std::vector<Hit> hits);

  std::size_t size() const { return hits_.size(); }
  const std::vector<Hit>& hits() const { return hits_; }  // in tree order

  // The k nearest hits to q (fewer if the map holds fewer matching hits), ascending by (dist2, index).
  // front_normal: null for no filter, else only hits with dot(incoming, *front_normal) < 0.
  void knn(Vec3 q, std::uint32_t k, const Vec3* front_normal, std::vector<Neighbour>& out,
           WorkCounters& counters) const;

  // Irradiance at q on a surface with normal n (front-face filtered), from the k nearest.
  // With fewer than 2 matching hits the estimate is zero. Throws std::invalid_argument for k < 3.
  IrradianceEstimate irradiance(Vec3 q, Vec3 n, std::uint32_t k, std::vector<Neighbour>& scratch,
                                WorkCounters& counters) const;

  // Every matching hit within `radius` of q, ascending by (dist2, index).
  void within(Vec3 q, float radius, const Vec3* front_normal, std::vector<Neighbour>& out,
              WorkCounters& counters) const;
  // Irradiance from the hits within a fixed radius (> 0, else std::invalid_argument).
  IrradianceEstimate irradiance_within(Vec3 q, Vec3 n, float radius, std::vector<Neighbour>& scratch,
                                       WorkCounters& counters) const;

 private:
  struct Node {
    float split = 0.f;
    std::uint32_t axis = 0;            // 0..2 interior, 3 leaf
    std::uint32_t begin = 0, end = 0;  // hit range
    std::uint32_t left = 0, right = 0;
  };
  struct BuildPoint {
    float p[3];
    std::uint32_t index;  // into the input hits
  };
  // One tree walk: up to k nearest within max_dist2 (k = 0: all within max_dist2).
  void search(Vec3 q, std::uint32_t k, float max_dist2, const Vec3* front_normal, std::vector<Neighbour>& out,
              WorkCounters& counters) const;
  IrradianceEstimate estimate(const std::vector<Neighbour>& used, float r2) const;
  std::uint32_t build(std::uint32_t begin, std::uint32_t end, std::vector<BuildPoint>& pts);
  std::vector<Hit> hits_;
  std::vector<float> x_, y_, z_;
  std::vector<Node> nodes_;
};

// Reference search over a plain list, same distance expression, filter and order.
std::vector<Neighbour> brute_force_knn(const std::vector<Hit>& hits, Vec3 q, std::uint32_t k, const Vec3* front_normal);

inline float distance2(Vec3 q, float x, float y, float z) {
  const float dx = q.x - x, dy = q.y - y, dz = q.z - z;
  return dx * dx + dy * dy + dz * dz;
}

}  // namespace gisim
