#include "frontend/analysis/chrome_trace.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <tuple>

namespace gisim {

namespace {

using Json = nlohmann::ordered_json;

// Chrome's process ids start at 1 in every viewer; a rank's track is its process.
int pid_of(int rank) { return rank + 1; }

std::string role_of(const TraceFragment& f) {
  if (!f.role.empty()) return f.role;
  return f.rank == 0 ? "master" : "slave " + std::to_string(f.rank);
}

// The round each instant of a frame belongs to: the rank's own rounds where its design marks them,
// else the master's (a slave of a master design answers the master's rounds). 0: before the first.
class RoundClock {
 public:
  RoundClock(const TraceFragment& own, const TraceFragment& master, int frame) {
    for (const TraceFragment* f : {&own, &master}) {
      for (const auto& r : f->rounds)
        if (r.frame == frame) starts_.push_back(r);
      if (!starts_.empty()) break;
    }
  }
  int at(double t) const {
    int round = 0;
    for (const auto& r : starts_)
      if (r.start_s <= t) round = r.round;
    return round;
  }
  // Round starts strictly inside (a, b): where an idle gap is split.
  std::vector<double> starts_within(double a, double b) const {
    std::vector<double> out;
    for (const auto& r : starts_)
      if (r.start_s > a && r.start_s < b) out.push_back(r.start_s);
    return out;
  }

 private:
  std::vector<TraceRound> starts_;
};

class TraceWriter {
 public:
  explicit TraceWriter(double origin_s) : origin_s_(origin_s) {}
  double us(double t) const { return (t - origin_s_) * 1e6; }
  void complete(const std::string& name, int rank, double start_s, double end_s, int frame, int round) {
    events_.push_back({{"name", name},
                       {"cat", name == "idle" ? "idle" : "busy"},
                       {"ph", "X"},
                       {"pid", pid_of(rank)},
                       {"tid", pid_of(rank)},
                       {"ts", us(start_s)},
                       {"dur", (end_s - start_s) * 1e6},
                       {"args", {{"frame", frame}, {"round", round}}}});
  }
  void counter(const std::string& name, int rank, double t, Json args) {
    events_.push_back({{"name", name}, {"ph", "C"}, {"pid", pid_of(rank)}, {"ts", us(t)}, {"args", std::move(args)}});
  }
  void flow(bool start, int id, int rank, double t, std::uint64_t bytes, int tag) {
    Json e = {{"name", "message"},
              {"cat", "message"},
              {"ph", start ? "s" : "f"},
              {"id", id},
              {"pid", pid_of(rank)},
              {"tid", pid_of(rank)},
              {"ts", us(t)},
              {"args", {{"bytes", bytes}, {"tag", tag}}}};
    if (!start) e["bp"] = "e";  // bound to the receive it lies in
    events_.push_back(std::move(e));
  }
  void name_track(const TraceFragment& f) {
    const int rank = f.rank;
    const std::string name = "rank " + std::to_string(rank) + ": " + role_of(f);
    events_.push_back({{"name", "process_name"}, {"ph", "M"}, {"pid", pid_of(rank)}, {"args", {{"name", name}}}});
    events_.push_back(
        {{"name", "process_sort_index"}, {"ph", "M"}, {"pid", pid_of(rank)}, {"args", {{"sort_index", rank}}}});
    events_.push_back({{"name", "thread_name"},
                       {"ph", "M"},
                       {"pid", pid_of(rank)},
                       {"tid", pid_of(rank)},
                       {"args", {{"name", role_of(f)}}}});
  }
  Json take() { return std::move(events_); }

 private:
  double origin_s_;
  Json events_ = Json::array();
};

// Idle: the master's window of the frame less the rank's busy spans, split where rounds begin.
void write_idle(TraceWriter& out, const TraceFragment& f, const TraceFrame& window, const RoundClock& rounds) {
  std::vector<std::pair<double, double>> busy;
  for (const auto& s : f.spans)
    if (s.frame == window.frame) busy.emplace_back(s.start_s, s.end_s);
  std::sort(busy.begin(), busy.end());
  auto gap = [&](double a, double b) {
    if (b <= a) return;
    double from = a;
    for (double cut : rounds.starts_within(a, b)) {
      out.complete("idle", f.rank, from, cut, window.frame, rounds.at(from));
      from = cut;
    }
    out.complete("idle", f.rank, from, b, window.frame, rounds.at(from));
  };
  double cursor = window.window_start_s;
  for (const auto& [start, end] : busy) {
    gap(cursor, std::min(start, window.window_end_s));
    cursor = std::max(cursor, std::min(end, window.window_end_s));
  }
  gap(cursor, window.window_end_s);
}

// Where a message's arrow ends on a track: just inside the send or receive it was counted in, so
// the viewer binds it to that span: a send where it began, a receive where the message arrived (its
// own reading, taken as the receive returned); its own reading where no span holds it.
double anchor_of(const TraceFragment& f, const TraceMessage& m) {
  const SpanKind kind = m.sent ? SpanKind::Send : SpanKind::Receive;
  const double slack = 1e-9 + 1e-12 * std::abs(m.time_s);  // a send is counted just after its span ends
  for (const auto& s : f.spans) {
    if (s.kind != kind || m.time_s < s.start_s || m.time_s > s.end_s + slack) continue;
    const double inside = 1e-3 * (s.end_s - s.start_s);
    return m.sent ? s.start_s + inside : std::min(m.time_s, s.end_s - inside);
  }
  return m.time_s;
}

// Pairs each sent message with its receive: the n-th of a (sender, receiver, tag) on both ends.
int write_flows(TraceWriter& out, const std::vector<TraceFragment>& fragments) {
  using Key = std::tuple<int, int, int, int>;  // sender, receiver, tag, n
  std::map<Key, std::pair<const TraceFragment*, const TraceMessage*>> sends;
  for (const auto& f : fragments) {
    std::map<std::pair<int, int>, int> seen;
    for (const auto& m : f.messages)
      if (m.sent) sends[{f.rank, m.peer, m.tag, seen[{m.peer, m.tag}]++}] = {&f, &m};
  }
  int flows = 0, unmatched = 0;
  for (const auto& f : fragments) {
    std::map<std::pair<int, int>, int> seen;
    for (const auto& m : f.messages) {
      if (m.sent) continue;
      const auto it = sends.find({m.peer, f.rank, m.tag, seen[{m.peer, m.tag}]++});
      if (it == sends.end()) {
        ++unmatched;
        continue;
      }
      const auto& [from, sent] = it->second;
      out.flow(true, flows, from->rank, anchor_of(*from, *sent), sent->bytes, sent->tag);
      out.flow(false, flows, f.rank, anchor_of(f, m), m.bytes, m.tag);
      ++flows;
      sends.erase(it);
    }
  }
  return unmatched + int(sends.size());
}

// The master's bytes with each slave since the frame began (frames.jsonl's link_bytes at its end).
void write_link_bytes(TraceWriter& out, const TraceFragment& master, int machines) {
  for (const auto& w : master.frames) {
    std::vector<std::uint64_t> bytes(std::size_t(machines) + 1, 0);
    auto sample = [&](double t) {
      Json args = Json::object();
      for (int s = 1; s <= machines; ++s) args["slave " + std::to_string(s)] = bytes[std::size_t(s)];
      out.counter("link bytes", 0, t, std::move(args));
    };
    sample(w.window_start_s);
    for (const auto& m : master.messages) {
      if (m.frame != w.frame || m.peer < 1 || m.peer > machines) continue;
      bytes[std::size_t(m.peer)] += m.bytes;
      sample(m.time_s);
    }
  }
}

}  // namespace

std::vector<TraceFragment> read_trace_fragments(const std::string& directory, int ranks) {
  std::vector<TraceFragment> out;
  for (int r = 0; r < ranks; ++r) {
    const std::string path = trace_fragment_path(directory, r);
    if (!std::filesystem::exists(path))
      throw std::runtime_error(path + ": rank " + std::to_string(r) + " wrote no trace");
    out.push_back(read_trace_fragment(path));
  }
  return out;
}

std::string chrome_trace_json(const std::vector<TraceFragment>& fragments, const ChromeTraceFacts& facts) {
  if (fragments.empty() || fragments.front().rank != 0) throw std::runtime_error("a trace needs the master's fragment");
  const TraceFragment& master = fragments.front();
  const double origin_s = master.frames.empty() ? 0.0 : master.frames.front().window_start_s;
  TraceWriter out(origin_s);
  for (const auto& f : fragments) {
    out.name_track(f);
    for (const auto& w : master.frames) {
      const RoundClock rounds(f, master, w.frame);
      for (const auto& s : f.spans)
        if (s.frame == w.frame)
          out.complete(span_kind_name(s.kind), f.rank, s.start_s, s.end_s, s.frame, rounds.at(s.start_s));
      write_idle(out, f, w, rounds);
    }
    for (const auto& w : f.frames) {
      out.counter("held memory", f.rank, w.window_start_s, {{"bytes", w.memory_bytes_start}});
      out.counter("held memory", f.rank, w.window_end_s, {{"bytes", w.memory_bytes_end}});
    }
  }
  const int unmatched = write_flows(out, fragments);
  write_link_bytes(out, master, facts.machines);

  Json trace;
  trace["traceEvents"] = out.take();
  trace["displayTimeUnit"] = "ms";
  Json other;
  other["clock"] = facts.clock;
  other["timestamps"] = "microseconds on the " + facts.clock +
                        " clock from the master's start of the first traced frame (origin_s on that clock)";
  other["origin_s"] = origin_s;
  if (facts.clock == "wall")
    other["wall_clock_note"] = "each rank reads its own host's clock: ranks on different hosts are not synchronised";
  other["scenario"] = facts.scenario;
  other["backend"] = facts.backend;
  other["cell"] = facts.cell;
  other["machines"] = facts.machines;
  other["photons"] = facts.photons;
  other["frames_traced"] = facts.frames;
  other["tracks"] = "one process per rank, pid = rank + 1";
  other["unmatched_messages"] = unmatched;
  trace["otherData"] = other;
  return trace.dump() + "\n";
}

}  // namespace gisim
