#include "rank/compute_charge.hpp"

#include <algorithm>

#if defined(GISIM_SMPI)
#include <simgrid/actor.h>
#include <simgrid/engine.h>
#include <simgrid/host.h>
#include <smpi/smpi.h>
#endif

namespace gisim {

void charge_compute_seconds(double reference_seconds) {
#if defined(GISIM_SMPI)
  // smpi_execute_flops has no threshold below which work is dropped (smpi_execute has one).
  if (reference_seconds > 0.0) smpi_execute_flops(reference_seconds * kReferenceCoreFlops);
#else
  (void)reference_seconds;
#endif
}

void charge_compute_in_ticks(double reference_seconds, const TickSchedule& schedule) {
#if defined(GISIM_SMPI)
  const double core_flops = sg_host_get_speed(sg_host_self());
  double left_s = reference_seconds * kReferenceCoreFlops / core_flops;  // on one core of this host
  while (left_s > 0) {
    const double now = simgrid_get_clock();
    if (!schedule.holds_core_at(now)) {
      sg_actor_sleep_until(schedule.next_turn(now));
      continue;
    }
    const double run_s = std::min(left_s, schedule.tick_end(now) - now);
    smpi_execute_flops(run_s * core_flops);
    left_s -= run_s;
  }
#else
  (void)schedule;
  charge_compute_seconds(reference_seconds);
#endif
}

void pause_before_next_test(const TickSchedule& schedule) {
#if defined(GISIM_SMPI)
  // A spinner on its core sees a message within microseconds; 10 us keeps the simulation's events
  // per tick in the hundreds while costing nothing against millisecond ticks.
  constexpr double kOnCoreRetest_s = 1e-5;
  const double now = simgrid_get_clock();
  if (schedule.holds_core_at(now)) sg_actor_sleep_for(kOnCoreRetest_s);
  else sg_actor_sleep_until(schedule.next_turn(now));
#else
  (void)schedule;
#endif
}

}  // namespace gisim
