#!/usr/bin/env bash
# The prepared GPU check of the kernels module, for a machine with an NVIDIA GPU (H100: < 5 minutes).
#   tests/gpu/check.sh [FIGURES.json]      (default results/gpu/figures.json)
# 1. no NVIDIA GPU (nvidia-smi missing or listing none) -> says so, exits 0: nothing fails;
#    a GPU but no nvcc -> says so, exits 3.
# 2. configures and builds Release with CUDA (sm_90) in build-gpu/; when the full project cannot be
#    configured there (SimGrid, MPICH, ... absent) it builds core + kernels standalone from
#    tests/gpu/CMakeLists.txt in build-gpu-standalone/ (header-only deps from .gpu-deps, staged by
#    tests/gpu/stage_deps.sh and carried along).
# 3. runs the GPU-labelled tests (ctest -L gpu): kernels against their CPU twins.
# 4. runs bench_kernels: photons emitted / binned / bounced per second and LBVH build rate on the
#    Cornell box with spheres and a 1M-triangle sphere, GPU and CPU twin (one core) and plain core in
#    the same run; writes FIGURES.json (device, date, wall clock, units) and, through
#    `gisim calibrate-device` (gisim_calibrate_device in the standalone build), the device model
#    FIGURES_device_model.json beside it.
# Exit status: 0 all passed (or no GPU), 1 build failed, 2 GPU tests failed, 3 no nvcc, 4 bench failed.
set -uo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$root"
out="${1:-results/gpu/figures.json}"
case "$out" in /*) ;; *) out="$root/$out" ;; esac
t0=$(date +%s)
say() { echo "check.sh [$(( $(date +%s) - t0 ))s]: $*"; }

if ! command -v nvidia-smi >/dev/null 2>&1 || ! nvidia-smi -L 2>/dev/null | grep -q '^GPU '; then
  say "no NVIDIA GPU on this machine (nvidia-smi $(command -v nvidia-smi >/dev/null && echo 'lists none' || echo 'not found')): nothing to check, exiting 0"
  exit 0
fi
nvidia-smi -L
if ! command -v nvcc >/dev/null 2>&1; then
  for d in /usr/local/cuda/bin /usr/local/cuda-13/bin; do [ -x "$d/nvcc" ] && export PATH="$d:$PATH"; done
fi
command -v nvcc >/dev/null 2>&1 || { say "a GPU but no nvcc on PATH: cannot build the kernels"; exit 3; }
nvcc --version | tail -1
jobs=$(nproc 2>/dev/null || echo 8)
gen=(); command -v ninja >/dev/null 2>&1 && gen=(-G Ninja)

bdir=build-gpu
if cmake -S . -B "$bdir" "${gen[@]}" -DCMAKE_BUILD_TYPE=Release -DGISIM_WITH_CUDA=ON \
     -DCMAKE_CUDA_ARCHITECTURES=90 > /tmp/gisim_gpu_configure.log 2>&1 \
   && grep -q '^CMAKE_CUDA_COMPILER:.*nvcc' "$bdir/CMakeCache.txt" \
   && cmake --build "$bdir" -j "$jobs" --target test_kernels_gpu bench_kernels gisim; then
  say "built the full project's kernels targets in $bdir"
  kernels_info() { "$bdir/sim/gisim" kernels-info "$@"; }
  calibrate_device() { "$bdir/sim/gisim" calibrate-device "$1" --out "$2" --source "$3"; }
else
  tail -5 /tmp/gisim_gpu_configure.log
  say "full configure/build not possible here; building core + kernels standalone (tests/gpu/CMakeLists.txt)"
  [ -d .gpu-deps/include ] || say "warning: .gpu-deps/include missing (run tests/gpu/stage_deps.sh where the packages are, carry .gpu-deps); trying system headers"
  bdir=build-gpu-standalone
  cmake -S tests/gpu -B "$bdir" "${gen[@]}" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CUDA_ARCHITECTURES=90 \
    || { say "standalone configure failed"; exit 1; }
  cmake --build "$bdir" -j "$jobs" --target test_kernels_gpu bench_kernels gisim_calibrate_device gisim_kernels_info \
    || { say "standalone build failed"; exit 1; }
  info=$(find "$bdir" -name gisim_kernels_info -type f -perm -u+x | head -1)
  calib=$(find "$bdir" -name gisim_calibrate_device -type f -perm -u+x | head -1)
  kernels_info() { "$info" "$@"; }
  calibrate_device() { "$calib" "$@"; }
fi
bench=$(find "$bdir" -name bench_kernels -type f -perm -u+x | head -1)
kernels_info auto || true

say "GPU tests (ctest -L gpu)"
ctest --test-dir "$bdir" -L gpu --output-on-failure --timeout 300
tests_rc=$?
[ $tests_rc -eq 0 ] && say "GPU tests passed" || say "GPU tests FAILED (ctest status $tests_rc); running the benchmark anyway"

say "benchmark -> $out"
mkdir -p "$(dirname "$out")"
"$bench" --device cuda --out "$out" --photons 1000000 --big-photons 100000 --repeats 3 --stacks 501
bench_rc=$?
if [ $bench_rc -ne 0 ]; then say "bench_kernels FAILED (status $bench_rc)"; exit 4; fi
model="${out%.json}_device_model.json"
calibrate_device "$out" "$model" gpu && say "device model -> $model"
say "done in $(( $(date +%s) - t0 ))s"
[ $tests_rc -eq 0 ] || exit 2
exit 0
