#include "frontend/launch/run_status.hpp"

#include <cstdio>

namespace gisim {

double eta_wall_s(const LaunchStatus& s) {
  if (s.setup_wall_s < 0 || s.frames_done == 0) return -1.0;
  const double per_frame = (s.wall_s - s.setup_wall_s) / double(s.frames_done);
  return per_frame * double(s.frames_total - s.frames_done);
}

std::string status_line(const LaunchStatus& s) {
  const std::string label = s.label.empty() ? "" : s.label + ": ";
  char line[512];
  const double gib = double(s.memory_bytes) / (1024.0 * 1024.0 * 1024.0);
  if (s.cell < 0) {
    std::snprintf(line, sizeof line, "setting up the simulation: %.1f s wall, %.2f GiB resident", s.wall_s, gib);
    return label + line;
  }
  const double eta = eta_wall_s(s);
  char left[96] = "time left unknown until a frame finishes";
  if (eta >= 0) std::snprintf(left, sizeof left, "about %.0f s wall left (setup excluded)", eta);
  char clock[64] = "";
  if (s.simulated) std::snprintf(clock, sizeof clock, "simulated clock at %.6f s; ", s.simulated_s);
  std::snprintf(line, sizeof line,
                "cell %d/%zu (%d slaves x %lld photons): frame %d/%zu done, %zu/%zu frames in all; %s%.1f s wall "
                "(setup %.1f s); %.2f GiB resident; %s",
                s.cell + 1, s.cells_total, s.cell_machines, static_cast<long long>(s.cell_photons), s.cell_frames_done,
                s.cells_total ? s.frames_total / s.cells_total : 0, s.frames_done, s.frames_total, clock, s.wall_s,
                s.setup_wall_s, gib, left);
  return label + line;
}

}  // namespace gisim
