#pragma once
// Charging modelled compute time to the simulated host (design principle 2).
// Under SMPI the seconds are turned into flops of the reference core and executed on the current
// host, so a slower host takes proportionally longer and shared cores are shared. Under MPICH
// nothing is charged: the program runs for real and its times are measured, not modelled.

namespace gisim {

// Speed, in flop/s, of the reference core on which every modelled cost is expressed. Platform
// generators give each host its speed relative to this reference.
constexpr double kReferenceCoreFlops = 1e9;

void charge_compute_seconds(double reference_seconds);

// One rank's modelled compute not yet charged. Charges that follow each other with no MPI call
// between them are charged as one: the host is busy for the same simulated time either way, but the
// simulation kernel runs one activity (and one switch to it and back) instead of several, which is
// most of its work per message in the worst-case cycle. Whoever makes an MPI call flushes first
// (sim/channel.cpp), so no message, receive or clock reading moves.
class PendingCompute {
 public:
  void add(double reference_seconds) { pending_s_ += reference_seconds; }
  void flush() {
    const double s = pending_s_;
    pending_s_ = 0;
    charge_compute_seconds(s);
  }

 private:
  double pending_s_ = 0;
};

// True when running inside SimGrid SMPI (simulated clock), false under MPICH (wall clock).
bool clock_is_simulated();

}  // namespace gisim
