#include "common/train_gaps.hpp"

#include "json_reader.hpp"

namespace gisim {

namespace {

nlohmann::ordered_json segments_json(const std::vector<GapSegment>& segments) {
  nlohmann::ordered_json j = nlohmann::ordered_json::array();
  for (const auto& s : segments)
    j.push_back(
        {{"from_bytes", s.from_bytes}, {"intercept_s", s.intercept_s}, {"seconds_per_byte", s.seconds_per_byte}});
  return j;
}

std::vector<GapSegment> read_segments(const JsonObjectReader& block, const std::string& key) {
  std::vector<GapSegment> out;
  for (const auto& e : block.object_list(key)) {
    GapSegment s;
    s.from_bytes = e.integer("from_bytes", 0, std::int64_t(1) << 40);
    s.intercept_s = e.number("intercept_s", 0, 10);
    s.seconds_per_byte = e.number("seconds_per_byte", 0, 1);
    e.finish();
    if (!out.empty() && s.from_bytes <= out.back().from_bytes)
      block.fail(key, "entries must have strictly increasing from_bytes");
    out.push_back(s);
  }
  if (out.empty()) block.fail(key, "needs at least one {\"from_bytes\", \"intercept_s\", \"seconds_per_byte\"} entry");
  return out;
}

}  // namespace

double gap_s(const std::vector<GapSegment>& segments, std::int64_t bytes) {
  const GapSegment* current = nullptr;
  for (const auto& s : segments) {
    if (bytes < s.from_bytes) break;
    current = &s;
  }
  return current ? current->intercept_s + current->seconds_per_byte * double(bytes) : 0.0;
}

nlohmann::ordered_json train_gaps_json(const TrainGaps& gaps) {
  return {{"alone", segments_json(gaps.alone)},
          {"second_gap", segments_json(gaps.second)},
          {"later_gap", segments_json(gaps.later)}};
}

TrainGaps read_train_gaps(const JsonObjectReader& block) {
  TrainGaps g;
  g.alone = read_segments(block, "alone");
  g.second = read_segments(block, "second_gap");
  g.later = read_segments(block, "later_gap");
  return g;
}

}  // namespace gisim
