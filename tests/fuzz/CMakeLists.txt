# The loader fuzz harness (issue 14): a deterministic mutation corpus runner over the shipped inputs.
add_executable(gisim_fuzz_loaders fuzz_loaders.cpp mutation.cpp)
target_link_libraries(gisim_fuzz_loaders PRIVATE gisim_frontend gisim_warnings)
target_compile_definitions(gisim_fuzz_loaders PRIVATE GISIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                       GISIM_BINARY_DIR="${PROJECT_BINARY_DIR}")
# The CI run: the first 600 mutants, well under a minute even under ASan (the 10,000-mutant campaign is run by hand).
add_test(NAME fuzz_loaders:ci COMMAND gisim_fuzz_loaders --mutants 600)
set_tests_properties(fuzz_loaders:ci PROPERTIES TIMEOUT 60)
# Accepted mutants through `gisim validate` and a small `gisim run` (validate passes and run fails is a
# finding): a few dozen runs, so it is labelled slow; the campaign in the closing note ran 2,000.
add_test(NAME fuzz_loaders:run COMMAND gisim_fuzz_loaders --mutants 120 --first 600 --run $<TARGET_FILE:gisim>)
set_tests_properties(fuzz_loaders:run PROPERTIES TIMEOUT 600 LABELS slow)
