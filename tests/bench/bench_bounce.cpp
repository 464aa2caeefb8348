// Photon bounces per second on one core (whole-scene bounce: LBVH traversal + materials + RNG), one
// photon at a time and interleaved as the CPU twin runs them, beside Embree 3 tracing the very same
// rays single-threaded; LBVH build time. Closest hits one ray at a time (bvh_closest_hit) and
// interleaved (bvh_closest_hits), with their ratios to Embree against the goal (>= 1.0x) and the
// share of rays on which Embree finds the same primitive. Wall seconds, medians of repeated runs;
// exits 1 if the interleaved forms' answers or counts differ from the one-at-a-time forms'.
// Usage: bench_bounce [photons] [repeats] [all|cornell|sphere]
// Embree is compared through both its single-ray call and its ray-stream call; GISIM_EMBREE_CONFIG
// (e.g. "threads=1,verbose=3") replaces Embree's device configuration, verbose=3 printing its BVH's
// statistics (node counts, surface-area cost) beside gisim's own.
#include "../core/test_scenes.hpp"
#include "bench_common.hpp"
#include "bounce.hpp"
#include "bounce_interleaved.hpp"
#include "bvh_interleaved.hpp"
#include "bvh_traversal.hpp"
#include "emission.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>

#ifdef GISIM_HAVE_EMBREE
#include <embree3/rtcore.h>
#endif

using namespace gisim;
using namespace gisim::testing;
using namespace gisim::bench;

namespace {

struct RecordedRay {
  Ray ray;
  float t_max;
  std::uint32_t prim;  // our answer
  float t;
};

Scene big_sphere_scene(int stacks, int slices) {
  Scene s;
  add_material(s, MaterialKind::Diffuse, {0.8f, 0.8f, 0.8f});
  add_tessellated_sphere(s, {0, 0, 0}, 1.f, stacks, slices, 0);
  Light L;
  L.position = {0.1f, -0.2f, 0.05f};
  L.power = {1, 1, 1};
  s.lights.push_back(L);
  return s;
}

#ifdef GISIM_HAVE_EMBREE
struct EmbreeScene {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  double build_s = 0;
  explicit EmbreeScene(const Scene& s) {
    device = rtcNewDevice(std::getenv("GISIM_EMBREE_CONFIG") ? std::getenv("GISIM_EMBREE_CONFIG") : "threads=1");
    const double t0 = wall_seconds();
    scene = rtcNewScene(device);
    if (!s.triangles.empty()) {
      RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
      float* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                             3 * sizeof(float), 3 * s.triangles.size()));
      unsigned* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                     3 * sizeof(unsigned), s.triangles.size()));
      for (std::size_t i = 0; i < s.triangles.size(); ++i) {
        const Triangle& t = s.triangles[i];
        const Vec3 vs[3] = {t.v0, t.v1, t.v2};
        for (int k = 0; k < 3; ++k) {
          v[9 * i + 3 * k + 0] = vs[k].x;
          v[9 * i + 3 * k + 1] = vs[k].y;
          v[9 * i + 3 * k + 2] = vs[k].z;
          idx[3 * i + k] = static_cast<unsigned>(3 * i + k);
        }
      }
      rtcCommitGeometry(g);
      rtcAttachGeometryByID(scene, g, 0);
      rtcReleaseGeometry(g);
    }
    if (!s.spheres.empty()) {
      RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
      float* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4,
                                                             4 * sizeof(float), s.spheres.size()));
      for (std::size_t i = 0; i < s.spheres.size(); ++i) {
        v[4 * i] = s.spheres[i].center.x;
        v[4 * i + 1] = s.spheres[i].center.y;
        v[4 * i + 2] = s.spheres[i].center.z;
        v[4 * i + 3] = s.spheres[i].radius;
      }
      rtcCommitGeometry(g);
      rtcAttachGeometryByID(scene, g, 1);
      rtcReleaseGeometry(g);
    }
    rtcCommitScene(scene);
    build_s = wall_seconds() - t0;
  }
  ~EmbreeScene() {
    rtcReleaseScene(scene);
    rtcReleaseDevice(device);
  }
};
#endif

// Surface-area cost of the tree in Embree's convention (its verbose build statistics): interior nodes
// sum area / root area, leaves sum area / root area per block of 4 primitives. Lower is a better tree.
void print_tree_cost(const Lbvh& bvh) {
  const double root = bvh.bounds.surface_area();
  double nodes = 0, leaves = 0;
  std::size_t leaf_count = 0;
  for (const BvhNode& n : bvh.nodes)
    for (int c = 0; c < kBvhWidth; ++c) {
      if (n.child[c].count == kBvhNoChild) continue;
      const double a = n.box(c).surface_area() / root;
      if (n.child[c].count == 0) nodes += a;
      else {
        leaves += a * ((n.child[c].count + 3) / 4);
        ++leaf_count;
      }
    }
  std::printf("LBVH surface-area cost (Embree's convention): interior %.3f + leaves %.3f = %.3f; %zu leaves\n",
              1.0 + nodes, leaves, 1.0 + nodes + leaves, leaf_count);
}

void run(const std::string& name, const Scene& s, std::uint32_t photons, int repeats) {
  std::printf("== %s: %zu triangles, %zu spheres, %u photons, bounce limit 8, 1 thread ==\n", name.c_str(),
              s.triangles.size(), s.spheres.size(), photons);
  WorkCounters wc;
  WholeScene w;
  const double build = median_seconds(repeats, [&] { w = build_whole_scene(s, wc); });
  std::printf("LBVH build: %.4f s wall (median of %d) = %.2f M primitives/s, %zu nodes\n", build, repeats,
              s.primitive_count() / build / 1e6, w.bvh.nodes.size());
  print_tree_cost(w.bvh);
  const SceneView sv = w.scene_view(s);
  const LightTable lt = build_light_table(s.lights, photons);
  const BounceParams bp{1, 0, 8};
  std::vector<Hit> buf(9);
  std::uint64_t flights = 0;
  WorkCounters bc;
  const double bounce = median_seconds(repeats, [&] {
    bc = WorkCounters{};
    for (std::uint32_t i = 0; i < photons; ++i) {
      Photon p = emit_photon(lt.view(), 1, 0, i);
      bounce_whole_scene(p, w.leaf_view(), sv, bp, buf.data(), 9, bc);
    }
    flights = bc.photons_bounced;
  });
  std::printf(
      "bounce (emit + trace + material + RNG): %.4f s wall, %llu flights = %.3f M bounces/s; "
      "%.1f nodes and %.1f primitives per flight\n",
      bounce, static_cast<unsigned long long>(flights), flights / bounce / 1e6, double(bc.bvh_nodes_visited) / flights,
      double(bc.primitives_tested) / flights);
  // The same photons through the interleaved bounce that the CPU twin runs (bounce_interleaved.hpp).
  WorkCounters ic;
  std::vector<Photon> batch(kBounceInterleavedBatch);
  std::vector<BounceResult> results(kBounceInterleavedBatch);
  std::vector<Hit> slots(std::size_t(kBounceInterleavedBatch) * 9);
  const double bounce_interleaved = median_seconds(repeats, [&] {
    ic = WorkCounters{};
    for (std::uint32_t first = 0; first < photons; first += kBounceInterleavedBatch) {
      const std::uint32_t count = std::min(photons - first, kBounceInterleavedBatch);
      for (std::uint32_t k = 0; k < count; ++k) batch[k] = emit_photon(lt.view(), 1, 0, first + k);
      bounce_photons_interleaved(batch.data(), count, w.leaf_view(), sv, bp, slots.data(), 9, results.data(), ic);
    }
  });
  const bool same_bounce_counts = ic.photons_bounced == bc.photons_bounced &&
                                  ic.bvh_nodes_visited == bc.bvh_nodes_visited &&
                                  ic.primitives_tested == bc.primitives_tested && ic.hits_stored == bc.hits_stored;
  std::printf("bounce, %d photons interleaved (the CPU twin's): %.4f s wall = %.3f M bounces/s (%.2fx); counts %s\n",
              kBvhInterleavedLanes, bounce_interleaved, flights / bounce_interleaved / 1e6, bounce / bounce_interleaved,
              same_bounce_counts ? "equal" : "DIFFER");
  if (!same_bounce_counts) std::exit(1);
  // Record the rays of one run (each flight's ray and the leaf-box limit), then trace them alone.
  std::vector<RecordedRay> rays;
  rays.reserve(flights);
  for (std::uint32_t i = 0; i < photons; ++i) {
    Photon p = emit_photon(lt.view(), 1, 0, i);
    for (std::uint32_t lim = 1; lim <= 8; ++lim) {  // one interaction per call to see each flight's ray
      const Photon before = p;
      const BounceResult r = bounce_whole_scene(p, w.leaf_view(), sv, BounceParams{1, 0, lim}, buf.data(), 9, wc);
      float t0, t1;
      if (intersect_box(w.box, Ray{before.origin, before.direction}, 0.f, FLT_MAX, &t0, &t1))
        rays.push_back(RecordedRay{Ray{before.origin, before.direction}, t1, 0, 0});
      if (r.outcome != BounceOutcome::CutAtLimit) break;
    }
  }
  const GeometryView g = geometry_view(s);
  const BvhView bv = w.bvh.view();
  WorkCounters single_counts, interleaved_counts;
  auto trace_ours = [&] {
    single_counts = WorkCounters{};
    for (RecordedRay& r : rays) {
      const ClosestHit h = bvh_closest_hit(bv, g, r.ray, 0.f, r.t_max, single_counts);
      r.prim = h.prim;
      r.t = h.t;
    }
  };
  std::vector<Ray> ray_array(rays.size());
  std::vector<float> t_max_array(rays.size());
  for (std::size_t i = 0; i < rays.size(); ++i) {
    ray_array[i] = rays[i].ray;
    t_max_array[i] = rays[i].t_max;
  }
  std::vector<ClosestHit> interleaved_hits(rays.size());
  auto trace_interleaved = [&] {
    interleaved_counts = WorkCounters{};
    bvh_closest_hits(bv, g, ray_array.data(), 0.f, t_max_array.data(), static_cast<std::uint32_t>(rays.size()),
                     interleaved_hits.data(), interleaved_counts);
  };
  // The interleaved call must be the single-ray call rearranged: same hits bit for bit, same counts.
  auto check_interleaved_equals_single = [&] {
    std::size_t differ = 0;
    for (std::size_t i = 0; i < rays.size(); ++i)
      differ += interleaved_hits[i].prim != rays[i].prim ||
                std::memcmp(&interleaved_hits[i].t, &rays[i].t, sizeof(float)) != 0;
    const bool same_counts = interleaved_counts.bvh_nodes_visited == single_counts.bvh_nodes_visited &&
                             interleaved_counts.primitives_tested == single_counts.primitives_tested;
    std::printf("interleaved vs single-ray gisim: %zu of %zu rays differ (t or primitive), counts %s\n", differ,
                rays.size(), same_counts ? "equal" : "DIFFER");
    return differ == 0 && same_counts;
  };
  [[maybe_unused]] auto med = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  auto rate = [&](double seconds) { return rays.size() / seconds / 1e6; };
#ifdef GISIM_HAVE_EMBREE
  EmbreeScene es(s);
  std::printf("Embree 3 build (1 thread): %.4f s wall = %.2f M primitives/s\n", es.build_s,
              s.primitive_count() / es.build_s / 1e6);
  std::vector<RTCRayHit> embree_rays(rays.size());
  for (std::size_t i = 0; i < rays.size(); ++i) {
    RTCRayHit& rh = embree_rays[i];
    const RecordedRay& r = rays[i];
    rh.ray.org_x = r.ray.origin.x;
    rh.ray.org_y = r.ray.origin.y;
    rh.ray.org_z = r.ray.origin.z;
    rh.ray.dir_x = r.ray.direction.x;
    rh.ray.dir_y = r.ray.direction.y;
    rh.ray.dir_z = r.ray.direction.z;
    rh.ray.tnear = 0.f;
    rh.ray.tfar = r.t_max;
    rh.ray.mask = 0xffffffffu;
    rh.ray.flags = 0;
    rh.ray.time = 0.f;
    rh.ray.id = static_cast<unsigned>(i);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  }
  std::vector<RTCRayHit> embree_work, embree_single_answers;
  auto trace_embree = [&] {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    for (RTCRayHit& rh : embree_work) rtcIntersect1(es.scene, &ctx, &rh);
  };
  auto trace_embree_stream = [&] {  // Embree's own many-rays call, incoherent rays
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    rtcIntersect1M(es.scene, &ctx, embree_work.data(), static_cast<unsigned>(embree_work.size()), sizeof(RTCRayHit));
  };
  auto embree_round = [&](const std::function<void()>& trace) {
    embree_work = embree_rays;  // fresh tfar and hit records, outside the timing
    return median_seconds(1, trace);
  };
  // Interleaved, so that load from other processes on this shared machine hits all alike; ratios are
  // taken per round and their medians reported.
  std::vector<double> t_ours, t_inter, t_emb, t_emb_m;
  std::vector<double> ratio, ratio_stream, ratio_inter, ratio_inter_stream;
  for (int i = 0; i < repeats; ++i) {
    t_ours.push_back(median_seconds(1, trace_ours));
    t_inter.push_back(median_seconds(1, trace_interleaved));
    t_emb.push_back(embree_round(trace_embree));
    embree_single_answers.swap(embree_work);
    t_emb_m.push_back(embree_round(trace_embree_stream));
    ratio.push_back(t_emb.back() / t_ours.back());
    ratio_stream.push_back(t_emb_m.back() / t_ours.back());
    ratio_inter.push_back(t_emb.back() / t_inter.back());
    ratio_inter_stream.push_back(t_emb_m.back() / t_inter.back());
  }
  const bool interleaved_equal = check_interleaved_equals_single();
  auto agreement = [&](const std::vector<RTCRayHit>& answers) {
    std::size_t agree = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
      const RTCRayHit& rh = answers[i];
      const std::uint32_t prim =
          rh.hit.geomID == RTC_INVALID_GEOMETRY_ID
              ? kNoPrimitive
              : (rh.hit.geomID == 0 ? rh.hit.primID : static_cast<std::uint32_t>(s.triangles.size()) + rh.hit.primID);
      agree += prim == rays[i].prim;
    }
    return 100.0 * agree / rays.size();
  };
  std::printf("gisim closest hit, single ray (bvh_closest_hit), same rays: %.4f s wall for %zu rays = %.3f M rays/s\n",
              med(t_ours), rays.size(), rate(med(t_ours)));
  std::printf("gisim closest hit, %d rays interleaved (bvh_closest_hits): %.4f s wall = %.3f M rays/s\n",
              kBvhInterleavedLanes, med(t_inter), rate(med(t_inter)));
  std::printf("Embree 3 rtcIntersect1, 1 thread: %.4f s wall = %.3f M rays/s\n", med(t_emb), rate(med(t_emb)));
  std::printf("Embree 3 rtcIntersect1M (ray stream), 1 thread: %.4f s wall = %.3f M rays/s\n", med(t_emb_m),
              rate(med(t_emb_m)));
  const double agree_single = agreement(embree_single_answers), agree_stream = agreement(embree_work);
  const double kAgreementGoal = 99.99;
  std::printf("same primitive as gisim: rtcIntersect1 %.4f %% of rays, rtcIntersect1M %.4f %% (goal >= %.2f %%: %s)\n",
              agree_single, agree_stream, kAgreementGoal,
              agree_single >= kAgreementGoal && agree_stream >= kAgreementGoal ? "met" : "NOT met");
  const double kRatioGoal = 1.0;
  auto range = [&](const char* ours, const char* theirs, const std::vector<double>& r) {
    std::printf(
        "ratio gisim %s / Embree %s (rays/s), median of %d interleaved rounds: %.2f (min %.2f, max %.2f); goal >= "
        "%.2f: %s\n",
        ours, theirs, repeats, med(r), *std::min_element(r.begin(), r.end()), *std::max_element(r.begin(), r.end()),
        kRatioGoal, med(r) >= kRatioGoal ? "met" : "NOT met");
  };
  range("single ray", "rtcIntersect1", ratio);
  range("single ray", "rtcIntersect1M", ratio_stream);
  range("interleaved", "rtcIntersect1", ratio_inter);
  range("interleaved", "rtcIntersect1M", ratio_inter_stream);
  if (!interleaved_equal) std::exit(1);
#else
  const double ours = median_seconds(repeats, trace_ours);
  const double inter = median_seconds(repeats, trace_interleaved);
  std::printf("gisim closest hit, single ray (bvh_closest_hit), same rays: %.4f s wall for %zu rays = %.3f M rays/s\n",
              ours, rays.size(), rate(ours));
  std::printf("gisim closest hit, %d rays interleaved (bvh_closest_hits): %.4f s wall = %.3f M rays/s\n",
              kBvhInterleavedLanes, inter, rate(inter));
  if (!check_interleaved_equals_single()) std::exit(1);
  std::printf(
      "Embree 3 not found at configure time: no comparison (tools/install_deps.sh --bench, then tools/build.sh)\n");
#endif
}

}  // namespace

int main(int argc, char** argv) {
  const std::uint32_t photons = argc > 1 ? static_cast<std::uint32_t>(std::atoi(argv[1])) : 200000;
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 5;
  const std::string which = argc > 3 ? argv[3] : "all";
  if (which != "all" && which != "cornell" && which != "sphere") {
    std::fprintf(stderr, "bench_bounce: scene must be all, cornell or sphere, not '%s'\n", which.c_str());
    return 2;
  }
  if (which != "sphere") run("Cornell box with spheres", cornell_with_spheres(), photons, repeats);
  if (which != "cornell") run("tessellated sphere, light inside", big_sphere_scene(501, 1000), photons, repeats);
  return 0;
}
