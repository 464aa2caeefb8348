#pragma once
// Accounts one rank's compute time on the run's clock: under SMPI the modelled seconds are charged
// to the simulated host (and counted); under MPICH the real time the work took is counted. Every
// design charges through one (the worst case too), so an MPICH run reports compute time as well.
#include "rank/compute_charge.hpp"

namespace gisim {

class ComputeMeter {
 public:
  // Call before a piece of work; then account() with its modelled cost once the work is done
  // (the model's cost usually depends on counters the work produced).
  // Under SMPI the clock is not read: the work's modelled cost is what account() charges.
  void start() {
    if (!clock_is_simulated()) start_ = rank_clock_s();
  }
  void account(double modelled_s) {
    if (clock_is_simulated()) {
      if (pending_) {
        pending_->add_work(modelled_s);  // its span is recorded where it is charged
      } else {
        if (trace_) {
          const double start = RankTrace::now();
          trace_->span(SpanKind::Compute, start, start + modelled_s);
        }
        charge_compute_seconds(modelled_s);
      }
      total_s_ += modelled_s;
    } else {
      const double end = rank_clock_s();
      total_s_ += end - start_;
      if (trace_) trace_->span(SpanKind::Compute, start_, end);
    }
  }
  double total_s() const { return total_s_; }
  void reset() { total_s_ = 0; }
  // Charges from now on go to `pending` (the rank's channel's), which runs them before its next MPI
  // call; until then each is charged at once.
  void charge_through(PendingCompute* pending) { pending_ = pending; }
  // Compute spans from now on go to `trace` (none: nullptr); charges through the pending compute
  // record theirs there (Channel::set_trace).
  void set_trace(RankTrace* trace) { trace_ = trace; }

 private:
  PendingCompute* pending_ = nullptr;
  RankTrace* trace_ = nullptr;
  double start_ = 0;
  double total_s_ = 0;
};

}  // namespace gisim
