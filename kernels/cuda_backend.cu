// CUDA back end: one thread per element calling the GISIM_HD bodies of kernel_bodies.hpp (the same
// functions the CPU twin loops over). Built with --fmad=false so float results round as the twin's
// (-ffp-contract=off); transcendental functions may still differ by ulps (CUDA's vs libm's).
// Host-side code here allocates, copies and throws; the kernels do none of that.
#include "backends.hpp"
#include "kernel_bodies.hpp"

#include <cuda_runtime.h>
#include <cub/device/device_radix_sort.cuh>
#include <cub/device/device_reduce.cuh>
#include <cub/device/device_scan.cuh>

#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>

namespace gisim::kernels::cuda {

namespace {

constexpr int kBlock = 256;

void check(cudaError_t e, const char* what) {
  if (e != cudaSuccess)
    throw std::runtime_error(std::string("CUDA: ") + what + ": " + cudaGetErrorName(e) + ": " + cudaGetErrorString(e));
}

void check_launch(const char* what) { check(cudaGetLastError(), what); }

unsigned grid_for(std::uint64_t n) { return static_cast<unsigned>((n + kBlock - 1) / kBlock); }

// Owning device allocation of `count` T (no construction: plain data only).
template <class T>
class DeviceArray {
 public:
  DeviceArray() = default;
  explicit DeviceArray(std::size_t count) { allocate(count); }
  DeviceArray(const DeviceArray&) = delete;
  DeviceArray& operator=(const DeviceArray&) = delete;
  DeviceArray(DeviceArray&& o) noexcept : ptr_(o.ptr_), count_(o.count_) {
    o.ptr_ = nullptr;
    o.count_ = 0;
  }
  DeviceArray& operator=(DeviceArray&&) = delete;
  ~DeviceArray() {
    if (ptr_) cudaFree(ptr_);
  }
  void allocate(std::size_t count) {
    if (ptr_) {
      cudaFree(ptr_);
      ptr_ = nullptr;
    }
    count_ = count;
    if (count) check(cudaMalloc(reinterpret_cast<void**>(&ptr_), count * sizeof(T)), "cudaMalloc");
  }
  T* get() const { return ptr_; }
  std::size_t size() const { return count_; }
  std::size_t bytes() const { return count_ * sizeof(T); }

 private:
  T* ptr_ = nullptr;
  std::size_t count_ = 0;
};

// Copies and counts bytes for KernelTiming.
struct Transfers {
  std::uint64_t h2d = 0, d2h = 0;
  template <class T>
  void up(T* dst, const T* src, std::size_t count) {
    if (!count) return;
    check(cudaMemcpy(dst, src, count * sizeof(T), cudaMemcpyHostToDevice), "cudaMemcpy host to device");
    h2d += count * sizeof(T);
  }
  template <class T>
  void down(T* dst, const T* src, std::size_t count) {
    if (!count) return;
    check(cudaMemcpy(dst, src, count * sizeof(T), cudaMemcpyDeviceToHost), "cudaMemcpy device to host");
    d2h += count * sizeof(T);
  }
};

template <class T>
DeviceArray<T> upload(Transfers& tr, const T* src, std::size_t count) {
  DeviceArray<T> d(count);
  tr.up(d.get(), src, count);
  return d;
}

// Four events on the default stream: start, after upload, after kernels, after download.
class PhaseTimer {
 public:
  PhaseTimer() {
    for (auto& e : ev_) check(cudaEventCreate(&e), "cudaEventCreate");
  }
  ~PhaseTimer() {
    for (auto& e : ev_) cudaEventDestroy(e);
  }
  void mark(int k) { check(cudaEventRecord(ev_[k], 0), "cudaEventRecord"); }
  void finish(KernelTiming* t, const Transfers& tr, std::uint32_t launches) {
    check(cudaEventSynchronize(ev_[3]), "cudaEventSynchronize");
    if (!t) return;
    float ms[3];
    for (int k = 0; k < 3; ++k) check(cudaEventElapsedTime(&ms[k], ev_[k], ev_[k + 1]), "cudaEventElapsedTime");
    *t = KernelTiming{};
    t->h2d_s = ms[0] * 1e-3;
    t->kernel_s = ms[1] * 1e-3;
    t->d2h_s = ms[2] * 1e-3;
    t->h2d_bytes = tr.h2d;
    t->d2h_bytes = tr.d2h;
    t->launches = launches;
  }

 private:
  cudaEvent_t ev_[4] = {};
};

// Warp-level sum of each thread's counters, one atomicAdd per field and warp. Every thread of the
// warp must call it (threads past the end pass zero counters).
__device__ void commit_counters(WorkCounters* dst, const WorkCounters& c) {
  unsigned long long v[10] = {c.photons_emitted, c.kd_nodes_visited, c.bvh_nodes_visited, c.primitives_tested,
                              c.photons_bounced, c.hits_stored,      c.bytes_packed,      c.bvh_primitives_built,
                              c.knn_queries,     c.knn_nodes_visited};
#pragma unroll
  for (int f = 0; f < 10; ++f)
    for (int off = 16; off > 0; off >>= 1) v[f] += __shfl_down_sync(0xffffffffu, v[f], off);
  if ((threadIdx.x & 31u) == 0) {
    unsigned long long* d[10] = {reinterpret_cast<unsigned long long*>(&dst->photons_emitted),
                                 reinterpret_cast<unsigned long long*>(&dst->kd_nodes_visited),
                                 reinterpret_cast<unsigned long long*>(&dst->bvh_nodes_visited),
                                 reinterpret_cast<unsigned long long*>(&dst->primitives_tested),
                                 reinterpret_cast<unsigned long long*>(&dst->photons_bounced),
                                 reinterpret_cast<unsigned long long*>(&dst->hits_stored),
                                 reinterpret_cast<unsigned long long*>(&dst->bytes_packed),
                                 reinterpret_cast<unsigned long long*>(&dst->bvh_primitives_built),
                                 reinterpret_cast<unsigned long long*>(&dst->knn_queries),
                                 reinterpret_cast<unsigned long long*>(&dst->knn_nodes_visited)};
#pragma unroll
    for (int f = 0; f < 10; ++f)
      if (v[f]) atomicAdd(d[f], v[f]);
  }
}

__global__ void emit_kernel(LightTableView lights, std::uint32_t seed, std::uint32_t frame, std::uint32_t first_id,
                            PhotonSoA out, std::uint32_t n) {
  const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
  if (i < n) emit_body(i, lights, seed, frame, first_id, out);
}

__global__ void bin_kernel(KdTreeView tree, PhotonSoA photons, bool skip_empty, std::uint32_t* leaf, float* t_enter,
                           std::uint32_t n, WorkCounters* counters) {
  const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
  WorkCounters c;
  if (i < n) bin_body(i, tree, photons, skip_empty, leaf, t_enter, c);
  commit_counters(counters, c);
}

__global__ void bounce_kernel(LeafView leaf, SceneView scene, BounceParams params, PhotonSoA photons, Hit* slots,
                              std::uint32_t nslots, std::uint8_t* outcome, std::uint32_t* hits_written, std::uint32_t n,
                              WorkCounters* counters) {
  const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
  WorkCounters c;
  if (i < n)
    bounce_body(i, leaf, scene, params, photons, slots + std::size_t(i) * nslots, nslots, outcome, hits_written, c);
  commit_counters(counters, c);
}

__global__ void compact_kernel(const Hit* slots, std::uint32_t nslots, const std::uint32_t* counts,
                               const std::uint32_t* offset, Hit* out, std::uint32_t n) {
  const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
  if (i < n) compact_hits_body(i, slots, nslots, counts, offset, out);
}

__global__ void lbvh_prepare_kernel(GeometryView g, const std::uint32_t* ids, AABB* boxes, AABB* centre_boxes,
                                    std::uint32_t n, std::uint32_t* first_bad) {
  const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
  if (i >= n) return;
  if (!lbvh_prepare_body(i, g, ids, boxes)) atomicMin(first_bad, i);
  lbvh_centre_body(i, boxes, centre_boxes);
}

__global__ void lbvh_morton_kernel(const AABB* boxes, Vec3 lo, Vec3 inv, std::uint64_t* keys, std::uint32_t n) {
  const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
  if (i < n) lbvh_morton_body(i, boxes, lo, inv, keys);
}

__global__ void lbvh_split_kernel(std::uint32_t begin, std::uint32_t width, LbvhBuildNodes nd,
                                  const std::uint64_t* keys) {
  const std::uint32_t k = blockIdx.x * blockDim.x + threadIdx.x;
  if (k < width) lbvh_split_body(begin + k, nd, keys);
}

__global__ void lbvh_children_kernel(std::uint32_t begin, std::uint32_t width, std::uint32_t next_begin,
                                     LbvhBuildNodes nd) {
  const std::uint32_t k = blockIdx.x * blockDim.x + threadIdx.x;
  if (k < width) lbvh_children_body(begin + k, next_begin, nd);
}

__global__ void lbvh_size_kernel(std::uint32_t begin, std::uint32_t width, LbvhBuildNodes nd) {
  const std::uint32_t k = blockIdx.x * blockDim.x + threadIdx.x;
  if (k < width) lbvh_size_body(begin + k, nd);
}

__global__ void lbvh_place_kernel(std::uint32_t begin, std::uint32_t width, LbvhBuildNodes nd,
                                  const std::uint64_t* keys, const AABB* boxes, BinaryBvhNode* nodes) {
  const std::uint32_t k = blockIdx.x * blockDim.x + threadIdx.x;
  if (k < width) lbvh_place_body(begin + k, nd, keys, boxes, nodes);
}

__global__ void lbvh_box_kernel(std::uint32_t begin, std::uint32_t width, LbvhBuildNodes nd, BinaryBvhNode* nodes) {
  const std::uint32_t k = blockIdx.x * blockDim.x + threadIdx.x;
  if (k < width) lbvh_box_body(begin + k, nd, nodes);
}

__global__ void lbvh_pack_kernel(GeometryView g, const std::uint64_t* keys, const std::uint32_t* sorted_ids,
                                 std::uint32_t* prim_ids, PackedPrim* prims, std::uint32_t n) {
  const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
  if (i < n) lbvh_pack_body(i, g, keys, sorted_ids, prim_ids, prims);
}

__global__ void empty_kernel() {}

struct AabbUnion {
  __host__ __device__ AABB operator()(const AABB& a, const AABB& b) const {
    AABB r = a;
    r.expand(b);
    return r;
  }
};

// Device photon streams, laid out like PhotonStreams: ten float streams, then id, bounce, flags.
struct DevicePhotons {
  DeviceArray<float> floats;
  DeviceArray<std::uint32_t> id;
  DeviceArray<std::uint16_t> bounce, flags;
  std::uint32_t n = 0;
  explicit DevicePhotons(std::uint32_t count)
      : floats(10 * std::size_t(count)), id(count), bounce(count), flags(count), n(count) {}
  PhotonSoA view() const {
    PhotonSoA v;
    float* f = floats.get();
    v.ox = f;
    v.oy = f + n;
    v.oz = f + 2 * std::size_t(n);
    v.dx = f + 3 * std::size_t(n);
    v.dy = f + 4 * std::size_t(n);
    v.dz = f + 5 * std::size_t(n);
    v.pr = f + 6 * std::size_t(n);
    v.pg = f + 7 * std::size_t(n);
    v.pb = f + 8 * std::size_t(n);
    v.t_min = f + 9 * std::size_t(n);
    v.id = id.get();
    v.bounce = bounce.get();
    v.flags = flags.get();
    v.count = n;
    return v;
  }
  void up(Transfers& tr, PhotonStreams& h) {
    tr.up(floats.get(), h.floats.data(), h.floats.size());
    tr.up(id.get(), h.id.data(), n);
    tr.up(bounce.get(), h.bounce.data(), n);
    tr.up(flags.get(), h.flags.data(), n);
  }
  void down(Transfers& tr, PhotonStreams& h) {
    tr.down(h.floats.data(), floats.get(), h.floats.size());
    tr.down(h.id.data(), id.get(), n);
    tr.down(h.bounce.data(), bounce.get(), n);
    tr.down(h.flags.data(), flags.get(), n);
  }
};

struct DeviceGeometry {
  DeviceArray<Triangle> triangles;
  DeviceArray<Sphere> spheres;
  GeometryView view;
  DeviceGeometry(Transfers& tr, const GeometryView& g)
      : triangles(upload(tr, g.triangles, g.triangle_count)), spheres(upload(tr, g.spheres, g.sphere_count)) {
    view = GeometryView{triangles.get(), g.triangle_count, spheres.get(), g.sphere_count};
  }
};

void add_counters(WorkCounters& host, const DeviceArray<WorkCounters>& dev, Transfers& tr) {
  WorkCounters c;
  tr.down(&c, dev.get(), 1);
  host += c;
}

}  // namespace

CudaProbe probe() {
  CudaProbe p;
  p.compiled = true;
  int count = 0;
  const cudaError_t e = cudaGetDeviceCount(&count);
  if (e != cudaSuccess) {
    cudaGetLastError();  // clear the sticky-free error state
    if (e == cudaErrorNoDevice) {
      p.driver_ok = true;
      p.problem = "no CUDA device (cudaGetDeviceCount: cudaErrorNoDevice)";
    } else {
      p.problem = std::string("no usable CUDA driver (cudaGetDeviceCount: ") + cudaGetErrorName(e) + ": " +
                  cudaGetErrorString(e) + ")";
    }
    return p;
  }
  p.driver_ok = true;
  p.device_count = count;
  if (count == 0) {
    p.problem = "no CUDA device (cudaGetDeviceCount returned 0)";
    return p;
  }
  cudaDeviceProp prop;
  if (cudaGetDeviceProperties(&prop, 0) == cudaSuccess) {
    p.device_name = prop.name;
    p.sm_major = prop.major;
    p.sm_minor = prop.minor;
  }
  return p;
}

void emit_photons(const LightTable& lights, std::uint32_t seed, std::uint32_t frame, std::uint32_t first_id,
                  std::uint32_t count, PhotonStreams& out, WorkCounters& counters, KernelTiming* timing) {
  if (std::uint64_t(first_id) + count > lights.photon_count())
    throw std::invalid_argument("emit_photons: photons " + std::to_string(first_id) + ".." +
                                std::to_string(std::uint64_t(first_id) + count) + " beyond the light table's " +
                                std::to_string(lights.photon_count()));
  out.resize(count);
  Transfers tr;
  PhaseTimer pt;
  pt.mark(0);
  DeviceArray<Light> d_lights = upload(tr, lights.lights.data(), lights.lights.size());
  DeviceArray<std::uint32_t> d_first = upload(tr, lights.first.data(), lights.first.size());
  DevicePhotons d_out(count);
  pt.mark(1);
  const LightTableView lv{d_lights.get(), d_first.get(), static_cast<std::uint32_t>(lights.lights.size())};
  std::uint32_t launches = 0;
  if (count) {
    emit_kernel<<<grid_for(count), kBlock>>>(lv, seed, frame, first_id, d_out.view(), count);
    check_launch("emit_kernel");
    ++launches;
  }
  pt.mark(2);
  d_out.down(tr, out);
  pt.mark(3);
  pt.finish(timing, tr, launches);
  counters.photons_emitted += count;
}

void bin_photons(const KdTreeView& tree, PhotonStreams& photons, bool skip_empty, BinOutput& out,
                 WorkCounters& counters, KernelTiming* timing) {
  const std::uint32_t n = photons.size();
  out.leaf.resize(n);
  out.t_enter.resize(n);
  Transfers tr;
  PhaseTimer pt;
  pt.mark(0);
  DeviceArray<KdNode> d_nodes = upload(tr, tree.nodes, tree.node_count);
  DeviceArray<KdLeaf> d_leaves = upload(tr, tree.leaves, tree.leaf_count);
  DevicePhotons d_ph(n);
  // Binning reads only origin, direction (streams 0..5) and t_min (stream 9): copy just those.
  tr.up(d_ph.floats.get(), photons.floats.data(), 6 * std::size_t(n));
  tr.up(d_ph.floats.get() + 9 * std::size_t(n), photons.floats.data() + 9 * std::size_t(n), n);
  DeviceArray<std::uint32_t> d_leaf(n);
  DeviceArray<float> d_t(n);
  DeviceArray<WorkCounters> d_c(1);
  check(cudaMemset(d_c.get(), 0, sizeof(WorkCounters)), "cudaMemset");
  pt.mark(1);
  KdTreeView dv = tree;
  dv.nodes = d_nodes.get();
  dv.leaves = d_leaves.get();
  std::uint32_t launches = 0;
  if (n) {
    bin_kernel<<<grid_for(n), kBlock>>>(dv, d_ph.view(), skip_empty, d_leaf.get(), d_t.get(), n, d_c.get());
    check_launch("bin_kernel");
    ++launches;
  }
  pt.mark(2);
  tr.down(out.leaf.data(), d_leaf.get(), n);
  tr.down(out.t_enter.data(), d_t.get(), n);
  add_counters(counters, d_c, tr);
  pt.mark(3);
  pt.finish(timing, tr, launches);
}

void bounce_photons(const AABB& leaf_box, const Lbvh& bvh, const SceneView& scene, const BounceParams& params,
                    std::uint32_t hit_slots, PhotonStreams& photons, BounceOutput& out, WorkCounters& counters,
                    KernelTiming* timing) {
  const std::uint32_t n = photons.size();
  out.outcome.resize(n);
  out.hits_written.resize(n);
  out.hits.clear();
  Transfers tr;
  PhaseTimer pt;
  pt.mark(0);
  DeviceGeometry dg(tr, scene.geometry);
  DeviceArray<SurfaceMaterial> d_mat = upload(tr, scene.materials, scene.material_count);
  DeviceArray<BvhNode> d_nodes = upload(tr, bvh.nodes.data(), bvh.nodes.size());
  DeviceArray<std::uint32_t> d_pid = upload(tr, bvh.prim_ids.data(), bvh.prim_ids.size());
  DeviceArray<PackedPrim> d_prims = upload(tr, bvh.prims.data(), bvh.prims.size());
  DevicePhotons d_ph(n);
  d_ph.up(tr, photons);
  DeviceArray<Hit> d_slots(std::size_t(n) * hit_slots);
  DeviceArray<std::uint8_t> d_outcome(n);
  DeviceArray<std::uint32_t> d_hw(n), d_off(n);
  DeviceArray<WorkCounters> d_c(1);
  check(cudaMemset(d_c.get(), 0, sizeof(WorkCounters)), "cudaMemset");
  std::size_t scan_bytes = 0;
  if (n) check(cub::DeviceScan::ExclusiveSum(nullptr, scan_bytes, d_hw.get(), d_off.get(), n), "cub scan size");
  DeviceArray<unsigned char> d_scan(scan_bytes);
  pt.mark(1);
  const LeafView lv{leaf_box, BvhView{bvh.bounds, bvh.root, d_nodes.get(), d_pid.get(), d_prims.get(),
                                      static_cast<std::uint32_t>(bvh.nodes.size())}};
  const SceneView sv{dg.view, d_mat.get(), scene.material_count};
  std::uint32_t launches = 0, total = 0;
  DeviceArray<Hit> d_hits;
  if (n) {
    bounce_kernel<<<grid_for(n), kBlock>>>(lv, sv, params, d_ph.view(), d_slots.get(), hit_slots, d_outcome.get(),
                                           d_hw.get(), n, d_c.get());
    check_launch("bounce_kernel");
    check(cub::DeviceScan::ExclusiveSum(d_scan.get(), scan_bytes, d_hw.get(), d_off.get(), n), "cub scan");
    launches += 2;
    std::uint32_t last_off = 0, last_cnt = 0;
    check(cudaMemcpy(&last_off, d_off.get() + (n - 1), 4, cudaMemcpyDeviceToHost), "cudaMemcpy");
    check(cudaMemcpy(&last_cnt, d_hw.get() + (n - 1), 4, cudaMemcpyDeviceToHost), "cudaMemcpy");
    total = last_off + last_cnt;
    d_hits.allocate(total);
    if (total) {
      compact_kernel<<<grid_for(n), kBlock>>>(d_slots.get(), hit_slots, d_hw.get(), d_off.get(), d_hits.get(), n);
      check_launch("compact_kernel");
      ++launches;
    }
  }
  pt.mark(2);
  d_ph.down(tr, photons);
  tr.down(out.outcome.data(), d_outcome.get(), n);
  tr.down(out.hits_written.data(), d_hw.get(), n);
  out.hits.resize(total);
  tr.down(out.hits.data(), d_hits.get(), total);
  add_counters(counters, d_c, tr);
  pt.mark(3);
  pt.finish(timing, tr, launches);
}

Lbvh build_lbvh(const GeometryView& g, const std::vector<std::uint32_t>& prim_ids, WorkCounters& counters,
                KernelTiming* timing) {
  Lbvh out;
  std::vector<std::uint32_t> sorted;
  const LbvhInput input = lbvh_input(g, prim_ids, sorted, counters);
  if (input.count == 0) return out;
  const std::uint32_t n = input.count;
  const std::uint32_t* ids = input.ids;
  Transfers tr;
  PhaseTimer pt;
  pt.mark(0);
  DeviceGeometry dg(tr, g);
  DeviceArray<std::uint32_t> d_ids = upload(tr, ids, n);
  const std::size_t cap = 2 * std::size_t(n);  // a tree of ranges over n primitives has < 2n nodes
  DeviceArray<AABB> d_boxes(n), d_red(2);
  DeviceArray<std::uint64_t> d_keys(n), d_sorted(n);
  DeviceArray<std::uint32_t> d_first(cap), d_last(cap), d_link(cap), d_size(cap), d_pre(cap), d_bad(1);
  DeviceArray<AABB> d_cbox(n);  // the centres as point boxes, for the reduction
  DeviceArray<BinaryBvhNode> d_nodes(cap);
  DeviceArray<std::uint32_t> d_pid(n);
  DeviceArray<PackedPrim> d_prims(n);
  std::size_t reduce_bytes = 0, sort_bytes = 0, scan_bytes = 0;
  check(cub::DeviceReduce::Reduce(nullptr, reduce_bytes, d_boxes.get(), d_red.get(), n, AabbUnion{}, AABB{}),
        "cub reduce size");
  check(cub::DeviceRadixSort::SortKeys(nullptr, sort_bytes, d_keys.get(), d_sorted.get(), n, 0, 62), "cub sort size");
  check(cub::DeviceScan::ExclusiveSum(nullptr, scan_bytes, d_size.get(), d_pre.get(), cap), "cub scan size");
  const std::size_t temp_bytes = std::max(reduce_bytes, std::max(sort_bytes, scan_bytes));
  DeviceArray<unsigned char> d_temp(temp_bytes);
  check(cudaMemset(d_bad.get(), 0xff, 4), "cudaMemset");
  const std::uint32_t root[2] = {0u, n - 1};
  tr.up(d_first.get(), &root[0], 1);
  tr.up(d_last.get(), &root[1], 1);
  pt.mark(1);

  std::uint32_t launches = 0;
  lbvh_prepare_kernel<<<grid_for(n), kBlock>>>(dg.view, d_ids.get(), d_boxes.get(), d_cbox.get(), n, d_bad.get());
  check_launch("lbvh_prepare_kernel");
  std::size_t tb = temp_bytes;
  check(cub::DeviceReduce::Reduce(d_temp.get(), tb, d_boxes.get(), d_red.get(), n, AabbUnion{}, AABB{}), "cub reduce");
  tb = temp_bytes;
  check(cub::DeviceReduce::Reduce(d_temp.get(), tb, d_cbox.get(), d_red.get() + 1, n, AabbUnion{}, AABB{}),
        "cub reduce");
  launches += 3;
  std::uint32_t bad = 0;
  AABB red[2];
  check(cudaMemcpy(&bad, d_bad.get(), 4, cudaMemcpyDeviceToHost), "cudaMemcpy");
  check(cudaMemcpy(red, d_red.get(), sizeof red, cudaMemcpyDeviceToHost), "cudaMemcpy");
  if (bad != 0xffffffffu) lbvh_throw_non_finite(ids[bad]);
  out.bounds = red[0];
  const Vec3 inv = lbvh_inverse_extent(red[1]);
  lbvh_morton_kernel<<<grid_for(n), kBlock>>>(d_boxes.get(), red[1].lo, inv, d_keys.get(), n);
  check_launch("lbvh_morton_kernel");
  tb = temp_bytes;
  // Codes occupy bits 32..61, the index bits 0..31: sorting bits [0, 62) orders by (code, index).
  check(cub::DeviceRadixSort::SortKeys(d_temp.get(), tb, d_keys.get(), d_sorted.get(), n, 0, 62), "cub sort");
  launches += 2;
  const std::uint64_t* keys = d_sorted.get();
  const LbvhBuildNodes nd{d_first.get(), d_last.get(), d_link.get(), d_size.get(), d_pre.get()};
  std::vector<std::pair<std::uint32_t, std::uint32_t>> levels;
  std::uint32_t begin = 0, end = 1;
  while (end > begin) {
    levels.emplace_back(begin, end);
    if (levels.size() > std::size_t(kBvhStackSize)) break;  // reported below
    const std::uint32_t w = end - begin;
    lbvh_split_kernel<<<grid_for(w), kBlock>>>(begin, w, nd, keys);
    check_launch("lbvh_split_kernel");
    tb = temp_bytes;
    check(cub::DeviceScan::ExclusiveSum(d_temp.get(), tb, d_size.get() + begin, d_pre.get() + begin, w), "cub scan");
    lbvh_children_kernel<<<grid_for(w), kBlock>>>(begin, w, end, nd);
    check_launch("lbvh_children_kernel");
    launches += 3;
    std::uint32_t r = 0, f = 0;
    check(cudaMemcpy(&r, d_pre.get() + (end - 1), 4, cudaMemcpyDeviceToHost), "cudaMemcpy");
    check(cudaMemcpy(&f, d_size.get() + (end - 1), 4, cudaMemcpyDeviceToHost), "cudaMemcpy");
    begin = end;
    end = end + 2 * (r + f);
  }
  if (levels.size() > std::size_t(kBvhStackSize))
    throw std::runtime_error("build_lbvh: depth " + std::to_string(levels.size()) + " exceeds the traversal stack");
  for (std::size_t l = levels.size(); l-- > 0;) {
    const std::uint32_t w = levels[l].second - levels[l].first;
    lbvh_size_kernel<<<grid_for(w), kBlock>>>(levels[l].first, w, nd);
    check_launch("lbvh_size_kernel");
    ++launches;
  }
  check(cudaMemset(d_pre.get(), 0, 4), "cudaMemset");  // the root's depth-first index
  for (const auto& lv : levels) {
    const std::uint32_t w = lv.second - lv.first;
    lbvh_place_kernel<<<grid_for(w), kBlock>>>(lv.first, w, nd, keys, d_boxes.get(), d_nodes.get());
    check_launch("lbvh_place_kernel");
    ++launches;
  }
  for (std::size_t l = levels.size(); l-- > 0;) {
    const std::uint32_t w = levels[l].second - levels[l].first;
    lbvh_box_kernel<<<grid_for(w), kBlock>>>(levels[l].first, w, nd, d_nodes.get());
    check_launch("lbvh_box_kernel");
    ++launches;
  }
  lbvh_pack_kernel<<<grid_for(n), kBlock>>>(dg.view, keys, d_ids.get(), d_pid.get(), d_prims.get(), n);
  check_launch("lbvh_pack_kernel");
  ++launches;
  pt.mark(2);
  std::vector<BinaryBvhNode> binary(end);
  out.prim_ids.resize(n);
  out.prims.resize(n);
  tr.down(binary.data(), d_nodes.get(), end);
  tr.down(out.prim_ids.data(), d_pid.get(), n);
  tr.down(out.prims.data(), d_prims.get(), n);
  // The 8-wide collapse runs on the host, O(nodes), as core's build does it (documented in README).
  collapse_binary_lbvh(binary, out);
  pt.mark(3);
  pt.finish(timing, tr, launches);
  return out;
}

// ---- calibration helpers (dispatch.hpp) ----
LinkFigures measure_link(std::size_t bytes, int repeats) {
  if (repeats < 1) repeats = 1;
  LinkFigures f;
  f.bytes = bytes;
  unsigned char* host = nullptr;
  check(cudaMallocHost(reinterpret_cast<void**>(&host), bytes), "cudaMallocHost");
  DeviceArray<unsigned char> dev;
  try {
    dev.allocate(bytes);
    std::fill(host, host + bytes, static_cast<unsigned char>(1));
    PhaseTimer pt;
    std::vector<double> h2d, d2h, launch;
    for (int r = 0; r < repeats; ++r) {
      pt.mark(0);
      check(cudaMemcpy(dev.get(), host, bytes, cudaMemcpyHostToDevice), "cudaMemcpy");
      pt.mark(1);
      check(cudaMemcpy(host, dev.get(), bytes, cudaMemcpyDeviceToHost), "cudaMemcpy");
      pt.mark(2);
      constexpr int kLaunches = 1000;
      for (int k = 0; k < kLaunches; ++k) empty_kernel<<<1, 32>>>();
      check_launch("empty_kernel");
      pt.mark(3);
      KernelTiming t;
      Transfers none;
      pt.finish(&t, none, 0);
      h2d.push_back(t.h2d_s);
      d2h.push_back(t.kernel_s);
      launch.push_back(t.d2h_s / kLaunches);
    }
    auto median = [](std::vector<double> v) {
      std::sort(v.begin(), v.end());
      return v[v.size() / 2];
    };
    f.h2d_Bps = bytes / median(h2d);
    f.d2h_Bps = bytes / median(d2h);
    f.launch_s = median(launch);
  } catch (...) {
    cudaFreeHost(host);
    throw;
  }
  cudaFreeHost(host);
  return f;
}

}  // namespace gisim::kernels::cuda
