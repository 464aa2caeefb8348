#include "rank/compute_charge.hpp"

#include <algorithm>

#if defined(GISIM_SMPI)
#include <simgrid/actor.h>
#include <simgrid/engine.h>
#include <simgrid/host.h>
#include <smpi/smpi.h>
#include <simgrid/s4u/Host.hpp>
#endif

namespace gisim {

#if defined(GISIM_SMPI)
namespace {

// Runs `flops` on the calling rank's host. A rank alone on its host takes exactly flops / speed of
// simulated time (one core, nothing to share it with: gisim's platforms give hosts no speed
// profiles), so it sleeps that long: SimGrid 3.32 files every execution in its actor's list of
// activities and removes it with a scan of the whole list, which for a rank with thousands of
// posted receives (the async master) costs more than the rest of its simulation. A shared host
// executes, so that its ranks share its cores.
void run_flops(double flops) {
  const simgrid::s4u::Host* host = simgrid::s4u::Host::current();
  if (host->get_actor_count() == 1) sg_actor_sleep_for(flops / host->get_speed());
  else smpi_execute_flops(flops);  // no threshold below which work is dropped (smpi_execute has one)
}

}  // namespace
#endif

void charge_compute_seconds(double reference_seconds) {
#if defined(GISIM_SMPI)
  if (reference_seconds > 0.0) run_flops(reference_seconds * kReferenceCoreFlops);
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
    run_flops(run_s * core_flops);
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
