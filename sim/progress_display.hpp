#pragma once
// Progress of a sweep on stderr: an updating line on a terminal, one line per step otherwise.
// Times shown are wall-clock seconds.
#include <chrono>
#include <string>

namespace gisim {

class ProgressDisplay {
 public:
  explicit ProgressDisplay(std::string what);
  void update(std::size_t done, std::size_t total);
  void finish();
  // A free-form status line (a launch's progress inside a cell), shown like update()'s.
  void note(const std::string& line);

 private:
  std::string what_;
  bool terminal_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace gisim
