// The ping-pong behind `gisim calibrate-network`: two ranks, placed wherever the launcher puts
// them, measure on the wall clock what a message of each size costs. Built for MPICH (the real
// measurement) and for SMPI (the same program re-run on the calibrated platform, as SimGrid's
// calibration procedure does, to check the fit end to end).
//
// usage: gisim_pingpong OUT.json SIZES REPEATS [WINDOW [RATE BURST LINE]]
//   SIZES    comma-separated message sizes in bytes, ascending
//   REPEATS  round trips timed per size (fewer for large sizes: at most 64 MiB moved per size, at least 3)
//   WINDOW   messages per stream window (0: no streams; default 0)
//   RATE BURST LINE  under SMPI, a token-bucket shaper on both ranks' links (common/token_bucket.hpp:
//            bytes per second, bytes, bytes per second), as the frame cycle paces its sends
//
// It measures, per size: one-way time (half a round trip), and whether a send returns before the
// receiver has posted its receive (eager) or waits for it (rendezvous). With WINDOW, per size from
// kFirstStreamBytes on: trains of back-to-back messages after an idle pause, one way and both ways
// at once (as osu_bw and osu_bibw do), each timed to the receiver's acknowledgement: from trains of
// 1, 2 and WINDOW messages, the gap the second message adds (one that follows another on a busy
// link) and the mean gap of the later ones (the link in steady state); and the burst probe: trains
// of 1 to kProbeMaxMessages messages of kProbeMessageBytes one way, each after a pause long enough
// for a shaper's bucket to refill, whose times against their bytes show a token bucket's burst and
// rate (frontend/calibration/bucket_fit.hpp). Once: the time an eager
// send spends in MPI_Send (per-message software overhead) and rank 0's cost to pack and unpack one
// photon of the float wire format (per-element cost).
#include "photon.hpp"
#include "rank/link_shaping.hpp"
#include "wire_format.hpp"
#include "work_counters.hpp"

#include <mpi.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

constexpr int kTag = 7;
constexpr double kReceiverDelay_s = 0.004;  // a rendezvous send waits at least this long
constexpr std::size_t kBytesPerSize = std::size_t(64) << 20;
// Streams: fewer bytes per size than the ping-pong (every window moves WINDOW messages), and only
// from the sizes where a message's own bytes start to count against its latency.
constexpr std::size_t kStreamBytesPerSize = std::size_t(16) << 20;
constexpr std::size_t kFirstStreamBytes = 1024;
constexpr int kMaxStreamWindows = 7;
constexpr double kStreamSizeStep = 1.4;
// The burst probe: a pause that refills a bucket of up to 2.5 MB at 1 Gbit/s (250 KB at 100 Mbit/s),
// trains up to 4 MiB.
constexpr double kProbePause_s = 0.02;
constexpr std::size_t kProbeMessageBytes = 16384;
constexpr int kProbeMessages[] = {1, 2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64, 96, 128, 192, 256};
constexpr int kProbeWindows = 5;

// The shaper the simulated ping-pong paces each rank's sends through (none under MPICH or without
// RATE). One per rank: under SMPI both ranks share the process's globals (-no-privatize).
gisim::LinkShaping g_shaping[2];

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * double(v.size() - 1);
  const std::size_t i = std::size_t(pos);
  const double f = pos - double(i);
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

void pause_seconds(double s) {
  timespec t{time_t(s), long((s - double(time_t(s))) * 1e9)};
  nanosleep(&t, nullptr);
}

std::vector<std::size_t> parse_sizes(const std::string& text) {
  std::vector<std::size_t> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) out.push_back(std::size_t(std::stoull(item)));
  return out;
}

// Half of each timed round trip, rank 0's view.
std::vector<double> one_way_samples(int rank, std::vector<char>& buffer, std::size_t bytes, int repeats) {
  std::vector<double> samples;
  const int count = int(bytes);
  for (int i = -2; i < repeats; ++i) {  // two untimed warm-up trips
    if (rank == 0) {
      const double t0 = MPI_Wtime();
      g_shaping[0].before_send(count, 1, kTag);
      MPI_Send(buffer.data(), count, MPI_BYTE, 1, kTag, MPI_COMM_WORLD);
      MPI_Recv(buffer.data(), count, MPI_BYTE, 1, kTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      g_shaping[0].after_receive(1, kTag);
      if (i >= 0) samples.push_back(0.5 * (MPI_Wtime() - t0));
    } else {
      MPI_Recv(buffer.data(), count, MPI_BYTE, 0, kTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      g_shaping[1].after_receive(0, kTag);
      g_shaping[1].before_send(count, 0, kTag);
      MPI_Send(buffer.data(), count, MPI_BYTE, 0, kTag, MPI_COMM_WORLD);
    }
  }
  return samples;
}

// How long rank 0's send takes while rank 1 posts its receive only after a delay (median of 3).
double late_receiver_send_s(int rank, std::vector<char>& buffer, std::size_t bytes) {
  std::vector<double> samples;
  for (int i = 0; i < 3; ++i) {
    MPI_Barrier(MPI_COMM_WORLD);
    if (rank == 0) {
      const double t0 = MPI_Wtime();
      g_shaping[0].before_send(std::int64_t(bytes), 1, kTag);
      MPI_Send(buffer.data(), int(bytes), MPI_BYTE, 1, kTag, MPI_COMM_WORLD);
      samples.push_back(MPI_Wtime() - t0);
    } else {
      pause_seconds(kReceiverDelay_s);
      MPI_Recv(buffer.data(), int(bytes), MPI_BYTE, 0, kTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      g_shaping[1].after_receive(0, kTag);
    }
  }
  return rank == 0 ? median(samples) : 0.0;
}

// How long rank 0 waits, from the first send of a train of `messages` to the receiver's 1-byte
// acknowledgement of the last, after both ranks paused idle (the link drained and a shaper's bucket
// refilled). Rank 0 sends the train back to back with blocking sends, as the frame cycle does;
// rank 1 receives each with a blocking receive (both_ways: rank 1 sends its own train to rank 0 at
// the same time, both posting their sends first, and rank 0 also waits for its own receives). Timed
// on rank 0 alone, so the two ranks' clocks need not agree, and a rank kept from its core can only
// lengthen a train: the medians over the windows keep the undisturbed ones.
double train_s(int rank, std::vector<char>& out, std::vector<char>& in, std::size_t bytes, int messages, bool both_ways,
               double pause_s = kReceiverDelay_s) {
  const int count = int(bytes);
  char ack = 0;
  std::vector<MPI_Request> sends;
  MPI_Barrier(MPI_COMM_WORLD);
  pause_seconds(pause_s);
  const double t0 = MPI_Wtime();
  if (both_ways) {
    sends.resize(std::size_t(messages));
    for (auto& r : sends) MPI_Isend(out.data(), count, MPI_BYTE, 1 - rank, kTag, MPI_COMM_WORLD, &r);
  } else if (rank == 0) {
    for (int i = 0; i < messages; ++i) {
      g_shaping[0].before_send(count, 1, kTag);
      MPI_Send(out.data(), count, MPI_BYTE, 1, kTag, MPI_COMM_WORLD);
    }
  }
  if (both_ways || rank == 1)
    for (int i = 0; i < messages; ++i) {
      MPI_Recv(in.data(), count, MPI_BYTE, 1 - rank, kTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      if (!both_ways) g_shaping[1].after_receive(0, kTag);
    }
  if (!sends.empty()) MPI_Waitall(int(sends.size()), sends.data(), MPI_STATUSES_IGNORE);
  if (rank == 1) MPI_Send(&ack, 1, MPI_CHAR, 0, kTag + 2, MPI_COMM_WORLD);
  else MPI_Recv(&ack, 1, MPI_CHAR, 1, kTag + 2, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return MPI_Wtime() - t0;
}

// Per size, on rank 0: trains of 1, 2 and `window` messages, one way and both ways, median times over
// the windows; the second message's gap is T(2) - T(1), the later ones' mean gap
// (T(window) - T(2)) / (window - 2).
nlohmann::ordered_json stream_gaps(int rank, std::vector<char>& out, std::vector<char>& in, std::size_t bytes,
                                   int window) {
  const int windows = int(std::max<std::size_t>(
      3, std::min<std::size_t>(kMaxStreamWindows, kStreamBytesPerSize / (bytes * std::size_t(window)))));
  const int lengths[3] = {1, 2, window};
  std::vector<double> one_way[3], both_ways[3];
  for (int w = 0; w < windows; ++w)
    for (int k = 0; k < 3; ++k) {
      one_way[k].push_back(train_s(rank, out, in, bytes, lengths[k], false));
      both_ways[k].push_back(train_s(rank, out, in, bytes, lengths[k], true));
    }
  if (rank != 0) return {};
  auto gaps = [&](std::vector<double>* t) {
    const double t1 = median(t[0]), t2 = median(t[1]), tw = median(t[2]);
    return std::make_pair(std::max(0.0, t2 - t1),
                          window > 2 ? std::max(0.0, (tw - t2) / double(window - 2)) : std::max(0.0, t2 - t1));
  };
  const auto [second, later] = gaps(one_way);
  const auto [both_second, both_later] = gaps(both_ways);
  return {{"bytes", bytes},
          {"windows", windows},
          {"second_gap_s", second},
          {"steady_gap_s", later},
          {"both_ways_second_gap_s", both_second},
          {"both_ways_steady_gap_s", both_later}};
}

// The burst probe, on rank 0: per train length, the median time of kProbeWindows one-way trains of
// kProbeMessageBytes messages, each after kProbePause_s idle; and a 1-byte message's, the time a
// train's first byte and the acknowledgement take.
nlohmann::ordered_json burst_probe(int rank, std::vector<char>& out, std::vector<char>& in) {
  nlohmann::ordered_json trains = nlohmann::ordered_json::array();
  auto median_train = [&](std::size_t bytes, int messages) {
    std::vector<double> t;
    for (int w = 0; w < kProbeWindows; ++w) t.push_back(train_s(rank, out, in, bytes, messages, false, kProbePause_s));
    return median(t);
  };
  const double first = median_train(1, 1);
  if (rank == 0) trains.push_back({{"messages", 1}, {"bytes", 1}, {"time_s", first}});
  for (int messages : kProbeMessages) {
    const double t = median_train(kProbeMessageBytes, messages);
    if (rank == 0)
      trains.push_back({{"messages", messages}, {"bytes", kProbeMessageBytes * std::size_t(messages)}, {"time_s", t}});
  }
  if (rank != 0) return {};
  return {{"message_bytes", kProbeMessageBytes},
          {"pause_s", kProbePause_s},
          {"windows", kProbeWindows},
          {"trains", trains}};
}

// Time rank 0 spends inside MPI_Send for a 1-byte eager message (median over 200).
double eager_send_overhead_s(int rank, std::vector<char>& buffer) {
  constexpr int n = 200;
  std::vector<double> samples;
  MPI_Barrier(MPI_COMM_WORLD);
  for (int i = 0; i < n; ++i) {
    if (rank == 0) {
      const double t0 = MPI_Wtime();
      MPI_Send(buffer.data(), 1, MPI_BYTE, 1, kTag, MPI_COMM_WORLD);
      samples.push_back(MPI_Wtime() - t0);
      MPI_Recv(buffer.data(), 1, MPI_BYTE, 1, kTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    } else {
      MPI_Recv(buffer.data(), 1, MPI_BYTE, 0, kTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      MPI_Send(buffer.data(), 1, MPI_BYTE, 0, kTag, MPI_COMM_WORLD);
    }
  }
  return rank == 0 ? median(samples) : 0.0;
}

// Rank 0's wall seconds per photon to pack and to unpack the float wire format (median of 5 runs
// of 100,000 photons). Into buffers kept across the runs after one unmeasured pass, as the frame
// cycle packs and unpacks into buffers it keeps: a fresh vector per run paid its growth and the
// first touch of its pages (mean of pack and unpack on localhost: 178 ns per photon measured so on
// 2026-12-15, 6.0 ns kept on 2026-12-21; results/fidelity/README.md).
std::pair<double, double> element_costs_s() {
  constexpr std::size_t n = 100000;
  std::vector<gisim::Photon> photons(n);
  for (std::size_t i = 0; i < n; ++i) {
    photons[i].id = std::uint32_t(i);
    photons[i].direction = {0.f, 0.f, 1.f};
    photons[i].power = {1.f, 1.f, 1.f};
  }
  std::vector<double> pack, unpack;
  gisim::WorkCounters counters;
  std::vector<std::uint8_t> wire;
  std::vector<gisim::Photon> back;
  for (int r = -1; r < 5; ++r) {
    wire.clear();
    back.clear();
    const double t0 = MPI_Wtime();
    gisim::pack_photons(photons.data(), n, gisim::WireFormat::Float, wire, counters);
    const double t1 = MPI_Wtime();
    gisim::unpack_photons(wire.data(), wire.size(), gisim::WireFormat::Float, back, counters);
    const double t2 = MPI_Wtime();
    if (r < 0) continue;  // the pass that sizes the buffers
    pack.push_back((t1 - t0) / double(n));
    unpack.push_back((t2 - t1) / double(n));
  }
  return {median(pack), median(unpack)};
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0, ranks = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  if ((argc != 4 && argc != 5 && argc != 8) || ranks != 2 || (argc >= 5 && std::atoi(argv[4]) == 1)) {
    if (rank == 0)
      std::fprintf(stderr,
                   "usage: mpiexec -n 2 gisim_pingpong OUT.json SIZES REPEATS [WINDOW: 0 or >= 2 [RATE BURST LINE]]\n");
    MPI_Finalize();
    return 2;
  }
  const std::string out_path = argv[1];
  const std::vector<std::size_t> sizes = parse_sizes(argv[2]);
  const int repeats = std::stoi(argv[3]);
  const int window = argc >= 5 ? std::max(0, std::atoi(argv[4])) : 0;
  if (argc == 8) {
    gisim::TokenBucket bucket;
    bucket.rate_Bps = std::atof(argv[5]);
    bucket.burst_bytes = std::atof(argv[6]);
    bucket.line_Bps = std::atof(argv[7]);
    g_shaping[rank].set_bucket(bucket, MPI_COMM_WORLD);
  }
  char name[MPI_MAX_PROCESSOR_NAME] = {0};
  int name_length = 0;
  MPI_Get_processor_name(name, &name_length);
  std::vector<char> buffer(std::max<std::size_t>(1, sizes.empty() ? 1 : sizes.back()), 1);

  nlohmann::ordered_json doc;
#ifdef GISIM_SMPI
  doc["clock"] = "simulated";
#else
  doc["clock"] = "wall";
#endif
  doc["receiver_delay_s"] = kReceiverDelay_s;
  doc["send_overhead_s"] = eager_send_overhead_s(rank, buffer);
  for (std::size_t bytes : sizes) {
    const int n = int(std::max<std::size_t>(
        3, std::min<std::size_t>(std::size_t(repeats), kBytesPerSize / std::max<std::size_t>(1, bytes))));
    MPI_Barrier(MPI_COMM_WORLD);
    const std::vector<double> s = one_way_samples(rank, buffer, bytes, n);
    const double late = late_receiver_send_s(rank, buffer, bytes);
    if (rank == 0)
      doc["sizes"].push_back({{"bytes", bytes},
                              {"round_trips", n},
                              {"one_way_median_s", median(s)},
                              {"one_way_q25_s", quantile(s, 0.25)},
                              {"one_way_q75_s", quantile(s, 0.75)},
                              {"late_receiver_send_s", late}});
  }
  if (window > 0) {
    std::vector<char> out(std::max<std::size_t>(1, sizes.empty() ? 1 : sizes.back()), 1);
    std::vector<char> in(out.size(), 0);
    if (rank == 0) doc["stream_window"] = window;
    std::size_t last_streamed = 0;
    for (std::size_t bytes : sizes) {
      // Two sizes per doubling at most: a stream costs WINDOW messages a window.
      if (bytes < kFirstStreamBytes || double(bytes) < kStreamSizeStep * double(last_streamed)) continue;
      last_streamed = bytes;
      nlohmann::ordered_json gaps = stream_gaps(rank, out, in, bytes, window);
      if (rank == 0) doc["streams"].push_back(std::move(gaps));
    }
    nlohmann::ordered_json probe = burst_probe(rank, out, in);
    if (rank == 0) doc["burst_probe"] = std::move(probe);
  }
  std::vector<char> other(MPI_MAX_PROCESSOR_NAME, 0);
  MPI_Sendrecv(name, MPI_MAX_PROCESSOR_NAME, MPI_CHAR, 1 - rank, kTag + 1, other.data(), MPI_MAX_PROCESSOR_NAME,
               MPI_CHAR, 1 - rank, kTag + 1, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  if (rank == 0) {
    const auto [pack, unpack] = element_costs_s();
    doc["pack_photon_s"] = pack;
    doc["unpack_photon_s"] = unpack;
    doc["hosts"] = {std::string(name), std::string(other.data())};
    const std::string partial = out_path + ".partial";
    std::ofstream out(partial);
    out << doc.dump(1) << "\n";
    out.close();
    if (!out || std::rename(partial.c_str(), out_path.c_str()) != 0) {
      std::fprintf(stderr, "gisim_pingpong: cannot write %s\n", out_path.c_str());
      MPI_Abort(MPI_COMM_WORLD, 1);
    }
  }
  // Both ranks enter MPI_Finalize together: with UCX over TCP, a rank that finalizes while its
  // peer is still busy was seen to hang in the endpoint flush.
  MPI_Barrier(MPI_COMM_WORLD);
  g_shaping[rank].release();
  MPI_Finalize();
  return 0;
}
