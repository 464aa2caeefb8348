#include "rank/shaped_links.hpp"

#include <algorithm>

namespace gisim {

ShapedLinks::ShapedLinks(TokenBucket bucket, int world_ranks)
    : bucket_(bucket), sending_(std::size_t(world_ranks)), receiving_(std::size_t(world_ranks)) {}

double ShapedLinks::hold_s(int sender, int receiver, double now_s, std::int64_t bytes) {
  const double out = sending_.at(std::size_t(sender)).take(bucket_, now_s, bytes);
  const double in = receiving_.at(std::size_t(receiver)).take(bucket_, now_s, bytes);
  return std::max(out, in);
}

void ShapedLinks::sent(int sender, int receiver, int tag, double arrival_s) {
  in_flight_[{sender, receiver, tag}].push_back(arrival_s);
}

double ShapedLinks::received(int sender, int receiver, int tag) {
  const auto stream = in_flight_.find({sender, receiver, tag});
  if (stream == in_flight_.end()) return 0.0;
  const double arrival = stream->second.front();
  stream->second.pop_front();
  if (stream->second.empty()) in_flight_.erase(stream);
  return arrival;
}

}  // namespace gisim
