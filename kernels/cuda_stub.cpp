// Built instead of cuda_backend.cu when CUDA is absent (no nvcc, or GISIM_WITH_CUDA=OFF): the CUDA
// entry points exist so callers link either way; probe() says CUDA was not built and every operation
// throws BackendUnavailable (select_backend never picks Cuda here).
#include "backends.hpp"

namespace gisim::kernels::cuda {

namespace {
[[noreturn]] void unavailable(const char* what) {
  throw BackendUnavailable(std::string(what) +
                           ": gisim was built without CUDA (no nvcc found, or GISIM_WITH_CUDA=OFF)");
}
}  // namespace

CudaProbe probe() {
  CudaProbe p;
  p.problem = "gisim was not built with CUDA (no nvcc found at configure time, or GISIM_WITH_CUDA=OFF)";
  return p;
}

LinkFigures measure_link(std::size_t, int) { unavailable("measure_cuda_link"); }

void emit_photons(const LightTable&, std::uint32_t, std::uint32_t, std::uint32_t, std::uint32_t, PhotonStreams&,
                  WorkCounters&, KernelTiming*) {
  unavailable("emit_photons");
}
void bin_photons(const KdTreeView&, PhotonStreams&, bool, BinOutput&, WorkCounters&, KernelTiming*) {
  unavailable("bin_photons");
}
void bounce_photons(const AABB&, const Lbvh&, const SceneView&, const BounceParams&, std::uint32_t, PhotonStreams&,
                    BounceOutput&, WorkCounters&, KernelTiming*) {
  unavailable("bounce_photons");
}
Lbvh build_lbvh(const GeometryView&, const std::vector<std::uint32_t>&, WorkCounters&, KernelTiming*) {
  unavailable("build_lbvh");
}

}  // namespace gisim::kernels::cuda
