#include "common/token_bucket.hpp"

#include "json_reader.hpp"

#include <algorithm>

namespace gisim {

double BucketState::tokens(const TokenBucket& bucket, double now_s) const {
  if (!used_) return bucket.burst_bytes;
  return std::min(bucket.burst_bytes, tokens_ + bucket.rate_Bps * std::max(0.0, now_s - at_s_));
}

double BucketState::take(const TokenBucket& bucket, double now_s, std::int64_t bytes) {
  // A message still draining holds the shaper: this one starts behind its last byte.
  const double start = used_ ? std::max(now_s, at_s_) : now_s;
  const double available = tokens(bucket, start);
  const double s = double(bytes);
  // While bytes pass at the line's speed the bucket still fills at the rate: it runs dry only
  // after available * line / (line - R) bytes.
  const double net_drain_Bps = bucket.line_Bps - bucket.rate_Bps;
  const double at_line_bytes = available * bucket.line_Bps / net_drain_Bps;
  used_ = true;
  if (s <= at_line_bytes) {
    at_s_ = start + s / bucket.line_Bps;
    tokens_ = available - s * net_drain_Bps / bucket.line_Bps;
    return start - now_s;
  }
  at_s_ = start + available / net_drain_Bps + (s - at_line_bytes) / bucket.rate_Bps;
  tokens_ = 0.0;
  return std::max(start - now_s, at_s_ - s / bucket.line_Bps - now_s);
}

nlohmann::ordered_json token_bucket_json(const TokenBucket& bucket) {
  return {{"rate_bytes_per_s", bucket.rate_Bps},
          {"burst_bytes", bucket.burst_bytes},
          {"line_bytes_per_s", bucket.line_Bps}};
}

TokenBucket read_token_bucket(const JsonObjectReader& block) {
  TokenBucket b;
  b.rate_Bps = block.number("rate_bytes_per_s", 1e3, 1e12);
  b.burst_bytes = block.number("burst_bytes", 0, 1e10);
  b.line_Bps = block.number("line_bytes_per_s", 1e3, 1e13);
  if (!(b.line_Bps > b.rate_Bps))
    block.fail("line_bytes_per_s", "must be above rate_bytes_per_s (a shaper slows its link); allowed: above " +
                                       std::to_string(b.rate_Bps));
  return b;
}

}  // namespace gisim
