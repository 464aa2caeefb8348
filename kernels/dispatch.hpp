#pragma once
// The kernels module's public API: choose a back end at run time, then run emission, master binning,
// LBVH build and leaf bounce on it. Backend::Cuda runs the CUDA kernels (cuda_backend.cu);
// Backend::CpuTwin runs the same GISIM_HD bodies (kernel_bodies.hpp) in a loop on the calling thread.
// Both take and return host memory; the CUDA path copies inputs to the device and results back and
// reports the split in KernelTiming. Errors (bad input, CUDA failures) throw std::runtime_error or
// std::invalid_argument; the bodies themselves never throw.
#include "bounce.hpp"
#include "emission.hpp"
#include "kd_walk.hpp"
#include "lbvh.hpp"
#include "photon_soa.hpp"

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace gisim::kernels {

// ---------------------------------------------------------------- device selection
// A device choice, "cuda" | "cpu" | "auto": `gisim kernels-info DEVICE`, the benchmarks' --device.
// (No scenario key: the frame-cycle simulation charges device models, platforms/devices/.)
enum class DeviceChoice { Auto, Cuda, Cpu };
enum class Backend { CpuTwin, Cuda };

// Throws std::invalid_argument naming the allowed values.
DeviceChoice parse_device(const std::string& text);
const char* device_choice_name(DeviceChoice c);
const char* backend_name(Backend b);

// What the CUDA runtime reports, probed once per call (no caching: no function statics).
struct CudaProbe {
  bool compiled = false;   // built with CUDA (GISIM_HAVE_CUDA)
  bool driver_ok = false;  // cudaGetDeviceCount succeeded
  int device_count = 0;
  std::string device_name;  // of device 0 when present
  int sm_major = 0, sm_minor = 0;
  std::string problem;  // why CUDA is not usable ("" when usable)
  bool usable() const { return compiled && driver_ok && device_count > 0; }
};
CudaProbe probe_cuda();

// Thrown by select_backend(Cuda) when CUDA cannot be used; what() names what is missing.
class BackendUnavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Cpu: always the twin. Cuda: the kernels, or BackendUnavailable ("not built with CUDA", "no CUDA
// driver", "no CUDA device"). Auto: the kernels when usable, else the twin, with *note (if given) set
// to one line saying so and why, for the caller to print once; *note is cleared otherwise.
Backend select_backend(DeviceChoice choice, std::string* note);

// ---------------------------------------------------------------- operations
// Wall seconds of one call's parts: CUDA events on the GPU; steady_clock around the loop on the twin
// (kernel_s only). Bytes counted are those copied over PCIe.
struct KernelTiming {
  double h2d_s = 0, kernel_s = 0, d2h_s = 0;
  std::uint64_t h2d_bytes = 0, d2h_bytes = 0;
  std::uint32_t launches = 0;
};

// Photons first_id .. first_id + count - 1 of the frame into `out` (resized to count). Counts
// photons_emitted.
void emit_photons(Backend b, const LightTable& lights, std::uint32_t seed, std::uint32_t frame, std::uint32_t first_id,
                  std::uint32_t count, PhotonStreams& out, WorkCounters& counters, KernelTiming* timing = nullptr);

// Master binning: per photon the first leaf (kNoLeaf: escapes) and the entry distance. See bin_body.
struct BinOutput {
  std::vector<std::uint32_t> leaf;
  std::vector<float> t_enter;
};
void bin_photons(Backend b, const KdTreeView& tree, PhotonStreams& photons, bool skip_empty, BinOutput& out,
                 WorkCounters& counters, KernelTiming* timing = nullptr);

// Leaf bounce: every photon of `photons` through bounce_photon against the leaf (box + its BVH);
// photons are updated in place. Hits: `hit_slots` per photon (>= max_bounces - bounce is always
// enough; fewer gives HitBufferFull), returned compacted in photon order (photon 0's hits first).
struct BounceOutput {
  std::vector<std::uint8_t> outcome;        // BounceOutcome per photon
  std::vector<std::uint32_t> hits_written;  // per photon
  std::vector<Hit> hits;                    // all hits, photon order
};
void bounce_photons(Backend b, const AABB& leaf_box, const Lbvh& bvh, const SceneView& scene,
                    const BounceParams& params, std::uint32_t hit_slots, PhotonStreams& photons, BounceOutput& out,
                    WorkCounters& counters, KernelTiming* timing = nullptr);

// LBVH over prim_ids (any order, no duplicates): the very tree core's build_lbvh builds, node for node,
// built level by level in parallel (kernels/README.md). Counts bvh_primitives_built. Throws
// std::invalid_argument for an id out of range or a primitive with non-finite bounds.
Lbvh build_lbvh(Backend b, const GeometryView& geometry, const std::vector<std::uint32_t>& prim_ids,
                WorkCounters& counters, KernelTiming* timing = nullptr);

// ---------------------------------------------------------------- calibration helpers (CUDA only)
// Pinned-memory copy bandwidths over PCIe and the issue interval of back-to-back empty kernel
// launches (what a stream of small launches costs each), medians of `repeats`. Wall clock, CUDA events.
// Throws BackendUnavailable without a usable CUDA device.
struct LinkFigures {
  std::size_t bytes = 0;
  double h2d_Bps = 0, d2h_Bps = 0;
  double launch_s = 0;
};
LinkFigures measure_cuda_link(std::size_t bytes, int repeats);

}  // namespace gisim::kernels
