# gisim_kernels: CUDA kernels over core's GISIM_HD bodies, their CPU twins (always built) and the
# dispatcher that picks one at run time (dispatch.hpp). With CUDA (GISIM_HAVE_CUDA) the kernels are
# cuda_backend.cu, built for CMAKE_CUDA_ARCHITECTURES (90 = H100 by default) with --fmad=false so
# they round like the twins (-ffp-contract=off, set globally for C++); without it cuda_stub.cpp
# provides the same entry points, which report that CUDA is not built.
# Device models (plain C++, no CUDA): read by the frame-cycle simulation, written by calibration.
add_library(gisim_device_model STATIC device_model.cpp)
target_include_directories(gisim_device_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gisim_device_model PUBLIC gisim_core PRIVATE gisim_warnings)

set(GISIM_KERNEL_SOURCES dispatch.cpp kernels_info.cpp twins.cpp)
if(GISIM_HAVE_CUDA)
  list(APPEND GISIM_KERNEL_SOURCES cuda_backend.cu)
else()
  list(APPEND GISIM_KERNEL_SOURCES cuda_stub.cpp)
endif()
add_library(gisim_kernels STATIC ${GISIM_KERNEL_SOURCES})
target_include_directories(gisim_kernels PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gisim_kernels PUBLIC gisim_core gisim_device_model PRIVATE gisim_warnings)
if(GISIM_HAVE_CUDA)
  find_package(CUDAToolkit REQUIRED)
  set_target_properties(gisim_kernels PROPERTIES CUDA_STANDARD 17 CUDA_STANDARD_REQUIRED ON)
  target_compile_options(gisim_kernels PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:--fmad=false>)
  target_link_libraries(gisim_kernels PUBLIC CUDA::cudart)
  target_compile_definitions(gisim_kernels PUBLIC GISIM_HAVE_CUDA=1)
endif()

# `gisim kernels-info` and `gisim calibrate-device` are subcommands of the front end (sim/); these
# two programs exist only for the standalone GPU check (tests/gpu/), where the front end cannot be built.
if(GISIM_GPU_STANDALONE)
  add_executable(gisim_kernels_info kernels_info_main.cpp)
  target_link_libraries(gisim_kernels_info PRIVATE gisim_kernels gisim_warnings)
  add_executable(gisim_calibrate_device calibrate_device_main.cpp)
  target_link_libraries(gisim_calibrate_device PRIVATE gisim_kernels gisim_warnings)
endif()
