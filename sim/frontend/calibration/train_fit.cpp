#include "frontend/calibration/train_fit.hpp"

#include "frontend/calibration/segment_fit.hpp"
#include "json_reader.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace gisim {

namespace {

constexpr int kMaxGapSegments = 6;
// A gap measured as nothing (a train of two no longer than one message, within the noise of the
// medians) is left out: no message takes no time, and a relative fit would follow it to zero.
std::vector<GapSegment> fit_gaps(const PingPongMeasurement& m, double StreamSize::*gap, const char* key) {
  std::vector<double> x, y;
  std::vector<std::int64_t> bytes;
  for (const auto& s : m.streams)
    if (s.*gap > 0) x.push_back(double(s.bytes)), y.push_back(s.*gap), bytes.push_back(s.bytes);
  if (x.size() < std::size_t(kMinSizesPerSegment))
    throw InputError(m.file + ": streams: " + key + " is above 0 at " + std::to_string(x.size()) +
                     " sizes; a fit needs at least " + std::to_string(kMinSizesPerSegment));
  std::vector<GapSegment> out;
  for (const auto& [a, b] : best_segments(x, y, 0, x.size() - 1, kMaxGapSegments)) {
    const LineFit f = fit_line(x, y, a, b);
    // Each segment holds from the size after the previous segment's last (the first from its own).
    out.push_back({a == 0 ? bytes[a] : bytes[a - 1] + 1, f.intercept, f.slope});
  }
  return out;
}

std::string fixed(double x, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << x;
  return s.str();
}

double median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// One size's cell pair: a value in microseconds and its relative error against `measured`; none
// against a gap measured as nothing (left out of the fit too).
std::string value_and_error(double value_s, double measured_s, std::vector<double>& errors) {
  if (!(measured_s > 0)) return fixed(value_s * 1e6, 2) + " | (measured 0)";
  const double e = value_s / measured_s - 1;
  errors.push_back(std::abs(e));
  return fixed(value_s * 1e6, 2) + " | " + fixed(100 * e, 1) + "%";
}

void segments_table(std::ostringstream& r, const char* what, const std::vector<GapSegment>& segments) {
  r << "| " << what << " from (B) | intercept (us) | per byte (ns) |\n|---:|---:|---:|\n";
  for (const auto& s : segments)
    r << "| " << s.from_bytes << " | " << fixed(s.intercept_s * 1e6, 2) << " | " << fixed(s.seconds_per_byte * 1e9, 3)
      << " |\n";
  r << "\n";
}

// Relative errors of each fit against one direction's measured gaps, size by size.
struct ResidualErrors {
  std::vector<double> pingpong_second, stream_second, pingpong_later, stream_later;
};

ResidualErrors residual_table(std::ostringstream& r, const char* direction, const PingPongMeasurement& m,
                              const NetworkFit& pingpong, const TrainGaps& fitted, double StreamSize::*second,
                              double StreamSize::*later) {
  ResidualErrors e;
  r << "\n### Residuals per size, " << direction << " (wall clock, us)\n\n"
    << "| bytes | second: measured | ping-pong fit | error | stream fit | error | later: measured | ping-pong fit "
       "| error | stream fit | error |\n|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& s : m.streams) {
    const double pp = pingpong_fit_gap_s(pingpong, s.bytes);
    r << "| " << s.bytes << " | " << fixed(s.*second * 1e6, 2) << " | "
      << value_and_error(pp, s.*second, e.pingpong_second) << " | "
      << value_and_error(gap_s(fitted.second, s.bytes), s.*second, e.stream_second) << " | " << fixed(s.*later * 1e6, 2)
      << " | " << value_and_error(pp, s.*later, e.pingpong_later) << " | "
      << value_and_error(gap_s(fitted.later, s.bytes), s.*later, e.stream_later) << " |\n";
  }
  return e;
}

}  // namespace

TrainFit fit_trains(const PingPongMeasurement& m, const NetworkFit& pingpong) {
  if (m.streams.size() < std::size_t(kMinSizesPerSegment))
    throw InputError(m.file + ": streams: needs at least " + std::to_string(kMinSizesPerSegment) +
                     " message sizes to fit a train, has " + std::to_string(m.streams.size()));
  TrainFit t;
  t.one_way.second = fit_gaps(m, &StreamSize::second_gap_s, "second_gap_s");
  t.one_way.later = fit_gaps(m, &StreamSize::steady_gap_s, "steady_gap_s");
  t.both_ways.second = fit_gaps(m, &StreamSize::both_ways_second_gap_s, "both_ways_second_gap_s");
  t.both_ways.later = fit_gaps(m, &StreamSize::both_ways_steady_gap_s, "both_ways_steady_gap_s");
  for (std::size_t k = 0; k < pingpong.segments.size(); ++k)
    t.one_way.alone.push_back({pingpong.factors.latency[k].from_bytes,
                               pingpong.latency_s * pingpong.factors.latency[k].factor,
                               1.0 / (pingpong.bandwidth_Bps * pingpong.factors.bandwidth[k].factor)});
  t.both_ways.alone = t.one_way.alone;
  return t;
}

double pingpong_fit_gap_s(const NetworkFit& fit, std::int64_t bytes) { return bytes_time_s(fit, bytes); }

std::string train_fit_report_markdown(const TrainFit& trains, const NetworkFit& pingpong,
                                      const PingPongMeasurement& m) {
  std::ostringstream r;
  r << "## Streams: trains of " << m.stream_window << " back-to-back messages\n\n"
    << "Per size, windows of " << m.stream_window
    << " messages sent back to back after an idle pause, one way and both ways at once; gaps between "
       "arrivals at the receiver (wall clock, medians over the windows). The second message's gap is "
       "what a message that follows another on a busy link takes; the later ones' mean gap is the "
       "link in steady state. The platform paces a message behind another by the one-way gaps "
       "(`message_trains`); the ping-pong fit alone prices it at s / (B bw_factor(s)), its marginal "
       "time on a link the two share.\n\n";
  segments_table(r, "second gap, one way,", trains.one_way.second);
  segments_table(r, "later gaps, one way,", trains.one_way.later);
  segments_table(r, "second gap, both ways,", trains.both_ways.second);
  segments_table(r, "later gaps, both ways,", trains.both_ways.later);
  const ResidualErrors one_way =
      residual_table(r, "one way", m, pingpong, trains.one_way, &StreamSize::second_gap_s, &StreamSize::steady_gap_s);
  const ResidualErrors both_ways =
      residual_table(r, "both ways at once", m, pingpong, trains.both_ways, &StreamSize::both_ways_second_gap_s,
                     &StreamSize::both_ways_steady_gap_s);
  auto line = [&](const char* what, const std::vector<double>& pp, const std::vector<double>& st) {
    if (pp.empty() || st.empty()) return;
    r << "| " << what << " | " << fixed(100 * median_of(pp), 1) << "% | "
      << fixed(100 * *std::max_element(pp.begin(), pp.end()), 1) << "% | " << fixed(100 * median_of(st), 1) << "% | "
      << fixed(100 * *std::max_element(st.begin(), st.end()), 1) << "% |\n";
  };
  r << "\n| gaps | ping-pong fit: median abs. error | largest | stream fit: median abs. error | largest "
       "|\n|---|---:|---:|---:|---:|\n";
  line("second, one way", one_way.pingpong_second, one_way.stream_second);
  line("later, one way", one_way.pingpong_later, one_way.stream_later);
  line("second, both ways", both_ways.pingpong_second, both_ways.stream_second);
  line("later, both ways", both_ways.pingpong_later, both_ways.stream_later);
  return r.str();
}

}  // namespace gisim
