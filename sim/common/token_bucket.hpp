#pragma once
// A token-bucket shaper on a link (Linux tc tbf, a cloud VM's burst allowance): tokens, one per
// byte, fill at `rate_Bps` up to `burst_bytes`; a byte leaves when it has a token. An idle link
// lets a burst through at the line's speed, a train of messages drains the bucket and then moves at
// the rate. The ping-pong alone cannot tell the two apart (it prices a steady state that depends on
// its own rhythm); `gisim calibrate-network`'s burst probe measures them
// (frontend/calibration/bucket_fit.hpp), and under SMPI each rank's sends are paced through its
// link's buckets (rank/link_shaping.hpp).
//
// The fluid rule, one bucket: a message of s bytes asked to leave at t finds tokens
// tau = min(b, tau0 + R (t - t0)). Bytes pass at the line's speed while tokens last, and the bucket
// keeps filling at R meanwhile, so the first tau line / (line - R) bytes pass at the line's speed
// and the rest at R. The network model moves the message at the line's speed, so it is held back
// by the difference: its last byte passes at t + tau / (line - R) + (s - tau line / (line - R)) / R,
// held back until that less s / line; the bucket is empty then. A message asked to leave while an
// earlier one still passes starts behind that one's last byte.
#include <nlohmann/json.hpp>

#include <cstdint>

namespace gisim {

class JsonObjectReader;

struct TokenBucket {
  double rate_Bps = 0;     // the rate tokens fill at (bytes per second); 0: no shaper
  double burst_bytes = 0;  // the bucket's size
  double line_Bps = 0;     // the speed a burst passes at (the link without its shaper)
  bool empty() const { return rate_Bps <= 0; }
};

class BucketState {
 public:
  // How long a message of `bytes` asked to leave at `now_s` is held back (the rule above), with the
  // state updated as if it left then.
  double take(const TokenBucket& bucket, double now_s, std::int64_t bytes);
  // The tokens at `now_s` (a bucket never used is full).
  double tokens(const TokenBucket& bucket, double now_s) const;

 private:
  bool used_ = false;
  double tokens_ = 0, at_s_ = 0;
};

// {"rate_bytes_per_s", "burst_bytes", "line_bytes_per_s"}
nlohmann::ordered_json token_bucket_json(const TokenBucket& bucket);
// Reads that form from `block` (rate 1e3-1e12 B/s, burst 0-1e10 B, line above the rate, at most
// 1e13 B/s); other keys of the block are the caller's to read.
TokenBucket read_token_bucket(const JsonObjectReader& block);

}  // namespace gisim
