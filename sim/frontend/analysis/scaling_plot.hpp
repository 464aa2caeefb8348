#pragma once
// The scaling analysis as a plot (SVG, no plotting library needed at run time): speedup against
// slave count on log-log axes, one line per photon count, with ideal linear speedup for reference.
#include "frontend/analysis/scaling_analysis.hpp"

#include <string>

namespace gisim {

std::string scaling_svg(const ScalingAnalysis& analysis, const std::string& title);

}  // namespace gisim
