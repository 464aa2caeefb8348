# The MPI frame-cycle program, built twice from the same sources (design principle 9), and the
# gisim command-line front end.
set(GISIM_CYCLE_SOURCES
  channel.cpp
  documented_parameters.cpp
  partition_message.cpp
  photon_map_file.cpp
  physical_cycle.cpp
  receive_buffer.cpp
  compute_charge.cpp
  cycle_main.cpp
  designs/master_async.cpp
  designs/master_blocking.cpp
  designs/peer_exchange.cpp
  designs/peer_to_peer.cpp
  designs/replicated.cpp
  designs/image_space.cpp
  designs/leaf_motion.cpp
  designs/registry.cpp
  designs/worst_case.cpp
  frame_cycle.cpp
  frame_record.cpp
  host_sharing.cpp
  tick_schedule.cpp
  leaf_bouncer.cpp
  moving_spheres.cpp
  partition_handout.cpp
  run_plan.cpp
  sampled_cycle.cpp
  sampled_traffic.cpp
  slave_memory.cpp
  worst_case_traffic.cpp
)

# SMPI: a shared object that smpirun dlopens. SimGrid's smpi/ include directory must come before
# any other mpi.h, and smpi_helpers.h is force-included as smpicxx would.
pkg_get_variable(SIMGRID_INCLUDEDIR simgrid includedir)
add_library(gisim_cycle_smpi SHARED ${GISIM_CYCLE_SOURCES})
set_target_properties(gisim_cycle_smpi PROPERTIES PREFIX "" OUTPUT_NAME "gisim_cycle_smpi")
target_include_directories(gisim_cycle_smpi BEFORE PRIVATE ${SIMGRID_INCLUDEDIR}/smpi)
target_include_directories(gisim_cycle_smpi PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(gisim_cycle_smpi PRIVATE -include ${SIMGRID_INCLUDEDIR}/smpi/smpi_helpers.h)
target_compile_definitions(gisim_cycle_smpi PRIVATE GISIM_SMPI=1)
target_link_libraries(gisim_cycle_smpi PRIVATE gisim_core gisim_kernels PkgConfig::SIMGRID gisim_warnings)

# MPICH: the same program run for real with mpiexec.
if(MPI_CXX_FOUND)
  add_executable(gisim_cycle_mpich ${GISIM_CYCLE_SOURCES})
  target_include_directories(gisim_cycle_mpich PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(gisim_cycle_mpich PRIVATE gisim_core gisim_kernels MPI::MPI_CXX gisim_warnings)
  set(GISIM_HAVE_MPICH ON PARENT_SCOPE)
else()
  message(WARNING "gisim: MPI (MPICH) not found; the gisim_cycle_mpich executable is not built")
endif()

# The ping-pong behind `gisim calibrate-network`, built for MPICH (the measurement) and for SMPI
# (the same program re-run on the calibrated platform).
add_library(gisim_pingpong_smpi SHARED pingpong_main.cpp)
set_target_properties(gisim_pingpong_smpi PROPERTIES PREFIX "" OUTPUT_NAME "gisim_pingpong_smpi")
target_include_directories(gisim_pingpong_smpi BEFORE PRIVATE ${SIMGRID_INCLUDEDIR}/smpi)
target_compile_options(gisim_pingpong_smpi PRIVATE -include ${SIMGRID_INCLUDEDIR}/smpi/smpi_helpers.h)
target_compile_definitions(gisim_pingpong_smpi PRIVATE GISIM_SMPI=1)
target_link_libraries(gisim_pingpong_smpi PRIVATE gisim_core PkgConfig::SIMGRID gisim_warnings)
if(MPI_CXX_FOUND)
  add_executable(gisim_pingpong_mpich pingpong_main.cpp)
  target_link_libraries(gisim_pingpong_mpich PRIVATE gisim_core MPI::MPI_CXX gisim_warnings)
endif()

# The front end: scenario and platform handling, launching, summaries, calibration.
add_library(gisim_frontend STATIC
  accuracy.cpp
  accuracy_reference.cpp
  accuracy_spec.cpp
  map_products.cpp
  run_warnings.cpp
  whole_scene_map.cpp
  calibration.cpp
  cell_summary.cpp
  documented_parameters.cpp
  frame_record.cpp
  generated_docs.cpp
  install_paths.cpp
  grouped_launch.cpp
  launcher.cpp
  memory_estimate.cpp
  network_calibration.cpp
  output_guard.cpp
  output_lock.cpp
  paper_table.cpp
  pingpong_run.cpp
  photon_map_file.cpp
  platform_model.cpp
  process_tree.cpp
  progress_display.cpp
  result_folder.cpp
  run_plan.cpp
  run_status.cpp
  scaling_analysis.cpp
  scaling_plot.cpp
  scenario.cpp
  scenario_keys.cpp
  replication_keys.cpp
  scenario_run.cpp
  smpi_options.cpp
  sweep_shard.cpp
  slave_memory.cpp
  worst_case_traffic.cpp
)
target_include_directories(gisim_frontend PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gisim_frontend PUBLIC gisim_core gisim_device_model PRIVATE gisim_warnings PkgConfig::GSL)
add_dependencies(gisim_frontend gisim_cycle_smpi gisim_pingpong_smpi)
if(TARGET gisim_pingpong_mpich)
  add_dependencies(gisim_frontend gisim_pingpong_mpich)
endif()

add_executable(gisim
  gisim_main.cpp
  cli/calibrate_command.cpp
  cli/calibrate_network_command.cpp
  cli/device_commands.cpp
  cli/docs_command.cpp
  cli/map_commands.cpp
  cli/merge_command.cpp
  cli/platform_command.cpp
  cli/run_command.cpp
  cli/smpi_cfg_option.cpp
  cli/text_output.cpp
)
target_include_directories(gisim PRIVATE ${CLI11_INCLUDE_DIR})
target_link_libraries(gisim PRIVATE gisim_frontend gisim_kernels gisim_warnings)
target_compile_definitions(gisim PRIVATE GISIM_VERSION="${PROJECT_VERSION}")
