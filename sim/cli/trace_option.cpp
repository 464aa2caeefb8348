#include "cli/commands.hpp"

#include <cstdlib>

namespace gisim::cli {

namespace {

// A whole number in [lo, hi], or nothing.
bool whole_number_in(const std::string& text, long long lo, long long hi, long long& out) {
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos || text.size() > 12) return false;
  out = std::atoll(text.c_str());
  return out >= lo && out <= hi;
}

}  // namespace

TracePlan trace_option(const std::vector<std::string>& values, std::size_t cells, int frames,
                       const std::string& traffic) {
  // A scenario file taken for the value (`gisim run --trace SCENARIO`) is named as such first.
  if (!values.empty() && values.front().find(".json") != std::string::npos)
    throw UsageError(
        "--trace \"" + values.front() +
        "\": expected CELL[:FRAMES], not the scenario; put --trace after the scenario, or write --trace=0");
  if (!traffic_uses_scene(traffic))
    throw UsageError("--trace: the scenario runs " + traffic +
                     " traffic, whose ranks measure no per-rank breakdown to trace; trace a physical or sampled "
                     "scenario");
  TracePlan plan;
  plan.cell = 0;
  plan.frames = frames;
  if (values.empty() || values.front().empty()) return plan;
  const std::string& text = values.front();
  const auto colon = text.find(':');
  const std::string cell_text = text.substr(0, colon);
  const std::string ranges = "CELL a whole number in 0.." + std::to_string(cells - 1) +
                             " (the scenario's cells, numbered as in frames.jsonl) and FRAMES in 1.." +
                             std::to_string(frames) + " (its first frames; default all)";
  long long cell = 0, traced = frames;
  if (!whole_number_in(cell_text, 0, (long long)cells - 1, cell) ||
      (colon != std::string::npos && !whole_number_in(text.substr(colon + 1), 1, frames, traced)))
    throw UsageError("--trace \"" + text + "\": expected CELL[:FRAMES], " + ranges);
  plan.cell = int(cell);
  plan.frames = int(traced);
  return plan;
}

}  // namespace gisim::cli
