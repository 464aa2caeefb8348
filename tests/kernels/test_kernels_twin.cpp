// CPU twins against core's reference functions, and the run-time device choice. Runs everywhere.
#include "../core/test_scenes.hpp"
#include "kernel_test_support.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

using namespace gisim;
using namespace gisim::kernels;
using namespace gisim::kernels::testing;

TEST_CASE("device: parse_device accepts cuda, cpu, auto and names the choices otherwise") {
  CHECK(parse_device("cuda") == DeviceChoice::Cuda);
  CHECK(parse_device("cpu") == DeviceChoice::Cpu);
  CHECK(parse_device("auto") == DeviceChoice::Auto);
  CHECK_THROWS_WITH(parse_device("gpu"), Catch::Contains("\"gpu\"") && Catch::Contains("\"cuda\", \"cpu\", \"auto\""));
  CHECK_THROWS_AS(parse_device("CUDA"), std::invalid_argument);
  CHECK_THROWS_AS(parse_device(""), std::invalid_argument);
}

TEST_CASE("device: cpu is always the twin, and without a usable GPU auto says why once and cuda fails clearly") {
  std::string note = "stale";
  CHECK(select_backend(DeviceChoice::Cpu, &note) == Backend::CpuTwin);
  CHECK(note.empty());
  const CudaProbe p = probe_cuda();
#ifndef GISIM_HAVE_CUDA
  CHECK_FALSE(p.compiled);
  CHECK_THAT(p.problem, Catch::Contains("not built with CUDA"));
#endif
  if (p.usable()) {
    CHECK(select_backend(DeviceChoice::Auto, &note) == Backend::Cuda);
    CHECK(note.empty());
    CHECK(select_backend(DeviceChoice::Cuda, nullptr) == Backend::Cuda);
  } else {
    CHECK_FALSE(p.problem.empty());
    CHECK(select_backend(DeviceChoice::Auto, &note) == Backend::CpuTwin);
    CHECK_THAT(note, Catch::Contains("CPU twin") && Catch::Contains(p.problem));
    CHECK(select_backend(DeviceChoice::Auto, nullptr) == Backend::CpuTwin);
    CHECK_THROWS_AS(select_backend(DeviceChoice::Cuda, &note), BackendUnavailable);
    CHECK_THROWS_WITH(select_backend(DeviceChoice::Cuda, &note),
                      Catch::Contains("\"cuda\"") && Catch::Contains(p.problem));
    // The stubbed / unusable CUDA entry points refuse instead of crashing.
    CHECK_THROWS_AS(measure_cuda_link(1024, 1), BackendUnavailable);
  }
}

TEST_CASE("twin emission: the SoA streams hold emit_photon's photons bit for bit") {
  const Scene s = cornell_scene();
  const LightTable lt = build_light_table(s.lights, 5000);
  PhotonStreams out;
  WorkCounters c;
  KernelTiming t;
  emit_photons(Backend::CpuTwin, lt, 7, 3, 1000, 4000, out, c, &t);
  REQUIRE(out.size() == 4000);
  CHECK(c.photons_emitted == 4000);
  CHECK(t.kernel_s >= 0.0);
  for (std::uint32_t i = 0; i < 4000; ++i) REQUIRE(same_photon(out.get(i), emit_photon(lt.view(), 7, 3, 1000 + i)));
  // Round trip through the streams keeps every field.
  std::vector<Photon> back = out.to_photons();
  PhotonStreams again = PhotonStreams::from(back);
  CHECK(again.floats == out.floats);
  CHECK(again.id == out.id);
  CHECK_THROWS_AS(emit_photons(Backend::CpuTwin, lt, 7, 3, 4000, 1001, out, c), std::invalid_argument);
}

TEST_CASE("twin binning: same leaves, entry distances and node counts as calling first_leaf / next_leaf") {
  const Scene s = cornell_scene();
  const Partition part = build_partition(s, 16);
  const KdTreeView tree = part.view();
  const LightTable lt = build_light_table(s.lights, 20000);
  std::vector<Photon> ph;
  WorkCounters ec;
  emit_photons(lt, 11, 0, 0, 20000, ph, ec);
  // Every third photon handed back by a slave: t_min = exit of the leaf it was in.
  WorkCounters ref;
  std::vector<LeafEntry> expect(ph.size());
  for (std::size_t i = 0; i < ph.size(); ++i) {
    const Ray ray{ph[i].origin, ph[i].direction};
    if (i % 3 == 2) {
      const LeafEntry e0 = first_leaf(tree, ray, nullptr);
      if (e0.leaf != kNoLeaf) ph[i].t_min = leaf_exit(tree, e0.leaf, ray, e0.t_enter);
    }
    expect[i] = ph[i].t_min > 0.f ? next_leaf(tree, ray, ph[i].t_min, &ref) : first_leaf(tree, ray, 0.f, FLT_MAX, &ref);
  }
  PhotonStreams st = PhotonStreams::from(ph);
  BinOutput out;
  WorkCounters c;
  bin_photons(Backend::CpuTwin, tree, st, false, out, c);
  std::size_t escaped = 0, handed = 0;
  for (std::size_t i = 0; i < ph.size(); ++i) {
    REQUIRE(out.leaf[i] == expect[i].leaf);
    REQUIRE(float_bits(out.t_enter[i]) == float_bits(expect[i].t_enter));
    escaped += out.leaf[i] == kNoLeaf;
    handed += ph[i].t_min > 0.f;
  }
  CHECK(c.kd_nodes_visited == ref.kd_nodes_visited);
  CHECK(handed > 1000);
  CHECK(escaped < ph.size());
  // skip_empty passes over empty leaves exactly as first_leaf does.
  WorkCounters c2, ref2;
  bin_photons(Backend::CpuTwin, tree, st, true, out, c2);
  for (std::size_t i = 0; i < ph.size(); i += 7) {
    const Ray ray{ph[i].origin, ph[i].direction};
    const LeafEntry e = ph[i].t_min > 0.f ? next_leaf(tree, ray, ph[i].t_min, &ref2, true)
                                          : first_leaf(tree, ray, 0.f, FLT_MAX, &ref2, true);
    REQUIRE(out.leaf[i] == e.leaf);
  }
}

namespace {
// Plain loop over bounce_photon (the reference the twin must equal).
void reference_bounce(std::vector<Photon>& ph, const LeafView& leaf, const SceneView& sv, const BounceParams& bp,
                      std::uint32_t slots, std::vector<std::uint8_t>& outcome, std::vector<Hit>& hits,
                      WorkCounters& c) {
  std::vector<Hit> buf(slots + 1);
  outcome.resize(ph.size());
  hits.clear();
  for (std::size_t i = 0; i < ph.size(); ++i) {
    const BounceResult r = bounce_photon(ph[i], leaf, sv, bp, buf.data(), slots, c);
    outcome[i] = static_cast<std::uint8_t>(r.outcome);
    hits.insert(hits.end(), buf.begin(), buf.begin() + r.hits_written);
  }
}
}  // namespace

TEST_CASE("twin bounce: same photons, outcomes, hits and counters as a plain loop over bounce_photon") {
  const Scene s = cornell_scene();
  const auto materials = flatten_materials(s.materials);
  const SceneView sv{geometry_view(s), materials.data(), static_cast<std::uint32_t>(materials.size())};
  const LightTable lt = build_light_table(s.lights, 20000);
  std::vector<Photon> emitted;
  WorkCounters ec;
  emit_photons(lt, 5, 2, 0, 20000, emitted, ec);
  const std::uint32_t slots_choice[] = {8u, 2u};  // 2 < max_bounces: some photons stop with HitBufferFull
  for (std::uint32_t slots : slots_choice) {
    SECTION("whole scene, " + std::to_string(slots) + " hit slots") {
      WorkCounters bc;
      const WholeScene w = build_whole_scene(s, bc);
      const BounceParams bp{5, 2, 8};
      std::vector<Photon> ref = emitted;
      std::vector<std::uint8_t> ref_out;
      std::vector<Hit> ref_hits;
      WorkCounters rc;
      reference_bounce(ref, w.leaf_view(), sv, bp, slots, ref_out, ref_hits, rc);
      PhotonStreams st = PhotonStreams::from(emitted);
      BounceOutput out;
      WorkCounters c;
      bounce_photons(Backend::CpuTwin, w.box, w.bvh, sv, bp, slots, st, out, c);
      REQUIRE(out.hits.size() == ref_hits.size());
      for (std::size_t i = 0; i < ref.size(); ++i) {
        REQUIRE(same_photon(st.get(std::uint32_t(i)), ref[i]));
        REQUIRE(out.outcome[i] == ref_out[i]);
      }
      for (std::size_t i = 0; i < ref_hits.size(); ++i) REQUIRE(same_hit(out.hits[i], ref_hits[i]));
      CHECK(same_counters(c, rc));
      const bool full =
          std::count(out.outcome.begin(), out.outcome.end(), std::uint8_t(BounceOutcome::HitBufferFull)) > 0;
      CHECK(full == (slots < 8));
    }
  }
  SECTION("one leaf of a 8-leaf partition, photons binned into it") {
    const Partition part = build_partition(s, 8);
    PhotonStreams all = PhotonStreams::from(emitted);
    BinOutput bins;
    WorkCounters kc;
    bin_photons(Backend::CpuTwin, part.view(), all, false, bins, kc);
    std::uint32_t busiest = 0;
    std::vector<std::uint32_t> per(part.leaves.size(), 0);
    for (std::uint32_t l : bins.leaf)
      if (l != kNoLeaf && ++per[l] > per[busiest]) busiest = l;
    std::vector<Photon> mine;
    for (std::size_t i = 0; i < emitted.size(); ++i)
      if (bins.leaf[i] == busiest) mine.push_back(emitted[i]);
    REQUIRE(mine.size() > 100);
    WorkCounters bc;
    const Lbvh bvh = gisim::build_lbvh(geometry_view(s), part.primitives_of_leaf(busiest), bc);
    const AABB box = part.leaves[busiest].box;
    const BounceParams bp{5, 2, 8};
    std::vector<Photon> ref = mine;
    std::vector<std::uint8_t> ref_out;
    std::vector<Hit> ref_hits;
    WorkCounters rc;
    reference_bounce(ref, LeafView{box, bvh.view()}, sv, bp, 8, ref_out, ref_hits, rc);
    PhotonStreams st = PhotonStreams::from(mine);
    BounceOutput out;
    WorkCounters c;
    bounce_photons(Backend::CpuTwin, box, bvh, sv, bp, 8, st, out, c);
    REQUIRE(out.hits.size() == ref_hits.size());
    for (std::size_t i = 0; i < ref.size(); ++i) {
      REQUIRE(same_photon(st.get(std::uint32_t(i)), ref[i]));
      REQUIRE(out.outcome[i] == ref_out[i]);
    }
    for (std::size_t i = 0; i < ref_hits.size(); ++i) REQUIRE(same_hit(out.hits[i], ref_hits[i]));
    CHECK(same_counters(c, rc));
    CHECK(std::count(out.outcome.begin(), out.outcome.end(), std::uint8_t(BounceOutcome::LeftLeaf)) > 0);
  }
}

namespace {
void check_lbvh_twin(const GeometryView& g, const std::vector<std::uint32_t>& ids, std::size_t rays) {
  WorkCounters hc, tc;
  const Lbvh host = gisim::build_lbvh(g, ids, hc);
  const Lbvh twin = build_lbvh(Backend::CpuTwin, g, ids, tc);
  CHECK(tc.bvh_primitives_built == hc.bvh_primitives_built);
  REQUIRE(lbvh_differences(host, twin) == 0);
  if (host.nodes.empty()) return;
  AABB box = host.bounds;
  const Vec3 pad = box.extent() * 0.05f + Vec3{1e-3f, 1e-3f, 1e-3f};
  box.lo = box.lo - pad;
  box.hi = box.hi + pad;
  WorkCounters a, b;
  std::size_t hits = 0;
  for (const Ray& r : random_rays(box, rays, 17)) {
    const ClosestHit x = bvh_closest_hit(host.view(), g, r, 0.f, FLT_MAX, a);
    const ClosestHit y = bvh_closest_hit(twin.view(), g, r, 0.f, FLT_MAX, b);
    REQUIRE(x.prim == y.prim);
    REQUIRE(float_bits(x.t) == float_bits(y.t));
    hits += x.prim != kNoPrimitive;
  }
  CHECK(same_counters(a, b));
  CHECK(hits > 0);
}
}  // namespace

TEST_CASE("twin LBVH: the level-parallel build gives core's build_lbvh tree node for node and the same hits") {
  SECTION("Cornell box with spheres, all primitives") {
    const Scene s = cornell_scene();
    std::vector<std::uint32_t> ids(s.primitive_count());
    for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = std::uint32_t(i);
    check_lbvh_twin(geometry_view(s), ids, 20000);
  }
  SECTION("tessellated sphere, an unsorted subset (a slave's leaf)") {
    Scene s;
    gisim::testing::add_material(s, MaterialKind::Diffuse, {0.5f, 0.5f, 0.5f});
    gisim::testing::add_tessellated_sphere(s, {1, 2, 3}, 2.f, 120, 240, 0);
    s.spheres.push_back(Sphere{{1, 2, 3}, 0.5f, 0});
    std::vector<std::uint32_t> ids;
    for (std::uint32_t i = 0; i < s.primitive_count(); ++i)
      if (i % 3 != 1) ids.push_back(i);
    std::reverse(ids.begin(), ids.end());
    std::swap(ids[5], ids[700]);
    check_lbvh_twin(geometry_view(s), ids, 20000);
  }
  SECTION("many coincident primitives (equal Morton codes), one primitive, none") {
    Scene s;
    for (int i = 0; i < 300; ++i) s.triangles.push_back(Triangle{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 0});
    for (int i = 0; i < 37; ++i) s.spheres.push_back(Sphere{{5.f + i, 0, 0}, 0.25f, 0});
    std::vector<std::uint32_t> ids(s.primitive_count());
    for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = std::uint32_t(i);
    check_lbvh_twin(geometry_view(s), ids, 5000);
    check_lbvh_twin(geometry_view(s), {301}, 1000);
    check_lbvh_twin(geometry_view(s), {}, 10);
  }
}

TEST_CASE("twin LBVH: a range whose end codes differ only in bit 0 with equal codes inside splits alike") {
  // Five coincident spheres (code 0), one whose z quantises to 1 (code 1, so the end codes of their
  // range differ only in bit 0), and a far one that stretches the bounds. The split search then meets
  // codes equal to the first one: clz(0), which must count 32 leading zeros.
  Scene s;
  for (int i = 0; i < 5; ++i) s.spheres.push_back(Sphere{{0, 0, 0}, 5.f, 0});
  s.spheres.push_back(Sphere{{0, 0, 100.f * 1.5f / 1024.f}, 5.f, 0});
  s.spheres.push_back(Sphere{{100, 0, 100}, 5.f, 0});
  std::vector<std::uint32_t> ids(s.primitive_count());
  for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = std::uint32_t(i);
  // Binary tree, depth first: root, [0..5] split 5 | 1 at the differing bit (all five equal codes
  // left), [0..4] (equal codes: middle split 2 | 3), leaves [0..1], [2..4], [5], then the far leaf [6].
  // Collapsed (core's rule: open the interior child of largest area in place, its right child into
  // the next free slot, until no interior child is left or kBvhWidth slots are used):
  // root {[0..5], [6]} -> {[0..4], [6], [5]} -> {[0..1], [6], [5], [2..4]}.
  check_lbvh_twin(geometry_view(s), ids, 2000);
  WorkCounters c;
  const Lbvh t = build_lbvh(Backend::CpuTwin, geometry_view(s), ids, c);
  REQUIRE(t.nodes.size() == 1);
  CHECK(t.nodes[0].child[0].count == 2);
  CHECK(t.nodes[0].child[1].count == 1);
  CHECK(t.nodes[0].child[2].count == 1);
  CHECK(t.nodes[0].child[3].count == 3);
  CHECK(t.nodes[0].child[3].index == 2);  // the split [0..1] | [2..4] of the equal codes
}

TEST_CASE("twin LBVH: bad input fails like core's build_lbvh") {
  Scene s;
  s.triangles.push_back(Triangle{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 0});
  s.triangles.push_back(Triangle{{0, 0, 0}, {NAN, 0, 0}, {0, 1, 0}, 0});
  s.spheres.push_back(Sphere{{0, 0, 0}, INFINITY, 0});
  const GeometryView g = geometry_view(s);
  WorkCounters c;
  CHECK_THROWS_WITH(build_lbvh(Backend::CpuTwin, g, {0, 3}, c), Catch::Contains("primitive id 3 out of range"));
  CHECK_THROWS_WITH(build_lbvh(Backend::CpuTwin, g, {0, 1}, c), Catch::Contains("primitive 1 has non-finite bounds"));
  CHECK_THROWS_WITH(build_lbvh(Backend::CpuTwin, g, {2, 0}, c), Catch::Contains("primitive 2 has non-finite bounds"));
  CHECK_THROWS_WITH(gisim::build_lbvh(g, {2, 0}, c), Catch::Contains("primitive 2 has non-finite bounds"));
}
