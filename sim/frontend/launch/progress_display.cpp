#include "frontend/launch/progress_display.hpp"

#include <unistd.h>

namespace gisim {

ProgressDisplay::ProgressDisplay(std::string what, std::FILE* out, double line_interval_s)
    : what_(std::move(what)),
      out_(out),
      terminal_(isatty(fileno(out)) != 0),
      line_interval_s_(line_interval_s),
      start_(std::chrono::steady_clock::now()) {}

void ProgressDisplay::update(std::size_t done, std::size_t total) {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (!terminal_) {
    const bool last = done >= total;
    const bool due = last_line_s_ < 0 ? elapsed >= line_interval_s_ : elapsed - last_line_s_ >= line_interval_s_;
    if (!last && !due) return;
    last_line_s_ = elapsed;
  }
  const double eta = done > 0 ? elapsed * double(total - done) / double(done) : 0.0;
  std::fprintf(out_, "%s%s %zu/%zu done, %.1f s wall elapsed, about %.1f s wall left%s", terminal_ ? "\r" : "",
               what_.c_str(), done, total, elapsed, eta, terminal_ ? "   " : "\n");
  std::fflush(out_);
}

void ProgressDisplay::note(const std::string& line) {
  if (line == last_note_shown_) return;
  if (!terminal_) {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (last_note_s_ >= 0 && elapsed - last_note_s_ < line_interval_s_) {
      last_note_held_ = line;
      return;
    }
    last_note_s_ = elapsed;
  }
  last_note_held_.clear();
  last_note_shown_ = line;
  std::fprintf(out_, "%s%s: %s%s", terminal_ ? "\r\033[K" : "", what_.c_str(), line.c_str(), terminal_ ? "" : "\n");
  std::fflush(out_);
}

void ProgressDisplay::finish() {
  if (finished_) return;  // a display finished twice (a shard run, then its caller) ends once
  finished_ = true;
  if (terminal_) std::fprintf(out_, "\n");
  else if (!last_note_held_.empty() && last_note_held_ != last_note_shown_)
    std::fprintf(out_, "%s: %s\n", what_.c_str(), last_note_held_.c_str());
  std::fflush(out_);
}

}  // namespace gisim
