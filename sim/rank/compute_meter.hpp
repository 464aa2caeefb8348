#pragma once
// Accounts one rank's compute time on the run's clock: under SMPI the modelled seconds are charged
// to the simulated host (and counted); under MPICH the real time the work took is counted. Every
// design charges through one (the worst case too), so an MPICH run reports compute time as well.
#include "rank/compute_charge.hpp"

#include <mpi.h>

namespace gisim {

class ComputeMeter {
 public:
  // Call before a piece of work; then account() with its modelled cost once the work is done
  // (the model's cost usually depends on counters the work produced).
  // Under SMPI the clock is not read: each MPI_Wtime is a call into the simulation kernel.
  void start() {
    if (!clock_is_simulated()) start_ = MPI_Wtime();
  }
  void account(double modelled_s) {
    if (clock_is_simulated()) {
      if (pending_) {
        pending_->add(modelled_s);
      } else {
        charge_compute_seconds(modelled_s);
      }
      total_s_ += modelled_s;
    } else {
      total_s_ += MPI_Wtime() - start_;
    }
  }
  double total_s() const { return total_s_; }
  void reset() { total_s_ = 0; }
  // Charges from now on go to `pending` (the rank's channel's), which runs them before its next MPI
  // call; until then each is charged at once.
  void charge_through(PendingCompute* pending) { pending_ = pending; }

 private:
  PendingCompute* pending_ = nullptr;
  double start_ = 0;
  double total_s_ = 0;
};

}  // namespace gisim
