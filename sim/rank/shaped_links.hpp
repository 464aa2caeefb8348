#pragma once
// Token-bucket shapers on every host's link (common/token_bucket.hpp), on the simulated clock: each
// rank's link has one bucket for what it sends and one for what it receives, as tc shapes both ends
// of a link. A message is held back by the longer of its sender's and its receiver's waits, and
// takes its bytes from both. What is held is the message, not its sender: an eager send returns at
// once and its bytes drain through the shaper while the sender goes on, so the sender records when
// the message may arrive and its receiver, once the network model has delivered it, waits until
// then. The table of every rank's buckets and messages in flight; rank/link_shaping.hpp is one
// rank's use of it.
#include "common/token_bucket.hpp"

#include <cstdint>
#include <deque>
#include <map>
#include <tuple>
#include <vector>

namespace gisim {

// The buckets of world ranks 0..n-1, the rule applied on a clock the caller gives.
class ShapedLinks {
 public:
  ShapedLinks(TokenBucket bucket, int world_ranks);
  // How long a message of `bytes` from `sender` to `receiver`, asked to leave at `now_s`, is held back.
  double hold_s(int sender, int receiver, double now_s, std::int64_t bytes);
  // The sender's record of a message with `tag`: the receiver may have it no earlier than
  // `arrival_s`. Messages of one sender, receiver and tag are received in the order sent (MPI's
  // non-overtaking rule), so each such stream is a queue.
  void sent(int sender, int receiver, int tag, double arrival_s);
  // The receiver's side: when the oldest such message may arrive (0 where none was recorded).
  double received(int sender, int receiver, int tag);
  const TokenBucket& bucket() const { return bucket_; }

 private:
  TokenBucket bucket_;
  std::vector<BucketState> sending_, receiving_;
  std::map<std::tuple<int, int, int>, std::deque<double>> in_flight_;  // only the streams that carry a message
};

}  // namespace gisim
