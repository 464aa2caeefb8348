gisim_test(test_kernels_twin SOURCES test_kernels_twin.cpp LIBS gisim_kernels)
gisim_test(test_kernels_device_model SOURCES test_device_model.cpp LIBS gisim_kernels)

# GPU kernel-vs-twin checks: one ctest entry per area, LABEL gpu. Built everywhere (with or without
# CUDA); where no CUDA device is usable the binary exits 77 and ctest reports the test as skipped.
add_executable(test_kernels_gpu test_kernels_gpu.cpp)
target_link_libraries(test_kernels_gpu PRIVATE Catch2::Catch2 gisim_kernels gisim_warnings)
target_compile_definitions(test_kernels_gpu PRIVATE GISIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
foreach(area emission binning bounce lbvh link)
  add_test(NAME test_kernels_gpu:${area} COMMAND test_kernels_gpu "[${area}]" ${GISIM_CATCH_ARGS})
  set_tests_properties(test_kernels_gpu:${area} PROPERTIES LABELS gpu SKIP_RETURN_CODE 77 TIMEOUT 600)
endforeach()
