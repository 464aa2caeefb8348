#pragma once
// What gisim prints about a running launch: how far it is (cells, frames, the simulated clock
// reached), how long it has run, what it holds in memory, and how long it has left.
#include "frontend/launch/launcher.hpp"

#include <string>

namespace gisim {

// Wall seconds left, assuming each remaining frame takes the mean wall time of the finished ones,
// measured from the end of the launch's setup (process start, platform, ranks), which a sweep pays
// once; negative while unknown (still in setup, or no frame finished yet).
double eta_wall_s(const LaunchStatus& status);

// One line, every figure with its clock and unit.
std::string status_line(const LaunchStatus& status);

}  // namespace gisim
