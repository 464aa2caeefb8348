# Catch2 v2 tests, one ctest entry per TEST_CASE (catch_discover_tests).
include(Catch)

add_library(gisim_catch_main OBJECT catch_main.cpp)
target_link_libraries(gisim_catch_main PUBLIC Catch2::Catch2)

# Every entry must run something: an entry whose name matches no test case fails (NoTests, exit 2);
# a test case that checks nothing fails too (NoAssertions, set in catch_main.cpp).
set(GISIM_CATCH_ARGS --warn NoTests)

# gisim_test(<name> [HAS_SLOW] SOURCES <files...> LIBS <targets...>)
# HAS_SLOW: its test cases tagged [slow] get the ctest label "slow" (./test.sh leaves them out,
# ./test.sh --slow runs only them, ./test.sh --all and CI run everything).
function(gisim_test name)
  cmake_parse_arguments(T "HAS_SLOW" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES} $<TARGET_OBJECTS:gisim_catch_main>)
  target_link_libraries(${name} PRIVATE Catch2::Catch2 gisim_warnings ${T_LIBS})
  target_compile_definitions(${name} PRIVATE GISIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             GISIM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(T_HAS_SLOW)
    catch_discover_tests(${name} TEST_SPEC "~[slow]" TEST_PREFIX "${name}:" EXTRA_ARGS ${GISIM_CATCH_ARGS}
                         PROPERTIES TIMEOUT 600)
    catch_discover_tests(${name} TEST_SPEC "[slow]" TEST_PREFIX "${name}:" EXTRA_ARGS ${GISIM_CATCH_ARGS}
                         PROPERTIES TIMEOUT 1200 LABELS slow)
  else()
    catch_discover_tests(${name} TEST_PREFIX "${name}:" EXTRA_ARGS ${GISIM_CATCH_ARGS} PROPERTIES TIMEOUT 600)
  endif()
  set_property(GLOBAL APPEND PROPERTY GISIM_CATCH_TEST_EXECUTABLES ${name})
endfunction()

gisim_test(test_core_json SOURCES core/test_json_reader.cpp LIBS gisim_core)
gisim_test(test_core_rng_emission SOURCES core/test_rng_emission.cpp LIBS gisim_core)
gisim_test(test_core_lbvh SOURCES core/test_lbvh.cpp LIBS gisim_core)
gisim_test(test_core_bvh_traversal SOURCES core/test_bvh_traversal.cpp LIBS gisim_core)
# Built as the interleaved loops are (GISIM_NATIVE_LOOP_FLAGS), so that their AVX slab test is tested.
if(GISIM_NATIVE_LOOP_FLAGS)
  set_source_files_properties(core/test_bvh_traversal.cpp PROPERTIES COMPILE_OPTIONS "${GISIM_NATIVE_LOOP_FLAGS}")
endif()
gisim_test(test_core_bvh_interleaved SOURCES core/test_bvh_interleaved.cpp LIBS gisim_core)
gisim_test(test_core_bounce SOURCES core/test_bounce.cpp LIBS gisim_core)
gisim_test(test_core_scale_robustness SOURCES core/test_scale_robustness.cpp LIBS gisim_core)
gisim_test(test_core_photon_map SOURCES core/test_photon_map.cpp LIBS gisim_core)
gisim_test(test_core_image SOURCES core/test_image.cpp LIBS gisim_core)
gisim_test(test_core_wire_format SOURCES core/test_wire_format.cpp LIBS gisim_core)
gisim_test(test_core_density SOURCES core/test_density_estimates.cpp LIBS gisim_core)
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

# Tests that launch the frame-cycle programs themselves find them beside the test executable, as
# gisim does (sim/frontend/input/install_paths.hpp).
foreach(program gisim_cycle_smpi.so gisim_cycle_mpich gisim_pingpong_smpi.so gisim_pingpong_mpich)
  file(CREATE_LINK ${PROJECT_BINARY_DIR}/sim/${program} ${CMAKE_CURRENT_BINARY_DIR}/${program} SYMBOLIC)
endforeach()

add_library(gisim_sim_test_support STATIC sim/sim_test_support.cpp)
target_link_libraries(gisim_sim_test_support PUBLIC gisim_frontend)
target_compile_definitions(gisim_sim_test_support PRIVATE GISIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                          GISIM_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_include_directories(gisim_sim_test_support PUBLIC sim)

gisim_test(test_sim_worst_case SOURCES sim/test_worst_case_cycle.cpp LIBS gisim_sim_test_support)
gisim_test(test_sim_input SOURCES sim/test_scenario_input.cpp LIBS gisim_sim_test_support)
# Runs a shipped scenario through the gisim binary and compares with tests/golden/ (Catch2 checks).
add_library(gisim_shipped_scenario_check STATIC sim/shipped_scenario_check.cpp sim/analytic_accuracy_check.cpp)
target_link_libraries(gisim_shipped_scenario_check PUBLIC gisim_sim_test_support Catch2::Catch2 PRIVATE gisim_warnings)
gisim_test(test_sim_determinism HAS_SLOW SOURCES sim/test_determinism.cpp LIBS gisim_shipped_scenario_check)
gisim_test(test_sim_validate_equals_run SOURCES sim/test_validate_equals_run.cpp LIBS gisim_sim_test_support gisim_kernels)
gisim_test(test_sim_faults HAS_SLOW SOURCES sim/test_faults_and_interrupts.cpp LIBS gisim_sim_test_support)
add_dependencies(test_sim_faults gisim gisim_cycle_smpi)
gisim_test(test_sim_partition_message SOURCES sim/test_partition_message.cpp ../sim/common/partition_message.cpp LIBS gisim_core)
target_include_directories(test_sim_partition_message PRIVATE ${PROJECT_SOURCE_DIR}/sim)
gisim_test(test_sim_receive_buffer SOURCES sim/test_receive_buffer.cpp ../sim/rank/receive_buffer.cpp LIBS gisim_sim_test_support)
gisim_test(test_sim_shared_run_plan SOURCES sim/test_shared_run_plan.cpp ../sim/rank/shared_run_plan.cpp LIBS gisim_sim_test_support)
if(TARGET gisim_cycle_mpich)
  gisim_test(test_sim_mpich SOURCES sim/test_mpich.cpp LIBS gisim_sim_test_support)
  add_dependencies(test_sim_mpich gisim_cycle_mpich)
endif()
gisim_test(test_sim_progress_display SOURCES sim/test_progress_display.cpp LIBS gisim_frontend)
gisim_test(test_sim_command_line HAS_SLOW SOURCES sim/test_command_line.cpp LIBS gisim_sim_test_support)
target_compile_definitions(test_sim_command_line PRIVATE GISIM_PROJECT_VERSION="${PROJECT_VERSION}")
if(TARGET gisim_cycle_mpich)
  add_dependencies(test_sim_command_line gisim_cycle_mpich)
endif()
foreach(t test_sim_worst_case test_sim_input test_sim_determinism test_sim_command_line test_sim_validate_equals_run)
  add_dependencies(${t} gisim gisim_cycle_smpi)
endforeach()
gisim_test(test_docs SOURCES sim/test_docs.cpp LIBS gisim_shipped_scenario_check)
# Reads sim/ at run time: every include against the layer table (sim/README.md) fails.
gisim_test(test_sim_layering SOURCES sim/test_layering.cpp)
gisim_test(test_sim_advise_search SOURCES sim/test_advise_search.cpp LIBS gisim_frontend)
gisim_test(test_sim_advise_command HAS_SLOW SOURCES sim/test_advise_command.cpp LIBS gisim_sim_test_support)
add_dependencies(test_sim_advise_command gisim gisim_cycle_smpi)
gisim_test(test_sim_shipped_scenarios HAS_SLOW SOURCES sim/test_shipped_scenarios.cpp LIBS gisim_shipped_scenario_check)
# The design scenarios' entries come from scenarios/designs/*.json, listed here into
# design_scenarios.hpp: a file added or removed there re-runs CMake at the next build
# (CONFIGURE_DEPENDS), which rewrites the header, rebuilds the test and rediscovers its entries.
# A stem becomes part of two entry names, so it is held to letters, digits and '_'.
file(GLOB gisim_design_scenario_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/designs/*.json)
list(SORT gisim_design_scenario_files)
set(GISIM_DESIGN_SCENARIO_LIST "")
foreach(file IN LISTS gisim_design_scenario_files)
  get_filename_component(stem "${file}" NAME_WLE)
  if(NOT stem MATCHES "^[A-Za-z0-9_]+$")
    message(FATAL_ERROR "${file}: a design scenario's name may hold only letters, digits and '_' "
                        "(it becomes part of ctest entry names)")
  endif()
  string(APPEND GISIM_DESIGN_SCENARIO_LIST " X(${stem})")
endforeach()
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/design_scenarios.hpp
     CONTENT "#pragma once\n// Generated by tests/CMakeLists.txt from scenarios/designs/*.json: do not edit.\n\
#define GISIM_DESIGN_SCENARIOS(X)@GISIM_DESIGN_SCENARIO_LIST@\n" @ONLY)
target_include_directories(test_sim_shipped_scenarios PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
gisim_test(test_sim_accuracy HAS_SLOW SOURCES sim/test_accuracy.cpp LIBS gisim_sim_test_support)
add_dependencies(test_sim_accuracy gisim gisim_cycle_smpi)
add_dependencies(test_sim_shipped_scenarios gisim gisim_cycle_smpi)
gisim_test(test_sim_sampled_traffic HAS_SLOW SOURCES sim/test_sampled_traffic.cpp LIBS gisim_sim_test_support)
add_dependencies(test_sim_sampled_traffic gisim gisim_cycle_smpi)
gisim_test(test_sim_physical HAS_SLOW SOURCES sim/test_physical_cycle.cpp LIBS gisim_sim_test_support)
add_dependencies(test_sim_physical gisim_cycle_smpi)
if(TARGET gisim_cycle_mpich)
  add_dependencies(test_sim_physical gisim_cycle_mpich)
endif()
# Issue 11: what-if at large node counts.
gisim_test(test_sim_cluster_platforms SOURCES sim/test_cluster_platforms.cpp LIBS gisim_sim_test_support)
gisim_test(test_sim_smpi_options SOURCES sim/test_smpi_options.cpp LIBS gisim_sim_test_support)
gisim_test(test_sim_smpi_allocator SOURCES sim/test_smpi_allocator.cpp LIBS gisim_sim_test_support)
gisim_test(test_sim_scaling SOURCES sim/test_scaling_analysis.cpp LIBS gisim_sim_test_support)
gisim_test(test_sim_csv_table SOURCES sim/test_csv_table.cpp LIBS gisim_sim_test_support)
gisim_test(test_sim_chrome_trace SOURCES sim/test_chrome_trace.cpp LIBS gisim_frontend)
gisim_test(test_sim_sweep_table_names SOURCES sim/test_sweep_table_names.cpp LIBS gisim_sim_test_support)
gisim_test(test_sim_reference_docs SOURCES sim/test_reference_docs.cpp LIBS gisim_sim_test_support gisim_cli)
add_dependencies(test_sim_reference_docs gisim_reference_docs)
gisim_test(test_sim_shard_merge SOURCES sim/test_shard_merge.cpp LIBS gisim_sim_test_support)
gisim_test(test_sim_run_progress SOURCES sim/test_run_progress.cpp LIBS gisim_sim_test_support)
gisim_test(test_sim_output_safety SOURCES sim/test_output_safety.cpp LIBS gisim_sim_test_support)
gisim_test(test_sim_run_report SOURCES sim/test_run_report.cpp LIBS gisim_sim_test_support)
foreach(t test_sim_cluster_platforms test_sim_smpi_options test_sim_scaling test_sim_shard_merge test_sim_run_progress
          test_sim_output_safety test_sim_csv_table test_sim_sweep_table_names test_sim_run_report)
  add_dependencies(${t} gisim gisim_cycle_smpi)
endforeach()
gisim_test(test_sim_designs HAS_SLOW SOURCES sim/test_designs.cpp sim/test_design_conformance.cpp sim/test_replicated.cpp
           sim/test_moving_objects.cpp sim/design_run.cpp LIBS gisim_sim_test_support)
add_dependencies(test_sim_designs gisim gisim_cycle_smpi)
if(TARGET gisim_cycle_mpich)
  add_dependencies(test_sim_designs gisim_cycle_mpich)
endif()
gisim_test(test_core_partitioned_transport SOURCES core/test_partitioned_transport.cpp LIBS gisim_core)
# Issue 12: ranks sharing cores (the platforms' oversubscription block).
gisim_test(test_sim_oversubscription SOURCES sim/test_oversubscription.cpp ${PROJECT_SOURCE_DIR}/sim/rank/tick_schedule.cpp
           LIBS gisim_sim_test_support)
add_dependencies(test_sim_oversubscription gisim gisim_cycle_smpi)

# Kernels: CPU twins against core's reference functions (everywhere), and GPU kernel-vs-twin checks.
add_subdirectory(kernels)
add_subdirectory(fuzz)

# The harness checks itself: an entry that matches no test case must fail, and every test case
# Catch2 lists must be exactly one ctest entry (a ';' in a name once made entries that ran nothing).
add_test(NAME harness:an_entry_matching_no_test_case_fails
         COMMAND test_core_json "no test case has this name" ${GISIM_CATCH_ARGS})
set_tests_properties(harness:an_entry_matching_no_test_case_fails PROPERTIES WILL_FAIL TRUE)
get_property(gisim_catch_executables GLOBAL PROPERTY GISIM_CATCH_TEST_EXECUTABLES)
set(gisim_catch_executable_files)
foreach(t ${gisim_catch_executables})
  list(APPEND gisim_catch_executable_files "${t}=$<TARGET_FILE:${t}>")
endforeach()
add_test(NAME harness:ctest_runs_each_catch2_test_case_once
         COMMAND ${CMAKE_COMMAND} -DCTEST=${CMAKE_CTEST_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 "-DEXECUTABLES=${gisim_catch_executable_files}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_test_discovery.cmake)
# The installed gisim from another folder: the fast entry validates the default job and runs a
# 2 x 2-cell version of it; the slow one runs the default job itself (as ./run.sh does).
add_test(NAME install:the_installed_gisim_validates_the_default_job_and_runs_a_tiny_one_from_another_folder
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_check.sh ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/test_scratch/install_check quick)
add_test(NAME install:the_installed_gisim_runs_the_default_job_from_another_folder
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_check.sh ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/test_scratch/install_check_default_job default-job)
set_tests_properties(install:the_installed_gisim_runs_the_default_job_from_another_folder PROPERTIES LABELS slow)
# As a user who is not root, in an empty folder: a shipped scenario, validate, a tool and the Python
# package, and nothing written under the prefix; skipped (77) unless run as root, who can become one.
add_test(NAME install:a_user_not_root_runs_gisim_and_a_tool_and_the_python_package_writing_nothing_under_the_prefix
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_check.sh ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/test_scratch/install_check_user user)
set_tests_properties(install:a_user_not_root_runs_gisim_and_a_tool_and_the_python_package_writing_nothing_under_the_prefix
                     PROPERTIES SKIP_RETURN_CODE 77)
gisim_test(test_sim_network_calibration SOURCES sim/test_network_calibration.cpp LIBS gisim_sim_test_support)
add_dependencies(test_sim_network_calibration gisim gisim_pingpong_smpi)
gisim_test(test_sim_train_pacing SOURCES sim/test_train_pacing.cpp ${PROJECT_SOURCE_DIR}/sim/rank/train_pacing.cpp
           LIBS gisim_sim_test_support)
add_dependencies(test_sim_train_pacing gisim gisim_cycle_smpi)
gisim_test(test_sim_token_bucket SOURCES sim/test_token_bucket.cpp ${PROJECT_SOURCE_DIR}/sim/rank/shaped_links.cpp
           LIBS gisim_sim_test_support)
add_dependencies(test_sim_token_bucket gisim gisim_cycle_smpi gisim_pingpong_smpi)
add_test(NAME tools_testbed_arguments COMMAND bash ${PROJECT_SOURCE_DIR}/tests/tools/test_testbed_arguments.sh)
add_test(NAME tools_paper_held_out_floor COMMAND bash ${PROJECT_SOURCE_DIR}/tests/tools/test_paper_held_out_floor.sh)
add_test(NAME tools:fidelity_summary.py:the_goal_figures_of_a_known_table_and_of_the_committed_one
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/tools/test_fidelity_summary.sh)
add_test(NAME tools_fidelity_platforms COMMAND bash ${PROJECT_SOURCE_DIR}/tests/tools/test_fidelity_platforms.sh
                                        $<TARGET_FILE:gisim>)
# Every tool's command line (tests/tools/test_tool_command_line.sh): --help names each option and
# argument listed here (the tool's interface), an unknown option exits 64, and each Python module
# listed, hidden, gives the install message (exit 2), not a traceback. ARGS go before the unknown
# option for tools that would first say a required argument is missing.
function(gisim_tool_command_line tool options)
  cmake_parse_arguments(T "" "" "MODULES;ARGS" ${ARGN})
  string(REPLACE ";" " " modules "${T_MODULES}")
  string(REPLACE ";" " " args "${T_ARGS}")
  add_test(NAME tools:${tool}:command_line
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/tools/test_tool_command_line.sh ${tool} "${options}" "${modules}" "${args}")
endfunction()
gisim_tool_command_line(compare_designs.py "--gisim --grid --designs --out" MODULES matplotlib)
gisim_tool_command_line(scale_designs.py "--gisim --scenes --platforms --designs --slaves --photons --most-slaves --jobs --out"
                        MODULES matplotlib)
gisim_tool_command_line(plot_results.py "RESULT_DIR --out --no-report" MODULES matplotlib ARGS a)
gisim_tool_command_line(plot_advise.py "ADVISE_CSV --out" MODULES matplotlib ARGS a)
gisim_tool_command_line(speed_vs_accuracy.py "--gisim --out --quick --caustic-only --models-only --skip-models"
                        MODULES matplotlib)
gisim_tool_command_line(read_photon_map.py "MAP.hits" MODULES numpy ARGS x.hits)
gisim_tool_command_line(plot_paper_tables.py "RUN_DIR PAPER_DIR OUT_DIR TITLE" MODULES matplotlib ARGS a b c)
gisim_tool_command_line(plot_gigabit_vs_vm.py "VM_DIR GIGABIT_DIR PAPER_DIR OUT_DIR" MODULES matplotlib ARGS a b c d)
gisim_tool_command_line(plot_physical.py "RESULTS_DIR --worst-case --out" MODULES matplotlib ARGS a)
gisim_tool_command_line(plot_fidelity.py "CSV --out" MODULES matplotlib ARGS a)
gisim_tool_command_line(fidelity_summary.py "CSV --settings --slaves --since" ARGS a)
gisim_tool_command_line(paper_consistency.py "PAPER_DIR RUN_DIR OUT.md" ARGS a b c)
gisim_tool_command_line(paper_held_out_floor.py "PAPER_DIR OUT.md LABEL=RUN_DIR" MODULES numpy scipy ARGS a b)
gisim_tool_command_line(fidelity_check.py "--gisim --settings --slaves --photons --repeats --frames --warmup-frames \
--out --append --network-platform --oversubscription --device --testbed-bucket --ucx-protocols --reuse")
gisim_tool_command_line(calibrate_oversubscription.py "--gisim --csv --network-platform --slaves --fit-cycle --frames \
--warmup-frames --out --scheduler-tick --device" MODULES scipy)
gisim_tool_command_line(ab_real_runs.py "--a --b --repeats --photons --cycles --device --platform" ARGS --a x --b y)
gisim_tool_command_line(slurm_shards.sh "submit task merge SCENARIO GISIM")
gisim_tool_command_line(testbed.sh "up down run with mpich-args --name --bucket --ucx-protocol --dry-run")
gisim_tool_command_line(render_scenes.sh "GISIM")
gisim_tool_command_line(regenerate_results.sh "GISIM")
gisim_tool_command_line(regenerate_whatif.sh "--copy GISIM")
gisim_tool_command_line(bench_physical.sh "RUNS GISIM")
gisim_tool_command_line(bench_sweep.sh "RUNS GISIM")
gisim_tool_command_line(bench_scale.sh "--long GISIM BUILD STAGES")
gisim_tool_command_line(bench_advise.sh "--scenes --platforms --targets --slaves --photons --out GISIM")
add_test(NAME tools:bench_advise.sh:refuses_an_output_that_is_one_of_its_inputs
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/tools/test_bench_advise_refuses_its_inputs.sh)
gisim_tool_command_line(build.sh "release")
gisim_tool_command_line(check_format.sh "--fix")
gisim_tool_command_line(update_golden.sh "BUILD_DIR")
gisim_tool_command_line(sanitize_tests.sh "--sim")
gisim_tool_command_line(install_deps.sh "--bench --slurm")
# Real runs where they are cheap.
add_test(NAME tools:compare_designs.py:runs_the_tiny_grid_and_finds_gisim_or_says_where_it_looked
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/tools/test_compare_designs.sh $<TARGET_FILE:gisim>)
add_test(NAME tools:scale_designs.py:a_row_per_cell_with_its_runs_frame_and_speedup_and_the_optimum
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/tools/test_scale_designs.sh $<TARGET_FILE:gisim>)
add_test(NAME tools:bench_scale.sh:the_skeleton_with_the_modelled_compute_gives_gisims_simulated_frame_times
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/tools/test_bench_scale_modelled_skeleton.sh $<TARGET_FILE:gisim>
                 ${CMAKE_BINARY_DIR})
# report.html in headless Chromium (console errors, the table's rows against cells.csv, every image
# loaded), with and without matplotlib; skipped (77) where Chromium cannot start. Slow: two runs, the
# plots and two browser starts, about 10 s on the 2-core machine; CI (./test.sh --all) runs it.
add_test(NAME tools:plot_results.py:report_page_in_headless_chromium
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/tools/test_report_page.sh $<TARGET_FILE:gisim>)
set_tests_properties(tools:plot_results.py:report_page_in_headless_chromium
                     PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 LABELS slow)
# gisim run's one-line fallbacks when the plots cannot be drawn: no interpreter, no matplotlib, a
# hung interpreter stopped at GISIM_PLOT_TIMEOUT_S. Slow: three runs and a 2 s timeout, about 6 s.
add_test(NAME tools:plot_results.py:gisim_run_says_in_one_line_why_there_are_no_plots
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/tools/test_plot_fallbacks.sh $<TARGET_FILE:gisim>)
set_tests_properties(tools:plot_results.py:gisim_run_says_in_one_line_why_there_are_no_plots PROPERTIES LABELS slow)
add_test(NAME tools:slurm_shards.sh:submitted_tasks_and_merge_equal_an_unsharded_run
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/tools/test_slurm_shards.sh $<TARGET_FILE:gisim>)
add_test(NAME tools:read_photon_map.py:reads_a_map_gisim_wrote
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/tools/test_read_photon_map.sh $<TARGET_FILE:gisim>)
add_test(NAME tools:speed_vs_accuracy.py:caustic_focus_quick_study
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/tools/test_speed_vs_accuracy.sh $<TARGET_FILE:gisim>)
foreach(tool plot_paper_tables.py plot_gigabit_vs_vm.py plot_physical.py plot_fidelity.py paper_consistency.py)
  add_test(NAME tools:${tool}:runs_on_the_committed_results
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/tools/test_plot_tools.sh ${tool})
  set_tests_properties(tools:${tool}:runs_on_the_committed_results PROPERTIES LABELS slow)
endforeach()
# A real one-node Slurm cluster (munged, slurmctld, slurmd) running a 4-shard array and its merge;
# skipped (77, with the reason) where it cannot start: not root, or slurm-wlm and munge not installed.
add_test(NAME tools:slurm_shards.sh:a_real_one_node_cluster_runs_4_shards_and_merges_them
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/tools/test_slurm_cluster.sh $<TARGET_FILE:gisim>)
set_tests_properties(tools:slurm_shards.sh:a_real_one_node_cluster_runs_4_shards_and_merges_them
                     PROPERTIES LABELS slow SKIP_RETURN_CODE 77 TIMEOUT 300)
# Whole runs of the tools (2.5-3.7 s each on the 2-core machine): with the slow entries, so that the
# fast suite stays the edit loop; their command lines stay in it.
set_tests_properties(tools:slurm_shards.sh:submitted_tasks_and_merge_equal_an_unsharded_run
                     tools:speed_vs_accuracy.py:caustic_focus_quick_study PROPERTIES LABELS slow)
# gisim run --trace (trace.json against the trace-event schema and frames.jsonl) on both back ends,
# its timeline drawn by the plotting module, SimGrid's Paje trace read by pj_dump, and the refused
# --trace and tracing/filename values; skipped (77, with the reason) without python3-jsonschema,
# matplotlib or pajeng. The MPICH run, the plot and the Paje run (3-4 s each on the 2-core machine)
# are with the slow entries, as the tools' whole runs are.
foreach(mode smpi mpich timeline paje refusals)
  add_test(NAME trace:${mode}
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/trace/test_trace.sh $<TARGET_FILE:gisim> ${mode})
  set_tests_properties(trace:${mode} PROPERTIES SKIP_RETURN_CODE 77)
endforeach()
set_tests_properties(trace:mpich trace:timeline trace:paje PROPERTIES LABELS slow)
# The Python package (python/gisim) under pytest, run by Debian's interpreter (python3-pytest,
# python3-pandas; tools/install_deps.sh) against this build's gisim, from a scratch folder. Each
# takes 1.5-2 s; a file whose runs take longer is registered SLOW (label slow).
set(GISIM_TEST_PYTHON /usr/bin/python3 CACHE FILEPATH "the Python with pytest, numpy and pandas for the package's tests")
function(gisim_python_test name file)
  cmake_parse_arguments(T "SLOW" "" "" ${ARGN})
  file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/test_scratch/python)
  add_test(NAME python:gisim:${name}
           COMMAND ${CMAKE_COMMAND} -E env GISIM=$<TARGET_FILE:gisim> PYTHONDONTWRITEBYTECODE=1
                   ${GISIM_TEST_PYTHON} -m pytest -q -p no:cacheprovider --basetemp=${PROJECT_BINARY_DIR}/test_scratch/python/${name}
                   ${PROJECT_SOURCE_DIR}/python/tests/${file}
           WORKING_DIRECTORY ${PROJECT_BINARY_DIR}/test_scratch/python)
  if(T_SLOW)
    set_tests_properties(python:gisim:${name} PROPERTIES LABELS slow)
  endif()
endfunction()
gisim_python_test(reads_photon_maps_and_frame_records_and_finds_gisim test_formats.py)
gisim_python_test(runs_a_tiny_sweep_into_dataframes test_run.py)
gisim_python_test(reads_a_physical_map_and_queries_it test_physical.py)
gisim_python_test(advises_and_runs_the_chosen_scenario test_advise.py SLOW)
if(TARGET gisim_pingpong_mpich)
  add_test(NAME tools_testbed_live COMMAND bash ${PROJECT_SOURCE_DIR}/tests/tools/test_testbed_live.sh
                                           $<TARGET_FILE:gisim_pingpong_mpich>)
  # Slow: 15 s on a quiet machine, up to 75 s when MPI_Finalize hangs over UCX's TCP (the test then
  # waits out its 60 s mpiexec timeout); ./test.sh --all and CI still run it.
  set_tests_properties(tools_testbed_live PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120 LABELS slow)
endif()
