#pragma once
// One rank's recording of the traced frames (`gisim run --trace`): the spans its channel and
// compute meter measure for the per-rank breakdown, at the same clock readings, and the messages it
// sends and receives. Held by the frame loop only for a traced frame; the channel and the meter hold
// a null pointer otherwise, so a run without --trace reads no clock and records nothing more.
#include "common/trace_fragment.hpp"
#include "rank/rank_clock.hpp"

namespace gisim {

class RankTrace {
 public:
  explicit RankTrace(int rank) { fragment_.rank = rank; }

  // The clock the breakdown is measured on (compute_charge.hpp).
  static double now() { return rank_clock_s(); }

  // From the counters' reset to the frame's end: what the breakdown of frame `frame` counts.
  void begin_frame(int frame) { frame_ = frame; }
  void end_frame(const TraceFrame& window) { fragment_.frames.push_back(window); }

  void span(SpanKind kind, double start_s, double end_s) {
    if (end_s > start_s) fragment_.spans.push_back({kind, frame_, start_s, end_s});
  }
  void message(bool sent, int peer, int tag, std::uint64_t bytes, double time_s) {
    fragment_.messages.push_back({sent, peer, tag, bytes, frame_, time_s});
  }
  // What the rank is beyond master or slave (a design's own roles: "group master 2").
  void set_role(const std::string& role) { fragment_.role = role; }
  // Called by a design where its round `round` of the frame begins.
  void begin_round(int round) { fragment_.rounds.push_back({frame_, round, now()}); }

  const TraceFragment& fragment() const { return fragment_; }

 private:
  TraceFragment fragment_;
  int frame_ = 0;
};

}  // namespace gisim
