#pragma once
// Internal: the two back ends behind dispatch.hpp, with the same signatures. twin:: is always built
// (twins.cpp); cuda:: is cuda_backend.cu when built with CUDA, else cuda_stub.cpp (every call throws
// BackendUnavailable, probe() reports compiled = false), so callers link either way.
#include "dispatch.hpp"

namespace gisim::kernels {

#define GISIM_KERNEL_OPS                                                                                            \
  void emit_photons(const LightTable& lights, std::uint32_t seed, std::uint32_t frame, std::uint32_t first_id,      \
                    std::uint32_t count, PhotonStreams& out, WorkCounters& counters, KernelTiming* timing);         \
  void bin_photons(const KdTreeView& tree, PhotonStreams& photons, bool skip_empty, BinOutput& out,                 \
                   WorkCounters& counters, KernelTiming* timing);                                                   \
  void bounce_photons(const AABB& leaf_box, const Lbvh& bvh, const SceneView& scene, const BounceParams& params,    \
                      std::uint32_t hit_slots, PhotonStreams& photons, BounceOutput& out, WorkCounters& counters,   \
                      KernelTiming* timing);                                                                        \
  Lbvh build_lbvh(const GeometryView& geometry, const std::vector<std::uint32_t>& prim_ids, WorkCounters& counters, \
                  KernelTiming* timing);

namespace twin {
GISIM_KERNEL_OPS
}
namespace cuda {
CudaProbe probe();
LinkFigures measure_link(std::size_t bytes, int repeats);
GISIM_KERNEL_OPS
}  // namespace cuda

#undef GISIM_KERNEL_OPS

// Shared host-side checks and preparation, used by both back ends so they fail alike.
// An LBVH build's input: counted in bvh_primitives_built, checked (at most 2^31 - 1 ids, each in
// range, else std::invalid_argument), and its ids in ascending order: prim_ids itself when sorted,
// else a sorted copy in `storage`. count == 0: nothing to build.
struct LbvhInput {
  const std::uint32_t* ids = nullptr;
  std::uint32_t count = 0;
};
LbvhInput lbvh_input(const GeometryView& g, const std::vector<std::uint32_t>& prim_ids,
                     std::vector<std::uint32_t>& storage, WorkCounters& counters);
[[noreturn]] void lbvh_throw_non_finite(std::uint32_t prim);
// Reciprocal extents of the centres' bounds, 0 on a flat axis (core's rule).
Vec3 lbvh_inverse_extent(const AABB& centres);

}  // namespace gisim::kernels
