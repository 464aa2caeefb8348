#include "progress_display.hpp"

#include <cstdio>
#include <unistd.h>

namespace gisim {

ProgressDisplay::ProgressDisplay(std::string what)
    : what_(std::move(what)), terminal_(isatty(STDERR_FILENO) != 0), start_(std::chrono::steady_clock::now()) {}

void ProgressDisplay::update(std::size_t done, std::size_t total) {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double eta = done > 0 ? elapsed * double(total - done) / double(done) : 0.0;
  std::fprintf(stderr, "%s%s %zu/%zu done, %.1f s wall elapsed, about %.1f s wall left%s", terminal_ ? "\r" : "",
               what_.c_str(), done, total, elapsed, eta, terminal_ ? "   " : "\n");
  std::fflush(stderr);
}

void ProgressDisplay::note(const std::string& line) {
  std::fprintf(stderr, "%s%s: %s%s", terminal_ ? "\r\033[K" : "", what_.c_str(), line.c_str(), terminal_ ? "" : "\n");
  std::fflush(stderr);
}

void ProgressDisplay::finish() {
  if (terminal_) std::fprintf(stderr, "\n");
}

}  // namespace gisim
