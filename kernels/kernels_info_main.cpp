// gisim_kernels_info [auto|cuda|cpu]: `gisim kernels-info` for the standalone GPU check
// (tests/gpu/CMakeLists.txt), where the gisim front end cannot be built. Exit 1 when "cuda" is unusable.
#include "kernels_info.hpp"

#include <cstdio>
#include <exception>
#include <iostream>

int main(int argc, char** argv) {
  try {
    gisim::kernels::print_kernels_info(argc > 1 ? argv[1] : "auto", std::cout);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gisim_kernels_info: %s\n", e.what());
    return 1;
  }
}
