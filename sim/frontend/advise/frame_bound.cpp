#include "frontend/advise/frame_bound.hpp"

#include <algorithm>
#include <cstdio>

namespace gisim {

FrameBound frame_bound(const std::vector<FrameRecord>& frames, int bounce_limit) {
  FrameBound b;
  double frame = 0, master_link = 0, master_compute = 0, rounds = 0;
  std::vector<double> slave_compute, slave_link;
  for (const auto& f : frames) {
    if (f.rank_times.empty()) continue;
    frame += f.frame_s;
    rounds += f.rounds;
    master_link += f.rank_times[0].send_s + f.rank_times[0].receive_s;
    master_compute += f.rank_times[0].compute_s;
    slave_compute.resize(std::max(slave_compute.size(), f.rank_times.size() - 1), 0.0);
    slave_link.resize(slave_compute.size(), 0.0);
    for (std::size_t r = 1; r < f.rank_times.size(); ++r) {
      slave_compute[r - 1] += f.rank_times[r].compute_s;
      slave_link[r - 1] += f.rank_times[r].send_s + f.rank_times[r].receive_s;
    }
  }
  if (frame <= 0) return b;
  const double n = double(frames.size());
  const double busiest_compute =
      slave_compute.empty() ? 0 : *std::max_element(slave_compute.begin(), slave_compute.end());
  const double busiest_link = slave_link.empty() ? 0 : *std::max_element(slave_link.begin(), slave_link.end());
  const double mean_rounds = rounds / n;
  const std::string clock = frames.front().clock;
  struct Part {
    const char* kind;
    double time;
    std::string what;
  };
  const bool handing_off = mean_rounds > bounce_limit + 1;
  const Part parts[] = {
      {"master link", master_link, "in the master's sends and receives"},
      {"master compute", master_compute, "in the master's compute"},
      {"slave compute", busiest_compute, "in the busiest slave's compute"},
      {handing_off ? "hand-off rounds" : "slave links", busiest_link,
       "in the busiest slave's sends and receives, " + std::to_string(int(mean_rounds + 0.5)) + " rounds a frame"},
  };
  const Part* top = &parts[0];
  for (const Part& p : parts)
    if (p.time > top->time) top = &p;
  b.kind = top->kind;
  b.share = top->time / frame;
  char text[300];
  std::snprintf(text, sizeof text, "%s (%.0f %% of the %s frame %s)", top->kind, 100 * b.share, clock.c_str(),
                top->what.c_str());
  b.text = text;
  return b;
}

}  // namespace gisim
