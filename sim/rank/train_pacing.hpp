#pragma once
// A rank's sends as trains on its link (common/train_gaps.hpp), on the simulated clock: a message
// asked to leave while the link still carries this rank's previous one (within the time that one
// takes alone) follows it in a train, and leaves no earlier than the measured gap after it. The
// network model then moves it as it moves any message, so an isolated message keeps the ping-pong's
// price and a following one arrives one measured gap after the one before. Under MPICH the real
// link does this itself: nothing is paced.
#include "common/train_gaps.hpp"

#include <cstdint>

namespace gisim {

class TrainPacing {
 public:
  void set_gaps(TrainGaps gaps) { gaps_ = std::move(gaps); }
  // Called before a message of `bytes` leaves: waits (holding no core) where it follows the
  // previous one in a train.
  void before_send(std::int64_t bytes);

  // The pacing rule alone, on a clock the caller gives: when a message of `bytes` asked to leave
  // at `now_s` leaves, and the state updated. before_send is this on SMPI's clock.
  double departure_s(double now_s, std::int64_t bytes);

 private:
  TrainGaps gaps_;
  bool sent_before_ = false;
  double last_departure_s_ = 0;
  std::int64_t last_bytes_ = 0;
  int last_position_ = 0;  // the previous message's place in its train (1: it began one)
};

}  // namespace gisim
