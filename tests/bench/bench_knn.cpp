// k-NN queries per second (k = 50) on a 1M-photon map, beside nanoflann; bytes per photon and per hit
// in both wire formats. Wall seconds, medians. Usage: bench_knn [hits] [queries] [repeats]
#include "../core/test_scenes.hpp"
#include "bench_common.hpp"
#include "bounce.hpp"
#include "emission.hpp"
#include "photon_map.hpp"
#include "wire_format.hpp"

#include <cstdio>
#include <cstdlib>

#ifdef GISIM_HAVE_NANOFLANN
#include <nanoflann.hpp>
#endif

using namespace gisim;
using namespace gisim::testing;
using namespace gisim::bench;

namespace {
struct Cloud {
  const std::vector<Hit>* hits;
  std::size_t kdtree_get_point_count() const { return hits->size(); }
  float kdtree_get_pt(std::size_t i, std::size_t d) const { return (*hits)[i].position[static_cast<int>(d)]; }
  template <class B>
  bool kdtree_get_bbox(B&) const {
    return false;
  }
};
}  // namespace

int main(int argc, char** argv) {
  const std::size_t target = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 1000000;
  const std::size_t nq = argc > 2 ? std::strtoul(argv[2], nullptr, 10) : 100000;
  const int repeats = argc > 3 ? std::atoi(argv[3]) : 5;
  const std::uint32_t k = 50;
  // hits from the Cornell box
  const Scene s = cornell_with_spheres();
  WorkCounters wc;
  const WholeScene w = build_whole_scene(s, wc);
  const SceneView sv = w.scene_view(s);
  const LightTable lt = build_light_table(s.lights, static_cast<std::uint32_t>(target));
  std::vector<Hit> hits;
  std::vector<Hit> buf(9);
  for (std::uint32_t i = 0; hits.size() < target; ++i) {
    Photon p = emit_photon(lt.view(), 1, 0, i % lt.photon_count());
    p.id = i;
    const BounceResult r = bounce_whole_scene(p, w.leaf_view(), sv, BounceParams{1, 0, 8}, buf.data(), 9, wc);
    for (std::uint32_t j = 0; j < r.hits_written && hits.size() < target; ++j) hits.push_back(buf[j]);
  }
  std::printf("== photon map: %zu hits (Cornell box), %zu queries at hit positions, k = %u, 1 thread ==\n", hits.size(),
              nq, k);
  PhotonMap map;
  const double build = median_seconds(repeats, [&] { map = PhotonMap(hits); });
  std::printf("gisim k-d build: %.4f s wall (median of %d)\n", build, repeats);
  std::vector<Vec3> queries(nq), normals(nq);
  for (std::size_t i = 0; i < nq; ++i) {
    queries[i] = hits[(i * 7919) % hits.size()].position;
    normals[i] = hits[(i * 7919) % hits.size()].normal;  // the surface's facing normal, as a render would use
  }
  std::vector<Neighbour> out;
  double checksum = 0;
  WorkCounters kc;
  const double ours = median_seconds(repeats, [&] {
    kc = WorkCounters{};
    for (const Vec3& q : queries) {
      map.knn(q, k, nullptr, out, kc);
      checksum += out.back().dist2;
    }
  });
  std::printf("gisim k-NN: %.4f s wall = %.0f queries/s (%.2f us/query), %.1f nodes/query\n", ours, nq / ours,
              ours / nq * 1e6, double(kc.knn_nodes_visited) / nq);
  const double filt = median_seconds(repeats, [&] {
    for (std::size_t i = 0; i < nq; ++i) map.knn(queries[i], k, &normals[i], out, kc);
  });
  std::printf("gisim k-NN with front-face filter: %.4f s wall = %.0f queries/s\n", filt, nq / filt);
#ifdef GISIM_HAVE_NANOFLANN
  Cloud cloud{&hits};
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Cloud>, Cloud, 3, std::uint32_t>;
  double nbuild = 0;
  {
    nbuild = median_seconds(repeats, [&] {
      Tree t(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
      t.buildIndex();
    });
  }
  Tree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  tree.buildIndex();
  std::vector<std::uint32_t> idx(k);  // nanoflann 1.4 index type for the default IndexType
  std::vector<float> d2(k);
  std::size_t same_kth = 0;
  const double nf = median_seconds(repeats, [&] {
    same_kth = 0;
    for (const Vec3& q : queries) {
      const float qp[3] = {q.x, q.y, q.z};
      tree.knnSearch(qp, k, idx.data(), d2.data());
      checksum += d2[k - 1];
    }
  });
  for (std::size_t i = 0; i < std::min<std::size_t>(nq, 2000); ++i) {
    const float qp[3] = {queries[i].x, queries[i].y, queries[i].z};
    tree.knnSearch(qp, k, idx.data(), d2.data());
    map.knn(queries[i], k, nullptr, out, kc);
    same_kth += out.back().dist2 == d2[k - 1];
  }
  std::printf("nanoflann 1.4.2 build (leaf 10): %.4f s wall\n", nbuild);
  std::printf("nanoflann k-NN: %.4f s wall = %.0f queries/s (%.2f us/query); same k-th distance on %zu of 2000\n", nf,
              nq / nf, nf / nq * 1e6, same_kth);
  std::printf("ratio gisim / nanoflann (queries/s): %.2f\n", nf / ours);
#else
  std::printf(
      "nanoflann not found at configure time: no comparison (tools/install_deps.sh --bench, then tools/build.sh)\n");
#endif
  std::printf(
      "wire formats: float photon %zu B, float hit %zu B, compact photon %zu B (incl. 4-byte id), compact hit %zu B\n",
      photon_bytes(WireFormat::Float), hit_bytes(WireFormat::Float), photon_bytes(WireFormat::Compact),
      hit_bytes(WireFormat::Compact));
  std::vector<std::uint8_t> wire;
  WorkCounters pc;
  pack_hits(hits.data(), hits.size(), WireFormat::Compact, wire, pc);
  std::printf("packed %zu hits compact: %llu bytes counted (%.1f B/hit)\n", hits.size(),
              static_cast<unsigned long long>(pc.bytes_packed), double(pc.bytes_packed) / hits.size());
  std::printf("(checksum %g)\n", checksum);
  return 0;
}
