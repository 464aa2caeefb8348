#include "common/trace_fragment.hpp"

#include "common/write_failure.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace gisim {

namespace {

SpanKind span_kind_from(const std::string& name) {
  for (SpanKind k : {SpanKind::Compute, SpanKind::Send, SpanKind::Receive})
    if (name == span_kind_name(k)) return k;
  throw std::runtime_error("unknown span kind \"" + name + "\"");
}

}  // namespace

const char* span_kind_name(SpanKind kind) {
  switch (kind) {
    case SpanKind::Compute:
      return "compute";
    case SpanKind::Send:
      return "send";
    case SpanKind::Receive:
      return "receive";
  }
  return "?";
}

std::string trace_fragment_path(const std::string& directory, int rank) {
  return directory + "/rank" + std::to_string(rank) + ".jsonl";
}

// One JSON object a line, each with its "event": a fragment of a long frame stays streamable.
void write_trace_fragment(const TraceFragment& f, const std::string& path) {
  const std::string partial = path + ".partial";
  {
    std::ofstream out(partial);
    out << nlohmann::json{{"event", "rank"}, {"rank", f.rank}, {"role", f.role}}.dump() << "\n";
    for (const auto& w : f.frames)
      out << nlohmann::json{{"event", "frame"},
                            {"frame", w.frame},
                            {"window_start_s", w.window_start_s},
                            {"window_end_s", w.window_end_s},
                            {"memory_bytes_start", w.memory_bytes_start},
                            {"memory_bytes_end", w.memory_bytes_end}}
                 .dump()
          << "\n";
    for (const auto& s : f.spans)
      out << nlohmann::json{{"event", "span"},
                            {"kind", span_kind_name(s.kind)},
                            {"frame", s.frame},
                            {"start_s", s.start_s},
                            {"end_s", s.end_s}}
                 .dump()
          << "\n";
    for (const auto& m : f.messages)
      out << nlohmann::json{{"event", m.sent ? "sent" : "received"},
                            {"peer", m.peer},
                            {"tag", m.tag},
                            {"bytes", m.bytes},
                            {"frame", m.frame},
                            {"time_s", m.time_s}}
                 .dump()
          << "\n";
    for (const auto& r : f.rounds)
      out << nlohmann::json{{"event", "round"}, {"frame", r.frame}, {"round", r.round}, {"start_s", r.start_s}}.dump()
          << "\n";
    out.flush();
    if (!out) throw_write_failure(partial, "trace fragment");
  }
  if (std::rename(partial.c_str(), path.c_str()) != 0) throw std::runtime_error(path + ": cannot rename into place");
}

TraceFragment read_trace_fragment(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read the trace fragment");
  TraceFragment f;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    try {
      const auto j = nlohmann::json::parse(line);
      const std::string event = j.at("event").get<std::string>();
      if (event == "rank") {
        f.rank = j.at("rank").get<int>();
        f.role = j.at("role").get<std::string>();
      } else if (event == "frame") {
        f.frames.push_back({j.at("frame").get<int>(), j.at("window_start_s").get<double>(),
                            j.at("window_end_s").get<double>(), j.at("memory_bytes_start").get<std::uint64_t>(),
                            j.at("memory_bytes_end").get<std::uint64_t>()});
      } else if (event == "span") {
        f.spans.push_back({span_kind_from(j.at("kind").get<std::string>()), j.at("frame").get<int>(),
                           j.at("start_s").get<double>(), j.at("end_s").get<double>()});
      } else if (event == "sent" || event == "received") {
        f.messages.push_back({event == "sent", j.at("peer").get<int>(), j.at("tag").get<int>(),
                              j.at("bytes").get<std::uint64_t>(), j.at("frame").get<int>(),
                              j.at("time_s").get<double>()});
      } else if (event == "round") {
        f.rounds.push_back({j.at("frame").get<int>(), j.at("round").get<int>(), j.at("start_s").get<double>()});
      } else {
        throw std::runtime_error("unknown event \"" + event + "\"");
      }
    } catch (const std::exception& e) {
      throw std::runtime_error(path + ":" + std::to_string(number) + ": " + e.what());
    }
  }
  return f;
}

}  // namespace gisim
