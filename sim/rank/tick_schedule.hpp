#pragma once
// The scheduler-tick model's view of one rank (sim/rank/host_sharing.hpp explains the model): which
// ticks of its host's cores it holds. Pure arithmetic on the run's clock, so it is tested alone.

namespace gisim {

// Which ticks of its host's cores a rank holds. The host's i-th rank (in cell rank order) sits on
// core i mod cores, and takes every n-th tick of it, n the ranks on that core. Ticks start at time
// 0 on every core. Times in seconds on the run's clock (simulated).
struct TickSchedule {
  double tick_s = 0.0;  // 0: the host is not oversubscribed, or the model is off
  int cores = 1;
  int ranks_on_host = 1;
  int index_on_host = 0;

  bool active() const { return tick_s > 0; }
  int ranks_on_my_core() const { return (ranks_on_host - index_on_host % cores + cores - 1) / cores; }
  long tick_at(double t) const;
  bool holds_core_at(double t) const;
  // The start of the first tick this rank holds at or after t (t itself if it holds one then).
  double next_turn(double t) const;
  // The end of the tick under way at t.
  double tick_end(double t) const { return double(tick_at(t) + 1) * tick_s; }
};

}  // namespace gisim
