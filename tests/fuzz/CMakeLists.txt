# The loader fuzz harness (issue 14): a deterministic mutation corpus runner over the shipped inputs.
add_executable(gisim_fuzz_loaders fuzz_loaders.cpp fuzz_support.cpp mutation.cpp)
target_link_libraries(gisim_fuzz_loaders PRIVATE gisim_frontend gisim_warnings)
target_compile_definitions(gisim_fuzz_loaders PRIVATE GISIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                       GISIM_BINARY_DIR="${PROJECT_BINARY_DIR}")
# The CI run: the first 600 mutants, well under a minute even under ASan (the 10,000-mutant campaign is run by hand).
# Each entry has its own scratch folder: ctest -j runs them side by side, and a mutant written into a
# shared corpus was read half-written by the other entry's run (a fresh-clone CI run, 2026-12-15).
add_test(NAME fuzz_loaders:ci COMMAND gisim_fuzz_loaders --mutants 600 --scratch ${CMAKE_CURRENT_BINARY_DIR}/fuzz_scratch_ci)
set_tests_properties(fuzz_loaders:ci PROPERTIES TIMEOUT 60)
# Accepted mutants through `gisim validate` and a small `gisim run` (validate passes and run fails is a
# finding): a few dozen runs, so it is labelled slow; the campaign in the closing note ran 2,000.
add_test(NAME fuzz_loaders:run COMMAND gisim_fuzz_loaders --mutants 120 --first 600 --run $<TARGET_FILE:gisim>
         --scratch ${CMAKE_CURRENT_BINARY_DIR}/fuzz_scratch_run)
set_tests_properties(fuzz_loaders:run PROPERTIES TIMEOUT 600 LABELS slow)

# Every command under mutation: inputs mutated, outputs aimed at inputs, maps past this machine's
# memory, two runs into one folder. A short sample in the fast suite, a longer one labelled slow;
# a campaign of 10,000 is run by hand (gisim_fuzz_commands --mutants 10000).
add_executable(gisim_fuzz_commands fuzz_commands.cpp fuzz_support.cpp mutation.cpp)
target_link_libraries(gisim_fuzz_commands PRIVATE gisim_frontend gisim_warnings)
target_compile_definitions(gisim_fuzz_commands PRIVATE GISIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                        GISIM_BINARY_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(gisim_fuzz_commands gisim gisim_cycle_smpi)
add_test(NAME fuzz_commands:ci COMMAND gisim_fuzz_commands --gisim $<TARGET_FILE:gisim> --mutants 120
         --scratch ${CMAKE_CURRENT_BINARY_DIR}/fuzz_commands_ci)
set_tests_properties(fuzz_commands:ci PROPERTIES TIMEOUT 300)
add_test(NAME fuzz_commands:long COMMAND gisim_fuzz_commands --gisim $<TARGET_FILE:gisim> --mutants 1200 --first 120
         --scratch ${CMAKE_CURRENT_BINARY_DIR}/fuzz_commands_long)
set_tests_properties(fuzz_commands:long PROPERTIES TIMEOUT 1200 LABELS slow)
