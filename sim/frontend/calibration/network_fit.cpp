#include "frontend/calibration/network_fit.hpp"

#include "frontend/calibration/segment_fit.hpp"

#include "json_reader.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

namespace gisim {

namespace {

// A send that takes more than this share of the receiver's delay waited for the receiver.
constexpr double kBlockedShare = 0.5;
constexpr int kMaxSegmentsPerSide = 4;

// Each measured size must be above the one before it in `list`.
template <typename Sized>
void require_ascending(const JsonObjectReader& root, const char* key, const std::vector<Sized>& list,
                       std::int64_t bytes) {
  if (!list.empty() && bytes <= list.back().bytes)
    root.fail(key, "message sizes must be strictly ascending (" + std::to_string(bytes) + " after " +
                       std::to_string(list.back().bytes) + ")");
}

double factor_at(const std::vector<SizeFactor>& factors, std::int64_t bytes) {
  // SimGrid 3.32's lookup: the factor of the last entry whose bound the size reaches, else 1.
  double current = 1.0;
  for (const auto& f : factors) {
    if (bytes < f.from_bytes) return current;
    current = f.factor;
  }
  return current;
}

std::string fixed(double x, int digits) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(digits) << x;
  return s.str();
}

std::string general(double x) {
  std::ostringstream s;
  s << std::setprecision(4) << x;
  return s.str();
}

}  // namespace

PingPongMeasurement load_pingpong_measurement(const std::string& path) {
  const nlohmann::json doc = load_json_file(path);
  JsonObjectReader root(doc, path, "");
  PingPongMeasurement m;
  m.file = path;
  m.clock = root.choice("clock", {"wall", "simulated"});
  m.receiver_delay_s = root.number("receiver_delay_s", 1e-6, 10);
  m.send_overhead_s = root.number("send_overhead_s", 0, 1);
  m.pack_photon_s = root.number("pack_photon_s", 0, 1);
  m.unpack_photon_s = root.number("unpack_photon_s", 0, 1);
  const nlohmann::json& hosts = root.raw("hosts");
  if (!hosts.is_array() || hosts.size() != 2) root.fail("hosts", "must be a list of the two ranks' host names");
  for (const auto& h : hosts) m.hosts.push_back(h.is_string() ? h.get<std::string>() : h.dump());
  for (const auto& s : root.object_list("sizes")) {
    PingPongSize p;
    p.bytes = s.integer("bytes", 0, std::int64_t(1) << 31);
    p.round_trips = int(s.integer("round_trips", 1, 1 << 30));
    p.one_way_s = s.number("one_way_median_s", 1e-9, 1e3);
    p.one_way_q25_s = s.number("one_way_q25_s", 0, 1e3);
    p.one_way_q75_s = s.number("one_way_q75_s", 0, 1e3);
    p.late_receiver_send_s = s.number("late_receiver_send_s", 0, 1e3);
    s.finish();
    require_ascending(root, "sizes", m.sizes, p.bytes);
    m.sizes.push_back(p);
  }
  m.stream_window = int(root.integer_or("stream_window", 0, 0, 1 << 20));
  if (m.stream_window == 1) root.fail("stream_window", "a train needs at least 2 messages; allowed: 0 or 2 and more");
  if (m.stream_window > 0) {
    for (const auto& s : root.object_list("streams")) {
      StreamSize t;
      t.bytes = s.integer("bytes", 1, std::int64_t(1) << 31);
      t.windows = int(s.integer("windows", 1, 1 << 30));
      t.second_gap_s = s.number("second_gap_s", 0, 1e3);
      t.steady_gap_s = s.number("steady_gap_s", 0, 1e3);
      t.both_ways_second_gap_s = s.number("both_ways_second_gap_s", 0, 1e3);
      t.both_ways_steady_gap_s = s.number("both_ways_steady_gap_s", 0, 1e3);
      s.finish();
      require_ascending(root, "streams", m.streams, t.bytes);
      m.streams.push_back(t);
    }
  }
  if (const auto probe = root.optional_object("burst_probe")) {
    m.probe.message_bytes = probe->integer("message_bytes", 1, std::int64_t(1) << 31);
    m.probe.pause_s = probe->number("pause_s", 0, 10);
    m.probe.windows = int(probe->integer("windows", 1, 1 << 20));
    for (const auto& t : probe->object_list("trains")) {
      ProbeTrain train;
      train.messages = int(t.integer("messages", 1, 1 << 20));
      train.bytes = t.integer("bytes", 1, std::int64_t(1) << 40);
      train.time_s = t.number("time_s", 1e-9, 1e3);
      t.finish();
      if (!m.probe.trains.empty() && train.bytes <= m.probe.trains.back().bytes)
        probe->fail("trains", "train sizes must be strictly ascending");
      m.probe.trains.push_back(train);
    }
    probe->finish();
  }
  if (m.sizes.size() < 2 * kMinSizesPerSegment)
    root.fail("sizes", "needs at least " + std::to_string(2 * kMinSizesPerSegment) + " message sizes, has " +
                           std::to_string(m.sizes.size()));
  root.finish();
  return m;
}

NetworkFit fit_network(const PingPongMeasurement& m) {
  NetworkFit fit;
  const std::size_t n = m.sizes.size();
  std::vector<double> x(n), y(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = double(m.sizes[i].bytes), y[i] = m.sizes[i].one_way_s;

  // Eager/rendezvous switch: the first size from which every send waited for the late receiver.
  std::size_t first_blocked = n;
  while (first_blocked > 0 && m.sizes[first_blocked - 1].late_receiver_send_s > kBlockedShare * m.receiver_delay_s)
    --first_blocked;
  fit.eager_at_every_size = first_blocked == n;
  fit.eager_threshold_bytes = first_blocked == 0 ? 0 : m.sizes[first_blocked - 1].bytes;

  std::vector<std::pair<std::size_t, std::size_t>> ranges;
  if (first_blocked > 0) ranges = best_segments(x, y, 0, first_blocked - 1, kMaxSegmentsPerSide);
  if (first_blocked < n) {
    const auto above = best_segments(x, y, first_blocked, n - 1, kMaxSegmentsPerSide);
    ranges.insert(ranges.end(), above.begin(), above.end());
  }
  for (const auto& [a, b] : ranges) {
    const LineFit f = fit_line(x, y, a, b);
    fit.segments.push_back({m.sizes[a].bytes, m.sizes[b].bytes, f.intercept, f.slope});
  }
  // A flat segment (small sizes, where bytes cost nothing measurable) borrows the slope of the
  // nearest segment above it, so that every bandwidth factor is finite.
  for (std::size_t k = fit.segments.size(); k-- > 0;)
    if (fit.segments[k].seconds_per_byte <= 0) {
      double borrowed = 0;
      for (std::size_t j = k + 1; j < fit.segments.size() && borrowed <= 0; ++j)
        borrowed = fit.segments[j].seconds_per_byte;
      for (std::size_t j = k; j-- > 0 && borrowed <= 0;) borrowed = fit.segments[j].seconds_per_byte;
      if (borrowed <= 0)
        throw InputError(m.file +
                         ": sizes: the one-way time does not grow with message size anywhere; "
                         "measure a larger size (the ladder must reach the bandwidth-bound range)");
      fit.segments[k].seconds_per_byte = borrowed;
    }

  const double base_intercept = fit.segments.front().intercept_s;
  // The overhead is charged on both sides, at every size. A send's own time can overlap the wire
  // (on one machine the "wire" is the two CPUs), so the overhead is capped at 45% of the quickest
  // segment's fitted time at its first size: no segment then needs a negative latency.
  double quickest = std::numeric_limits<double>::infinity();
  for (const auto& s : fit.segments)
    quickest = std::min(quickest, s.intercept_s + s.seconds_per_byte * double(s.first_bytes));
  fit.message_overhead_s = std::min(m.send_overhead_s, 0.45 * quickest);
  fit.overhead_capped = fit.message_overhead_s < m.send_overhead_s;
  // L is the smallest positive segment latency, so every latency factor is >= 1 where it can be:
  // SimGrid bounds a flow's rate by its TCP window over twice the route latency (network/TCP-gamma,
  // 4 MiB) from the latency as written, and a large L (a first segment slowed by scheduling) would
  // cap the bandwidth of every size far below what was measured.
  fit.latency_s = std::numeric_limits<double>::infinity();
  for (const auto& s : fit.segments)
    if (s.intercept_s - 2 * fit.message_overhead_s > 0)
      fit.latency_s = std::min(fit.latency_s, s.intercept_s - 2 * fit.message_overhead_s);
  if (!std::isfinite(fit.latency_s))
    fit.latency_s = std::max(base_intercept - 2 * fit.message_overhead_s, 0.1 * quickest);
  fit.bandwidth_Bps = 1.0 / fit.segments.back().seconds_per_byte;
  for (std::size_t k = 0; k < fit.segments.size(); ++k) {
    const SizeSegment& s = fit.segments[k];
    const std::int64_t above = k == 0 ? 0 : fit.segments[k - 1].last_bytes + 1;
    fit.factors.latency.push_back(
        {above, std::max(1e-6, (s.intercept_s - 2 * fit.message_overhead_s) / fit.latency_s)});
    fit.factors.bandwidth.push_back({above, (1.0 / s.seconds_per_byte) / fit.bandwidth_Bps});
  }
  fit.element_cost_s = 0.5 * (m.pack_photon_s + m.unpack_photon_s);
  return fit;
}

double bytes_time_s(const NetworkFit& fit, std::int64_t bytes) {
  return double(bytes) / (fit.bandwidth_Bps * factor_at(fit.factors.bandwidth, bytes));
}

double predicted_one_way_s(const NetworkFit& fit, std::int64_t bytes) {
  return 2 * fit.message_overhead_s + fit.latency_s * factor_at(fit.factors.latency, bytes) + bytes_time_s(fit, bytes);
}

PlatformModel calibrated_platform(const NetworkFit& fit, const PingPongMeasurement& m, int nodes,
                                  const std::string& command, const std::string& file) {
  PlatformModel p;
  p.file = file;
  p.kind = "switched_cluster";
  p.description = "Calibrated by gisim calibrate-network from a ping-pong between " + m.hosts[0] + " and " +
                  m.hosts[1] + " (" + std::to_string(m.sizes.size()) + " sizes, " +
                  std::to_string(m.sizes.front().bytes) + " to " + std::to_string(m.sizes.back().bytes) +
                  " B, wall clock, medians). Every rank is its own host, at the speed of the reference core: "
                  "compute is priced by the device models.";
  const std::string measured = "measured: " + command;
  auto set = [&](const char* name, double value, const std::string& how) {
    p.parameters[name] = {value, "", measured + how};
  };
  set("nic_latency", fit.latency_s / 2, " (half the wire latency L, the smallest segment latency, one NIC each side)");
  set("nic_bandwidth", fit.bandwidth_Bps, " (the largest-size segment's bandwidth B)");
  set("switch_latency", 0.0, " (the whole path's latency is carried by the two NICs)");
  set("switch_bandwidth", fit.bandwidth_Bps * nodes,
      " (nodes x B: a 2-rank ping-pong cannot see fabric contention, so the fabric is taken as non-blocking)");
  set("eager_threshold", double(fit.eager_threshold_bytes) + 1,
      fit.eager_at_every_size ? " (every measured size returned before the receiver was ready: at least this)"
                              : " (one above the largest size whose send returned before the receiver was ready)");
  const std::string overhead_how =
      fit.overhead_capped
          ? " (median time of a 1-byte eager MPI_Send, capped at 45% of the smallest messages' one-way time)"
          : " (median time of a 1-byte eager MPI_Send)";
  set("master_message_overhead", fit.message_overhead_s, overhead_how);
  set("slave_message_overhead", fit.message_overhead_s, overhead_how);
  set("master_element_cost", fit.element_cost_s, " (mean of packing and unpacking one float-format photon)");
  set("slave_element_cost", fit.element_cost_s, " (mean of packing and unpacking one float-format photon)");
  for (const auto& spec : parameter_specs(p.kind)) p.parameters.at(spec.name).unit = spec.unit;
  p.homogeneous_slaves = nodes - 1;  // `nodes` counts the master too; a platform's nodes.count counts slaves
  p.homogeneous_speed = 1.0;
  p.nodes_origin =
      "measured: " + command +
      " (nodes.count = the hosts given, less the master; speed 1 = the reference core of the device models)";
  p.size_factors = fit.factors;
  p.size_factors.origin = measured + " (one factor per fitted segment, relative to L and B)";
  return p;
}

std::string network_fit_report_markdown(const NetworkFit& fit, const PingPongMeasurement& m,
                                        const std::vector<double>& simulated, const std::string& command) {
  std::ostringstream r;
  r << "# Network calibration (gisim calibrate-network)\n\n"
    << "Command: `" << command << "`  \nMeasurement: `" << m.file << "` (wall clock, ranks on " << m.hosts[0] << " and "
    << m.hosts[1] << ")\n\n"
    << "Model: one-way t(s) = 2 o + L lat_factor(s) + s / (B bw_factor(s))\n\n"
    << "| parameter | value |\n|---|---:|\n"
    << "| per-message overhead o (each side) | " << fixed(fit.message_overhead_s * 1e6, 2) << " us"
    << (fit.overhead_capped ? " (1-byte MPI_Send took " + fixed(m.send_overhead_s * 1e6, 2) + " us: capped)" : "")
    << " |\n"
    << "| wire latency L | " << fixed(fit.latency_s * 1e6, 2) << " us |\n"
    << "| bandwidth B (largest sizes) | " << fixed(fit.bandwidth_Bps / 1e6, 2) << " MB/s |\n"
    << "| eager/rendezvous switch | " << (fit.eager_at_every_size ? "eager at every size, up to " : "eager up to ")
    << fit.eager_threshold_bytes << " B |\n"
    << "| per-element cost (pack/unpack one photon) | " << fixed(fit.element_cost_s * 1e9, 1) << " ns |\n\n"
    << "## Segments\n\n| sizes (B) | intercept (us) | bandwidth (MB/s) | lat_factor | bw_factor "
       "|\n|---|---:|---:|---:|---:|\n";
  for (std::size_t k = 0; k < fit.segments.size(); ++k) {
    const auto& s = fit.segments[k];
    r << "| " << s.first_bytes << "-" << s.last_bytes << " | " << fixed(s.intercept_s * 1e6, 2) << " | "
      << fixed(1e-6 / s.seconds_per_byte, 2) << " | " << general(fit.factors.latency[k].factor) << " | "
      << general(fit.factors.bandwidth[k].factor) << " |\n";
  }
  r << "\n## Residuals per size (one-way, wall clock for measured, model and simulated)\n\n"
    << "| bytes | measured median (us) | quartiles (us) | model (us) | model error |"
    << (simulated.empty() ? "" : " simulated (us) | simulated error |") << "\n|---:|---:|---:|---:|---:|"
    << (simulated.empty() ? "" : "---:|---:|") << "\n";
  std::vector<double> errors;
  for (std::size_t i = 0; i < m.sizes.size(); ++i) {
    const auto& s = m.sizes[i];
    const double model = predicted_one_way_s(fit, s.bytes);
    errors.push_back(std::abs(model / s.one_way_s - 1));
    r << "| " << s.bytes << " | " << fixed(s.one_way_s * 1e6, 2) << " | " << fixed(s.one_way_q25_s * 1e6, 2) << "-"
      << fixed(s.one_way_q75_s * 1e6, 2) << " | " << fixed(model * 1e6, 2) << " | "
      << fixed(100 * (model / s.one_way_s - 1), 1) << "% |";
    if (!simulated.empty())
      r << " " << fixed(simulated[i] * 1e6, 2) << " | " << fixed(100 * (simulated[i] / s.one_way_s - 1), 1) << "% |";
    r << "\n";
  }
  std::sort(errors.begin(), errors.end());
  r << "\nModel: median |error| " << fixed(100 * errors[errors.size() / 2], 1) << "%, largest "
    << fixed(100 * errors.back(), 1) << "%.\n";
  return r.str();
}

std::vector<std::int64_t> default_size_ladder(std::int64_t largest) {
  std::vector<std::int64_t> out;
  for (double s = 1; std::int64_t(std::llround(s)) <= largest; s *= std::pow(2.0, 0.25)) {
    const std::int64_t b = std::llround(s);
    if (out.empty() || b > out.back()) out.push_back(b);
  }
  return out;
}

}  // namespace gisim
