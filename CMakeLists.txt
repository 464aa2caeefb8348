cmake_minimum_required(VERSION 3.25)
project(gisim VERSION 0.1 LANGUAGES CXX)

# gisim: discrete-event simulator of the distributed photon-mapping frame cycle.
# Targets:
#   gisim_core        plain C++17 photon core (no MPI, no SimGrid)
#   gisim_kernels     CUDA kernels (when nvcc is found) and their CPU twins
#   gisim_cycle_smpi  the MPI frame-cycle program as a shared object for smpirun
#   gisim_cycle_mpich the same sources as an MPICH executable
#   gisim             the command-line front end

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GISIM_WITH_CUDA "Build CUDA kernels when nvcc is available" ON)
option(GISIM_BIT_COMPARABLE "Disable FMA contraction so CPU twins and CUDA kernels agree bit for bit" ON)

# Warnings for our own code only.
add_library(gisim_warnings INTERFACE)
target_compile_options(gisim_warnings INTERFACE $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic>)
if(GISIM_BIT_COMPARABLE)
  # g++ fuses a*b+c at -O2; the twins must round exactly like the kernels built with --fmad=false.
  add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-ffp-contract=off>)
endif()
# The interleaved closest-hit loops (core/bvh_interleaved.cpp, core/bounce_interleaved.cpp) may be
# built for the building machine's processor: scheduled for it (-mtune=native) and, where it runs
# AVX2, with AVX2 (the slab test of a node's eight children in one 256-bit pass). Either way every
# hit, count and simulated figure is the same bit for bit. With AVX2 the binaries need a processor
# that has it; GISIM_NATIVE_LOOPS=OFF builds them for any x86-64.
option(GISIM_NATIVE_LOOPS "Build the interleaved closest-hit loops for this machine's processor (-mtune=native, AVX2 where it has it)" ON)
set(GISIM_NATIVE_LOOP_FLAGS "")
if(GISIM_NATIVE_LOOPS AND NOT CMAKE_CROSSCOMPILING)
  include(CheckCXXCompilerFlag)
  include(CheckCXXSourceRuns)
  check_cxx_compiler_flag(-mtune=native GISIM_HAVE_MTUNE_NATIVE)
  if(GISIM_HAVE_MTUNE_NATIVE)
    list(APPEND GISIM_NATIVE_LOOP_FLAGS -mtune=native)
  endif()
  check_cxx_compiler_flag(-mavx2 GISIM_HAVE_MAVX2)
  if(GISIM_HAVE_MAVX2)
    check_cxx_source_runs("int main() { __builtin_cpu_init(); return __builtin_cpu_supports(\"avx2\") ? 0 : 1; }"
                          GISIM_BUILD_MACHINE_RUNS_AVX2)
    if(GISIM_BUILD_MACHINE_RUNS_AVX2)
      list(APPEND GISIM_NATIVE_LOOP_FLAGS -mavx2)
    endif()
  endif()
endif()
message(STATUS "gisim: interleaved closest-hit loops built with: ${GISIM_NATIVE_LOOP_FLAGS}")

find_package(PkgConfig REQUIRED)
pkg_check_modules(SIMGRID REQUIRED IMPORTED_TARGET simgrid>=3.32)
pkg_check_modules(GSL REQUIRED IMPORTED_TARGET gsl)
find_package(MPI COMPONENTS CXX)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 CONFIG QUIET)
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)
find_path(GLM_INCLUDE_DIR glm/glm.hpp REQUIRED)
find_package(Catch2 2 REQUIRED)

if(GISIM_WITH_CUDA)
  include(CheckLanguage)
  check_language(CUDA)
  if(CMAKE_CUDA_COMPILER)
    if(NOT DEFINED CMAKE_CUDA_ARCHITECTURES)
      set(CMAKE_CUDA_ARCHITECTURES 90)
    endif()
    enable_language(CUDA)
    set(GISIM_HAVE_CUDA ON)
  else()
    message(STATUS "gisim: nvcc not found, building CPU twins only")
    set(GISIM_HAVE_CUDA OFF)
  endif()
endif()

enable_testing()
add_subdirectory(core)
add_subdirectory(kernels)
add_subdirectory(sim)
add_subdirectory(tests)

# Data beside the programs, found relative to the executable (sim/frontend/input/install_paths.hpp), never by a
# baked path: the build tree gets build/share/gisim/ linking to the sources, an install gets
#   PREFIX/bin/gisim, PREFIX/libexec/gisim/gisim_cycle_{smpi.so,mpich}, PREFIX/share/gisim/{platforms,scenarios}
# (fixed relative folders, because the lookup is relative to bin/).
file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/share/gisim)
# tools/: the plotting module gisim run calls (sim/frontend/launch/plot_module.hpp).
foreach(data platforms scenarios tools)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${data} ${PROJECT_BINARY_DIR}/share/gisim/${data} SYMBOLIC)
endforeach()
install(TARGETS gisim RUNTIME DESTINATION bin)
install(TARGETS gisim_cycle_smpi gisim_pingpong_smpi LIBRARY DESTINATION libexec/gisim)
if(TARGET gisim_cycle_mpich)
  install(TARGETS gisim_cycle_mpich gisim_pingpong_mpich RUNTIME DESTINATION libexec/gisim)
endif()
install(DIRECTORY platforms scenarios DESTINATION share/gisim)
# The user tools and what they share, in PREFIX/share/gisim/tools: there they run PREFIX/bin/gisim
# and read the installed platforms/ and scenarios/ beside them (tools/gisim_tools/locate.py). The
# developer scripts (build, format, golden outputs, sanitizers, regeneration, benchmarks) stay in
# the source tree.
install(PROGRAMS tools/compare_designs.py tools/scale_designs.py tools/speed_vs_accuracy.py tools/read_photon_map.py
                 tools/plot_results.py tools/plot_advise.py tools/plot_paper_tables.py tools/plot_gigabit_vs_vm.py tools/plot_physical.py tools/plot_fidelity.py
                 tools/paper_consistency.py tools/paper_held_out_floor.py tools/slurm_shards.sh tools/testbed.sh
                 tools/testbed_rsh.sh
        DESTINATION share/gisim/tools)
install(FILES tools/requirements.txt DESTINATION share/gisim/tools)
install(DIRECTORY tools/gisim_tools tools/lib DESTINATION share/gisim/tools
        PATTERN "__pycache__" EXCLUDE)
# The Python package (python/gisim, pure Python): PYTHONPATH=PREFIX/share/gisim/python; there it runs
# PREFIX/bin/gisim (python/gisim/_locate.py).
install(DIRECTORY python/gisim DESTINATION share/gisim/python PATTERN "__pycache__" EXCLUDE)
