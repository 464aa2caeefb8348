#include "dispatch.hpp"

#include "backends.hpp"

#include <algorithm>

namespace gisim::kernels {

DeviceChoice parse_device(const std::string& text) {
  if (text == "auto") return DeviceChoice::Auto;
  if (text == "cuda") return DeviceChoice::Cuda;
  if (text == "cpu") return DeviceChoice::Cpu;
  throw std::invalid_argument("device: \"" + text + "\" is not one of \"cuda\", \"cpu\", \"auto\"");
}

const char* device_choice_name(DeviceChoice c) {
  switch (c) {
    case DeviceChoice::Auto:
      return "auto";
    case DeviceChoice::Cuda:
      return "cuda";
    case DeviceChoice::Cpu:
      return "cpu";
  }
  return "?";
}

const char* backend_name(Backend b) { return b == Backend::Cuda ? "cuda" : "cpu-twin"; }

CudaProbe probe_cuda() { return cuda::probe(); }

LinkFigures measure_cuda_link(std::size_t bytes, int repeats) {
  const CudaProbe p = cuda::probe();
  if (!p.usable()) throw BackendUnavailable("measure_cuda_link: CUDA is not usable: " + p.problem);
  return cuda::measure_link(bytes, repeats);
}

Backend select_backend(DeviceChoice choice, std::string* note) {
  if (note) note->clear();
  if (choice == DeviceChoice::Cpu) return Backend::CpuTwin;
  const CudaProbe p = cuda::probe();
  if (p.usable()) return Backend::Cuda;
  if (choice == DeviceChoice::Cuda)
    throw BackendUnavailable("device \"cuda\" requested but CUDA is not usable: " + p.problem);
  if (note) *note = "device \"auto\": using the CPU twin (" + p.problem + ")";
  return Backend::CpuTwin;
}

void emit_photons(Backend b, const LightTable& lights, std::uint32_t seed, std::uint32_t frame, std::uint32_t first_id,
                  std::uint32_t count, PhotonStreams& out, WorkCounters& counters, KernelTiming* timing) {
  if (b == Backend::Cuda) cuda::emit_photons(lights, seed, frame, first_id, count, out, counters, timing);
  else twin::emit_photons(lights, seed, frame, first_id, count, out, counters, timing);
}

void bin_photons(Backend b, const KdTreeView& tree, PhotonStreams& photons, bool skip_empty, BinOutput& out,
                 WorkCounters& counters, KernelTiming* timing) {
  if (b == Backend::Cuda) cuda::bin_photons(tree, photons, skip_empty, out, counters, timing);
  else twin::bin_photons(tree, photons, skip_empty, out, counters, timing);
}

void bounce_photons(Backend b, const AABB& leaf_box, const Lbvh& bvh, const SceneView& scene,
                    const BounceParams& params, std::uint32_t hit_slots, PhotonStreams& photons, BounceOutput& out,
                    WorkCounters& counters, KernelTiming* timing) {
  if (b == Backend::Cuda) cuda::bounce_photons(leaf_box, bvh, scene, params, hit_slots, photons, out, counters, timing);
  else twin::bounce_photons(leaf_box, bvh, scene, params, hit_slots, photons, out, counters, timing);
}

Lbvh build_lbvh(Backend b, const GeometryView& geometry, const std::vector<std::uint32_t>& prim_ids,
                WorkCounters& counters, KernelTiming* timing) {
  return b == Backend::Cuda ? cuda::build_lbvh(geometry, prim_ids, counters, timing)
                            : twin::build_lbvh(geometry, prim_ids, counters, timing);
}

LbvhInput lbvh_input(const GeometryView& g, const std::vector<std::uint32_t>& prim_ids,
                     std::vector<std::uint32_t>& storage, WorkCounters& counters) {
  counters.bvh_primitives_built += prim_ids.size();
  if (prim_ids.empty()) return LbvhInput{};
  if (prim_ids.size() > 0x7fffffffu) throw std::invalid_argument("build_lbvh: too many primitives");
  const std::uint32_t count = static_cast<std::uint32_t>(prim_ids.size());
  const std::uint32_t total = g.triangle_count + g.sphere_count;
  for (std::uint32_t id : prim_ids)
    if (id >= total) throw std::invalid_argument("build_lbvh: primitive id " + std::to_string(id) + " out of range");
  if (std::is_sorted(prim_ids.begin(), prim_ids.end())) return LbvhInput{prim_ids.data(), count};
  storage = prim_ids;
  std::sort(storage.begin(), storage.end());
  return LbvhInput{storage.data(), count};
}

void lbvh_throw_non_finite(std::uint32_t prim) {
  throw std::invalid_argument("build_lbvh: primitive " + std::to_string(prim) + " has non-finite bounds");
}

Vec3 lbvh_inverse_extent(const AABB& centres) {
  const Vec3 ext = centres.extent();
  return Vec3{ext.x > 0.f ? 1.f / ext.x : 0.f, ext.y > 0.f ? 1.f / ext.y : 0.f, ext.z > 0.f ? 1.f / ext.z : 0.f};
}

}  // namespace gisim::kernels
