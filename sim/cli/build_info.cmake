# What `gisim --version` reports, fixed at configure time: the sources' commit and the versions of
# the libraries gisim was built against. Writes ${GISIM_BUILD_INFO_DIR}/build_info.hpp.
find_package(Git QUIET)
set(GISIM_COMMIT "unknown")  # outside a git clone (a release tarball)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=12 HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE commit OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE commit_status ERROR_QUIET)
  if(commit_status EQUAL 0 AND commit)
    set(GISIM_COMMIT "${commit}")
    # Configure again when HEAD moves (a commit, a checkout), so the commit never goes stale.
    execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --git-path HEAD --git-path packed-refs
                    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE git_files OUTPUT_STRIP_TRAILING_WHITESPACE)
    execute_process(COMMAND ${GIT_EXECUTABLE} symbolic-ref -q HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                    OUTPUT_VARIABLE branch OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    if(branch)
      execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --git-path ${branch} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                      OUTPUT_VARIABLE branch_file OUTPUT_STRIP_TRAILING_WHITESPACE)
      string(APPEND git_files "\n${branch_file}")
    endif()
    string(REPLACE "\n" ";" git_files "${git_files}")
    foreach(file ${git_files})
      get_filename_component(file "${file}" ABSOLUTE BASE_DIR ${PROJECT_SOURCE_DIR})
      if(EXISTS "${file}")
        set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${file}")
      endif()
    endforeach()
  endif()
endif()

set(GISIM_BUILD_TYPE "${CMAKE_BUILD_TYPE}")
if(NOT GISIM_BUILD_TYPE)
  set(GISIM_BUILD_TYPE "none")
endif()
set(GISIM_SIMGRID_VERSION "${SIMGRID_VERSION}")
set(GISIM_MPICH_VERSION "not built")  # no MPI found: no gisim_cycle_mpich
if(MPI_CXX_FOUND)
  set(GISIM_MPICH_VERSION "unknown (an MPI that is not MPICH)")
  find_file(GISIM_MPI_HEADER mpi.h PATHS ${MPI_CXX_INCLUDE_DIRS} ${MPI_CXX_HEADER_DIR} NO_DEFAULT_PATH)
  if(GISIM_MPI_HEADER)
    file(STRINGS "${GISIM_MPI_HEADER}" mpich_line REGEX "^#define MPICH_VERSION \"")
    if(mpich_line MATCHES "\"([^\"]+)\"")
      set(GISIM_MPICH_VERSION "${CMAKE_MATCH_1}")
    endif()
  endif()
endif()
set(GISIM_CUDA_VERSION "not built")  # nvcc absent, or GISIM_WITH_CUDA off
if(GISIM_HAVE_CUDA)
  set(GISIM_CUDA_VERSION "${CMAKE_CUDA_COMPILER_VERSION}")
endif()
configure_file(${CMAKE_CURRENT_LIST_DIR}/build_info.hpp.in ${GISIM_BUILD_INFO_DIR}/build_info.hpp @ONLY)
