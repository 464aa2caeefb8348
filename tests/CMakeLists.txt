# Catch2 v2 tests, one ctest entry per TEST_CASE (catch_discover_tests).
include(Catch)

add_library(gisim_catch_main OBJECT catch_main.cpp)
target_link_libraries(gisim_catch_main PUBLIC Catch2::Catch2)

# gisim_test(<name> SOURCES <files...> LIBS <targets...>)
function(gisim_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES} $<TARGET_OBJECTS:gisim_catch_main>)
  target_link_libraries(${name} PRIVATE Catch2::Catch2 gisim_warnings ${T_LIBS})
  target_compile_definitions(${name} PRIVATE GISIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             GISIM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  catch_discover_tests(${name} TEST_PREFIX "${name}:" PROPERTIES TIMEOUT 600)
endfunction()

gisim_test(test_core_json SOURCES core/test_json_reader.cpp LIBS gisim_core)
gisim_test(test_core_rng_emission SOURCES core/test_rng_emission.cpp LIBS gisim_core)
gisim_test(test_core_lbvh SOURCES core/test_lbvh.cpp LIBS gisim_core)
gisim_test(test_core_bvh_traversal SOURCES core/test_bvh_traversal.cpp LIBS gisim_core)
gisim_test(test_core_bounce SOURCES core/test_bounce.cpp LIBS gisim_core)
gisim_test(test_core_photon_map SOURCES core/test_photon_map.cpp LIBS gisim_core)
gisim_test(test_core_image SOURCES core/test_image.cpp LIBS gisim_core)
gisim_test(test_core_wire_format SOURCES core/test_wire_format.cpp LIBS gisim_core)
add_subdirectory(bench)
if(GISIM_HAVE_CUDA)
  add_library(gisim_hd_device_check OBJECT core/hd_bodies_device_check.cu)
  target_link_libraries(gisim_hd_device_check PRIVATE gisim_core)
  target_compile_options(gisim_hd_device_check PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:--fmad=false>)
  set_target_properties(gisim_hd_device_check PROPERTIES CUDA_STANDARD 17)
endif()
gisim_test(test_core_kdtree SOURCES core/test_kdtree.cpp LIBS gisim_core)
gisim_test(test_core_scene_loader SOURCES core/test_scene_loader.cpp LIBS gisim_core)


# The GISIM_HD binning walk must compile as device code; object library only, nothing runs.
if(GISIM_HAVE_CUDA)
  add_library(kd_walk_device_compile OBJECT core/kd_walk_device_compile.cu)
  target_include_directories(kd_walk_device_compile PRIVATE ${PROJECT_SOURCE_DIR}/core)
  target_compile_options(kd_walk_device_compile PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:--fmad=false>)
endif()

add_library(gisim_sim_test_support STATIC sim/sim_test_support.cpp)
target_link_libraries(gisim_sim_test_support PUBLIC gisim_frontend)
target_compile_definitions(gisim_sim_test_support PRIVATE GISIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                          GISIM_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_include_directories(gisim_sim_test_support PUBLIC sim)

gisim_test(test_sim_worst_case SOURCES sim/test_worst_case_cycle.cpp LIBS gisim_sim_test_support)
gisim_test(test_sim_input SOURCES sim/test_scenario_input.cpp LIBS gisim_sim_test_support)
gisim_test(test_sim_determinism SOURCES sim/test_determinism.cpp LIBS gisim_sim_test_support)
if(TARGET gisim_cycle_mpich)
  gisim_test(test_sim_mpich SOURCES sim/test_mpich.cpp LIBS gisim_sim_test_support)
  add_dependencies(test_sim_mpich gisim_cycle_mpich)
endif()
foreach(t test_sim_worst_case test_sim_input test_sim_determinism)
  add_dependencies(${t} gisim gisim_cycle_smpi)
endforeach()
gisim_test(test_sim_shipped_scenarios SOURCES sim/test_shipped_scenarios.cpp LIBS gisim_sim_test_support)
add_dependencies(test_sim_shipped_scenarios gisim gisim_cycle_smpi)
gisim_test(test_sim_physical SOURCES sim/test_physical_cycle.cpp LIBS gisim_sim_test_support)
add_dependencies(test_sim_physical gisim_cycle_smpi)
if(TARGET gisim_cycle_mpich)
  add_dependencies(test_sim_physical gisim_cycle_mpich)
endif()
gisim_test(test_core_partitioned_transport SOURCES core/test_partitioned_transport.cpp LIBS gisim_core)

# Kernels: CPU twins against core's reference functions (everywhere), and GPU kernel-vs-twin checks.
add_subdirectory(kernels)
