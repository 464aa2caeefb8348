# gisim_core: the photon core. Plain C++17: no MPI, no SimGrid (design principle: core depends on
# GLM, Random123, and nlohmann-json and tinyobjloader for its input files only).
add_library(gisim_core STATIC
  json_reader.cpp
  kdtree.cpp
  scene_loader.cpp
  scene_motion.cpp
  emission.cpp
  lbvh.cpp
  bvh_interleaved.cpp
  bounce_interleaved.cpp
  bounce.cpp
  photon_map.cpp
  density_rule.cpp
  surface_disc.cpp
  analytic_irradiance.cpp
  image.cpp
  colour_bar.cpp
  wire_format.cpp
)
# Only the interleaved loops (GISIM_NATIVE_LOOPS in the top CMakeLists.txt): the whole core tuned so
# measured slower on tools/bench_physical.sh.
if(GISIM_NATIVE_LOOP_FLAGS)
  set_source_files_properties(bvh_interleaved.cpp bounce_interleaved.cpp PROPERTIES COMPILE_OPTIONS "${GISIM_NATIVE_LOOP_FLAGS}")
endif()
target_include_directories(gisim_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${RANDOM123_INCLUDE_DIR} ${GLM_INCLUDE_DIR})
# Wavefront OBJ meshes referenced by scene files (Debian libtinyobjloader-dev; float build).
find_package(tinyobjloader CONFIG REQUIRED)
target_link_libraries(gisim_core PUBLIC nlohmann_json::nlohmann_json PRIVATE gisim_warnings tinyobjloader::tinyobjloader)
