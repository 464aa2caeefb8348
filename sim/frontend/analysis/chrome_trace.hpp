#pragma once
// The traced frames of one cell (`gisim run --trace`) as one file in the Chrome trace-event format
// (the JSON object form the Perfetto UI and chrome://tracing open), merged from every rank's
// fragment (common/trace_fragment.hpp): a track per rank; complete events for its compute, send,
// receive and idle time, with the frame and round; a flow per message from its send to its receive,
// with its bytes; counters of the bytes on each master-slave link and of each rank's held memory.
#include "common/trace_fragment.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace gisim {

struct ChromeTraceFacts {
  std::string clock;  // "simulated" (SMPI) or "wall" (MPICH), as frames.jsonl says
  std::string scenario, backend;
  int cell = 0, machines = 0;
  std::int64_t photons = 0;
  int frames = 0;  // traced: the cell's first `frames`
};

// Reads the fragments of ranks 0..ranks-1 from `directory`; throws std::runtime_error naming a
// fragment that is missing or unreadable.
std::vector<TraceFragment> read_trace_fragments(const std::string& directory, int ranks);

// The trace as JSON text. Timestamps are microseconds on the facts' clock from the master's start
// of the first traced frame; idle events fill the master's frame window around each rank's busy
// spans, so a rank's events of a frame add up to its breakdown in frames.jsonl.
std::string chrome_trace_json(const std::vector<TraceFragment>& fragments, const ChromeTraceFacts& facts);

}  // namespace gisim
