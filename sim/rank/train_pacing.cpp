#include "rank/train_pacing.hpp"

#include <algorithm>

#if defined(GISIM_SMPI)
#include <simgrid/actor.h>
#include <simgrid/engine.h>
#endif

namespace gisim {

double TrainPacing::departure_s(double now_s, std::int64_t bytes) {
  double leaves = now_s;
  int position = 1;
  if (sent_before_ && now_s < last_departure_s_ + gap_s(gaps_.alone, last_bytes_)) {
    position = last_position_ + 1;
    leaves = std::max(now_s, last_departure_s_ + gap_s(position == 2 ? gaps_.second : gaps_.later, last_bytes_));
  }
  sent_before_ = true;
  last_departure_s_ = leaves;
  last_bytes_ = bytes;
  last_position_ = position;
  return leaves;
}

void TrainPacing::before_send(std::int64_t bytes) {
#if defined(GISIM_SMPI)
  if (gaps_.empty()) return;
  const double now = simgrid_get_clock();
  const double leaves = departure_s(now, bytes);
  if (leaves > now) sg_actor_sleep_until(leaves);
#else
  (void)bytes;
#endif
}

}  // namespace gisim
