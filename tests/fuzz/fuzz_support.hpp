#pragma once
// What both fuzz harnesses need: whole files read and written as bytes, and a shell command run with
// its status and output.
#include <string>

namespace gisim::fuzz {

std::string read_all(const std::string& path);
void write_all(const std::string& path, const std::string& text);

struct Outcome {
  int exit_code = -1, signal = 0;  // exit_code -1: it did not exit (see signal)
  std::string output;              // stdout and stderr together
};
Outcome run_shell(const std::string& command);

}  // namespace gisim::fuzz
