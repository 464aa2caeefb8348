# The MPI frame-cycle program, built twice from the same sources (design principle 9), and the
# gisim command-line front end.
set(GISIM_CYCLE_SOURCES
  rank/channel.cpp
  common/documented_parameters.cpp
  common/partition_message.cpp
  common/photon_map_file.cpp
  rank/designs/master_design.cpp
  rank/receive_buffer.cpp
  rank/compute_charge.cpp
  rank/cycle_main.cpp
  rank/designs/master_async.cpp
  rank/designs/master_blocking.cpp
  rank/designs/peer_exchange.cpp
  rank/designs/peer_to_peer.cpp
  rank/designs/replicated.cpp
  rank/designs/image_space.cpp
  rank/designs/leaf_motion.cpp
  rank/designs/registry.cpp
  rank/designs/worst_case.cpp
  rank/frame_cycle.cpp
  common/frame_record.cpp
  rank/host_sharing.cpp
  rank/tick_schedule.cpp
  rank/leaf_bouncer.cpp
  rank/moving_spheres.cpp
  rank/partition_handout.cpp
  common/run_plan.cpp
  rank/traffic/sampled_blocking_master.cpp
  rank/traffic/sampled_traffic.cpp
  common/slave_memory.cpp
  common/worst_case_traffic.cpp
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
add_library(gisim_pingpong_smpi SHARED rank/pingpong_main.cpp)
set_target_properties(gisim_pingpong_smpi PROPERTIES PREFIX "" OUTPUT_NAME "gisim_pingpong_smpi")
target_include_directories(gisim_pingpong_smpi BEFORE PRIVATE ${SIMGRID_INCLUDEDIR}/smpi)
target_compile_options(gisim_pingpong_smpi PRIVATE -include ${SIMGRID_INCLUDEDIR}/smpi/smpi_helpers.h)
target_compile_definitions(gisim_pingpong_smpi PRIVATE GISIM_SMPI=1)
target_link_libraries(gisim_pingpong_smpi PRIVATE gisim_core PkgConfig::SIMGRID gisim_warnings)
if(MPI_CXX_FOUND)
  add_executable(gisim_pingpong_mpich rank/pingpong_main.cpp)
  target_link_libraries(gisim_pingpong_mpich PRIVATE gisim_core MPI::MPI_CXX gisim_warnings)
endif()

# The front end: scenario and platform handling, launching, summaries, calibration.
add_library(gisim_frontend STATIC
  frontend/analysis/accuracy.cpp
  frontend/analysis/accuracy_reference.cpp
  frontend/input/accuracy_spec.cpp
  frontend/analysis/map_products.cpp
  frontend/analysis/run_warnings.cpp
  common/whole_scene_map.cpp
  frontend/calibration/paper_fit.cpp
  frontend/analysis/cell_summary.cpp
  frontend/analysis/csv_table.cpp
  common/documented_parameters.cpp
  common/frame_record.cpp
  frontend/analysis/generated_docs.cpp
  frontend/input/install_paths.cpp
  frontend/launch/grouped_launch.cpp
  frontend/launch/launcher.cpp
  frontend/input/memory_estimate.cpp
  frontend/calibration/network_fit.cpp
  frontend/input/output_guard.cpp
  frontend/launch/output_lock.cpp
  frontend/analysis/paper_table.cpp
  frontend/input/paper_table_file.cpp
  frontend/calibration/pingpong_run.cpp
  common/photon_map_file.cpp
  frontend/input/platform_model.cpp
  frontend/launch/process_tree.cpp
  frontend/launch/progress_display.cpp
  frontend/input/result_folder.cpp
  common/run_plan.cpp
  frontend/launch/run_status.cpp
  frontend/analysis/scaling_analysis.cpp
  frontend/analysis/scaling_plot.cpp
  frontend/input/scenario.cpp
  frontend/input/scenario_keys.cpp
  frontend/input/replication_keys.cpp
  frontend/launch/scenario_run.cpp
  frontend/input/smpi_options.cpp
  frontend/launch/sweep_shard.cpp
  common/slave_memory.cpp
  common/worst_case_traffic.cpp
)
target_include_directories(gisim_frontend PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gisim_frontend PUBLIC gisim_core gisim_device_model PRIVATE gisim_warnings PkgConfig::GSL)
add_dependencies(gisim_frontend gisim_cycle_smpi gisim_pingpong_smpi)
if(TARGET gisim_pingpong_mpich)
  add_dependencies(gisim_frontend gisim_pingpong_mpich)
endif()

# The subcommands as a library: gisim's main links them, and so does the test that walks their
# CLI11 tree against the man page and the completion script.
add_library(gisim_cli STATIC
  cli/bash_completion.cpp
  cli/calibrate_command.cpp
  cli/calibrate_network_command.cpp
  cli/cli_tree.cpp
  cli/command_list.cpp
  cli/device_commands.cpp
  cli/docs_command.cpp
  cli/man_page.cpp
  cli/map_commands.cpp
  cli/merge_command.cpp
  cli/platform_command.cpp
  cli/reference_commands.cpp
  cli/run_command.cpp
  cli/smpi_cfg_option.cpp
  cli/text_output.cpp
  cli/version_flag.cpp
)
set(GISIM_BUILD_INFO_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
include(cli/build_info.cmake)
target_include_directories(gisim_cli PUBLIC ${CLI11_INCLUDE_DIR} PRIVATE ${GISIM_BUILD_INFO_DIR})
target_link_libraries(gisim_cli PUBLIC gisim_frontend gisim_kernels PRIVATE gisim_warnings)

add_executable(gisim cli/gisim_main.cpp)
target_link_libraries(gisim PRIVATE gisim_cli gisim_warnings)

# The man page and the bash completion, made by the gisim just built from its own command-line
# definition, into the build tree's share/ (where an install takes them from).
set(GISIM_MAN_PAGE ${PROJECT_BINARY_DIR}/share/man/man1/gisim.1)
set(GISIM_BASH_COMPLETION ${PROJECT_BINARY_DIR}/share/bash-completion/completions/gisim)
add_custom_command(OUTPUT ${GISIM_MAN_PAGE} ${GISIM_BASH_COMPLETION}
                   COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/share/man/man1
                           ${PROJECT_BINARY_DIR}/share/bash-completion/completions
                   COMMAND sh -c "\"$1\" man-page > \"$2\" && \"$1\" completion bash > \"$3\"" sh
                           $<TARGET_FILE:gisim> ${GISIM_MAN_PAGE} ${GISIM_BASH_COMPLETION}
                   DEPENDS gisim VERBATIM COMMENT "gisim man page and bash completion")
add_custom_target(gisim_reference_docs ALL DEPENDS ${GISIM_MAN_PAGE} ${GISIM_BASH_COMPLETION})
install(FILES ${GISIM_MAN_PAGE} DESTINATION share/man/man1)
install(FILES ${GISIM_BASH_COMPLETION} DESTINATION share/bash-completion/completions)
