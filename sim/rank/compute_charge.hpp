#pragma once
// Charging modelled compute time to the simulated host (design principle 2).
// Under SMPI the seconds are turned into flops of the reference core and executed on the current
// host, so a slower host takes proportionally longer and shared cores are shared. Under MPICH
// nothing is charged: the program runs for real and its times are measured, not modelled.

#include "common/reference_core.hpp"
#include "rank/rank_clock.hpp"
#include "rank/rank_trace.hpp"
#include "rank/tick_schedule.hpp"

namespace gisim {

void charge_compute_seconds(double reference_seconds);

// The same work done only in the ticks this rank holds (TickSchedule): it runs at a full core's speed
// in each of its ticks and waits through the others.
void charge_compute_in_ticks(double reference_seconds, const TickSchedule& schedule);

// After a failed MPI test under the tick model: a rank that holds its core polls again a moment
// later; one that does not sees nothing before its next tick.
void pause_before_next_test(const TickSchedule& schedule);

// One rank's modelled compute not yet charged. Charges that follow each other with no MPI call
// between them are charged as one: the host is busy for the same simulated time either way, but the
// simulation kernel runs one activity (and one switch to it and back) instead of several, which is
// most of its work per message in the worst-case cycle. Whoever makes an MPI call flushes first
// (sim/rank/channel.cpp), so no message, receive or clock reading moves.
class PendingCompute {
 public:
  // Overheads of the channel's own calls (counted in their send and receive time).
  void add(double reference_seconds) { pending_s_ += reference_seconds; }
  // The rank's work, accounted by its compute meter (counted in its compute time).
  void add_work(double reference_seconds) {
    pending_s_ += reference_seconds;
    work_s_ += reference_seconds;
  }
  void flush() {
    const double s = pending_s_;
    pending_s_ = 0;
    // The work's span starts where it is charged and lasts what the meter counted: a host shared
    // by ticks takes longer, and that wait is idle time in the breakdown.
    if (trace_ != nullptr && work_s_ > 0) {
      const double start = RankTrace::now();
      trace_->span(SpanKind::Compute, start, start + work_s_);
    }
    work_s_ = 0;
    if (ticks_ != nullptr && ticks_->active()) charge_compute_in_ticks(s, *ticks_);
    else charge_compute_seconds(s);
  }
  // Compute spans of the work charged from now on go to `trace` (none: nullptr).
  void set_trace(RankTrace* trace) {
    trace_ = trace;
    work_s_ = 0;
  }
  // Charges from now on follow `ticks` (the rank's, owned by its channel) where it is active.
  void follow(const TickSchedule* ticks) { ticks_ = ticks; }

 private:
  double pending_s_ = 0;
  double work_s_ = 0;
  const TickSchedule* ticks_ = nullptr;
  RankTrace* trace_ = nullptr;
};

}  // namespace gisim
