// Off a terminal the progress display writes a line every few seconds and the last one, not one
// line per cell (a 160-cell sweep in a CI log was 160 lines).
#include <catch2/catch.hpp>

#include "frontend/launch/progress_display.hpp"

#include <cstdio>
#include <string>
#include <vector>

namespace {

// What the display wrote to `f`, which this closes.
std::string read_back(std::FILE* f) {
  std::rewind(f);
  std::string text;
  for (int c; (c = std::fgetc(f)) != EOF;) text += char(c);
  std::fclose(f);
  return text;
}

std::string lines_written(double line_interval_s, std::size_t steps) {
  std::FILE* f = std::tmpfile();
  REQUIRE(f != nullptr);
  gisim::ProgressDisplay display("cells", f, line_interval_s);
  for (std::size_t i = 1; i <= steps; ++i) display.update(i, steps);
  display.finish();
  return read_back(f);
}

std::size_t count_lines(const std::string& text) {
  std::size_t n = 0;
  for (char c : text) n += c == '\n';
  return n;
}

}  // namespace

TEST_CASE("off a terminal a fast sweep writes only its last progress line") {
  const std::string text = lines_written(5.0, 160);
  CHECK(count_lines(text) == 1);
  CHECK(text.find("cells 160/160 done") == 0);
  CHECK(text.find("s wall elapsed") != std::string::npos);
}

TEST_CASE("off a terminal with no interval every step writes a line") {
  CHECK(count_lines(lines_written(0.0, 160)) == 160);
}

TEST_CASE("off a terminal status notes print the first at once and then one every few seconds") {
  std::FILE* f = std::tmpfile();
  REQUIRE(f != nullptr);
  gisim::ProgressDisplay display("gisim run x", f, 5.0);
  for (int frame = 1; frame <= 100; ++frame) display.note("frame " + std::to_string(frame) + "/100 done");
  const std::string text = read_back(f);
  CHECK(count_lines(text) == 1);
  CHECK(text == "gisim run x: frame 1/100 done\n");
}

namespace {

std::string notes_written(const std::vector<std::string>& notes, double line_interval_s) {
  std::FILE* f = std::tmpfile();
  REQUIRE(f != nullptr);
  gisim::ProgressDisplay display("gisim run x", f, line_interval_s);
  for (const auto& n : notes) display.note(n);
  display.finish();
  display.finish();
  return read_back(f);
}

}  // namespace

TEST_CASE("off a terminal the last status note ends the log once") {
  // Held back by the interval, the final state is written when the display finishes ...
  CHECK(notes_written({"frame 1/3 done", "frame 2/3 done", "frame 3/3 done"}, 5.0) ==
        "gisim run x: frame 1/3 done\ngisim run x: frame 3/3 done\n");
  // ... and a note equal to the last one written is never written again.
  CHECK(notes_written({"frame 3/3 done", "frame 3/3 done"}, 0.0) == "gisim run x: frame 3/3 done\n");
  CHECK(notes_written({"frame 3/3 done"}, 5.0) == "gisim run x: frame 3/3 done\n");
}
