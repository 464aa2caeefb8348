#pragma once
// What one rank recorded of the traced frames of a cell (`gisim run --trace`), as it writes it and
// the front end reads it back to merge every rank's into one trace.json. Common, not rank: both
// programs read or write it. Times are seconds on the run's MPI clock (simulated under SMPI, wall
// under MPICH), the same readings the rank's per-frame breakdown (frame_record.hpp) is summed from.
#include <cstdint>
#include <string>
#include <vector>

namespace gisim {

// The three kinds of busy time of RankTime; the rest of a frame is idle.
enum class SpanKind { Compute, Send, Receive };
const char* span_kind_name(SpanKind kind);

struct TraceSpan {
  SpanKind kind = SpanKind::Compute;
  int frame = 0;
  double start_s = 0, end_s = 0;
};

// One point-to-point message as one end of it saw it: the n-th message of its (sender, receiver, tag)
// on either end is the same message, MPI keeping their order.
struct TraceMessage {
  bool sent = true;  // false: received
  int peer = 0;      // the receiver of a sent message, the sender of a received one
  int tag = 0;
  std::uint64_t bytes = 0;
  int frame = 0;
  double time_s = 0;
};

// A frame on this rank: from the counters' reset to the end barrier's exit, and the rank's own
// barrier-to-barrier window inside it (the master's is the frame time of frames.jsonl).
struct TraceFrame {
  int frame = 0;
  double window_start_s = 0, window_end_s = 0;
  std::uint64_t memory_bytes_start = 0, memory_bytes_end = 0;
};

struct TraceRound {
  int frame = 0;
  int round = 0;
  double start_s = 0;
};

struct TraceFragment {
  int rank = 0;
  std::string role;  // empty: "master" for rank 0, "slave N" for the others
  std::vector<TraceFrame> frames;
  std::vector<TraceSpan> spans;
  std::vector<TraceMessage> messages;
  std::vector<TraceRound> rounds;  // where the design says when its rounds begin
};

// Where rank `rank` writes its fragment in `directory`.
std::string trace_fragment_path(const std::string& directory, int rank);
void write_trace_fragment(const TraceFragment& fragment, const std::string& path);
// Throws std::runtime_error naming the file and line of anything it cannot read.
TraceFragment read_trace_fragment(const std::string& path);

}  // namespace gisim
