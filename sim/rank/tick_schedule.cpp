#include "rank/tick_schedule.hpp"

#include <cmath>

namespace gisim {

// A time a rank slept until (a tick's start, computed as k * tick_s) must fall in tick k, not k - 1:
// a millionth of a tick of tolerance.
long TickSchedule::tick_at(double t) const { return long(std::floor(t / tick_s + 1e-6)); }

bool TickSchedule::holds_core_at(double t) const {
  const long n = ranks_on_my_core();
  return n <= 1 || tick_at(t) % n == index_on_host / cores;
}

double TickSchedule::next_turn(double t) const {
  if (holds_core_at(t)) return t;
  const long n = ranks_on_my_core(), k = tick_at(t);
  const long ahead = ((index_on_host / cores - k) % n + n) % n;  // > 0: this tick is not ours
  return double(k + ahead) * tick_s;
}

}  // namespace gisim
