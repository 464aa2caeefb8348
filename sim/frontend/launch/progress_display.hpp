#pragma once
// Progress of a sweep on stderr: an updating line on a terminal; elsewhere (a log, a pipe, CI) a
// line at most every few seconds and the last one, not one per step. Times shown are wall-clock seconds.
#include <chrono>
#include <cstdio>
#include <string>

namespace gisim {

class ProgressDisplay {
 public:
  // `line_interval_s`: off a terminal, the least wall time between two lines (the last always prints).
  explicit ProgressDisplay(std::string what, std::FILE* out = stderr, double line_interval_s = 5.0);
  void update(std::size_t done, std::size_t total);
  // A free-form status line (a launch's progress inside a cell), shown like update()'s; off a
  // terminal the first at once (a sign of life), then at most one every `line_interval_s`. A line
  // equal to the last one shown is not shown again.
  void note(const std::string& line);
  // Ends the display: on a terminal, the updating line; off one, the last note if it was held back
  // by the interval (so a log ends on the final state), never a second copy of a line shown.
  void finish();

 private:
  std::string what_;
  std::FILE* out_;
  bool terminal_;
  double line_interval_s_;
  std::chrono::steady_clock::time_point start_;
  double last_line_s_ = -1.0;                     // elapsed wall seconds at the last line off a terminal; none yet
  double last_note_s_ = -1.0;                     // the same for note()
  std::string last_note_shown_, last_note_held_;  // the last note written, and one held back since
  bool finished_ = false;
};

}  // namespace gisim
