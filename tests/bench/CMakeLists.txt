# Benchmarks (executables, not ctest). Peers are optional: built in only when found.
find_package(embree 3 CONFIG QUIET)
find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp)

add_executable(bench_bounce bench_bounce.cpp)
target_link_libraries(bench_bounce PRIVATE gisim_core gisim_warnings)
if(embree_FOUND)
  target_compile_definitions(bench_bounce PRIVATE GISIM_HAVE_EMBREE)
  target_link_libraries(bench_bounce PRIVATE embree)
  message(STATUS "gisim: bench_bounce compares with Embree ${embree_VERSION}")
endif()

add_executable(bench_knn bench_knn.cpp)
target_link_libraries(bench_knn PRIVATE gisim_core gisim_warnings)
if(NANOFLANN_INCLUDE_DIR)
  target_compile_definitions(bench_knn PRIVATE GISIM_HAVE_NANOFLANN)
  target_include_directories(bench_knn SYSTEM PRIVATE ${NANOFLANN_INCLUDE_DIR})
  message(STATUS "gisim: bench_knn compares with nanoflann")
endif()

# k-d build wall time for 1K..1M triangles.
add_executable(bench_kdtree bench_kdtree.cpp)
target_link_libraries(bench_kdtree PRIVATE gisim_core gisim_warnings)

# Kernels module throughput: CUDA kernels, CPU twins and plain core side by side; writes the figures
# JSON that gisim_calibrate_device turns into a device model (run by tests/gpu/check.sh).
add_executable(bench_kernels bench_kernels.cpp)
target_link_libraries(bench_kernels PRIVATE gisim_kernels gisim_warnings)
target_compile_definitions(bench_kernels PRIVATE GISIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The plain SMPI skeleton of the worst-case fan-out that tools/bench_scale.sh runs beside gisim.
pkg_get_variable(SIMGRID_INCLUDEDIR simgrid includedir)
add_library(fanout_skeleton SHARED fanout_skeleton.cpp)
set_target_properties(fanout_skeleton PROPERTIES PREFIX "" OUTPUT_NAME "fanout_skeleton")
target_include_directories(fanout_skeleton BEFORE PRIVATE ${SIMGRID_INCLUDEDIR}/smpi)
target_compile_options(fanout_skeleton PRIVATE -include ${SIMGRID_INCLUDEDIR}/smpi/smpi_helpers.h)
target_link_libraries(fanout_skeleton PRIVATE PkgConfig::SIMGRID gisim_warnings)
