#pragma once
// What `device: "auto"` (or "cuda", "cpu") picks on this machine, and why: `gisim kernels-info`.
#include <ostream>
#include <string>

namespace gisim::kernels {

// Prints the CUDA probe and the choice for `device` ("auto", "cuda" or "cpu"). Throws
// std::invalid_argument for another name and BackendUnavailable when "cuda" is asked for and unusable.
void print_kernels_info(const std::string& device, std::ostream& out);

}  // namespace gisim::kernels
