#pragma once
// `gisim calibrate-network`: turns a real MPI ping-pong (sim/rank/pingpong_main.cpp) into a
// switched_cluster platform whose every value is measured, the way SimGrid's own calibration
// procedure does: measure one-way time over a ladder of sizes, fit piecewise-linear segments,
// write them as SMPI's size factors, re-run the ping-pong on the simulator and compare.
//
// Model of one message of s bytes, as the frame cycle simulates it (sim/rank/channel.cpp charges the
// per-message overhead o on the sender and again on the receiver):
//     t(s) = 2 o + L * lat_factor(s) + s / (B * bw_factor(s))
// o   the time an eager send spends in MPI_Send (measured directly, 1-byte sends), at most 45% of
//     the quickest segment's time at its first size (a send's time can overlap the wire's);
// L   the wire latency: the smallest of the segments' intercepts less 2 o that is positive;
// B   the largest-size segment's bandwidth (the asymptotic rate);
// the factors hold each segment's own intercept and slope relative to L and B.
// Segments: the measured eager/rendezvous switch (the largest size whose send returns before the
// receiver has posted its receive) always splits them; within each side, breakpoints are chosen
// by dynamic programming on the relative squared error, the count by BIC (each segment needs 3 sizes).
#include "frontend/input/platform_model.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace gisim {

struct PingPongSize {
  std::int64_t bytes = 0;
  int round_trips = 0;
  double one_way_s = 0, one_way_q25_s = 0, one_way_q75_s = 0;  // wall clock, median and quartiles
  double late_receiver_send_s = 0;  // rank 0's send time while the receiver waits receiver_delay_s
};

// Trains of `stream_window` back-to-back messages of one size after an idle pause, timed by their
// arrivals at the receiver (wall clock, medians over the windows).
struct StreamSize {
  std::int64_t bytes = 0;
  int windows = 0;
  double second_gap_s = 0, steady_gap_s = 0;                      // one way
  double both_ways_second_gap_s = 0, both_ways_steady_gap_s = 0;  // both ranks sending at once
};

// The burst probe: trains of one size of message sent one way after a pause that refills a
// shaper's bucket, each timed to the receiver's acknowledgement (wall clock, medians over windows).
struct ProbeTrain {
  int messages = 0;
  std::int64_t bytes = 0;  // the train's bytes (a first train of one 1-byte message)
  double time_s = 0;
};
struct BurstProbe {
  std::int64_t message_bytes = 0;
  double pause_s = 0;
  int windows = 0;
  std::vector<ProbeTrain> trains;  // strictly ascending bytes
  bool empty() const { return trains.empty(); }
};

struct PingPongMeasurement {
  std::string file;
  std::string clock;                // "wall" (MPICH) or "simulated" (the SMPI build)
  std::vector<PingPongSize> sizes;  // strictly ascending bytes
  double send_overhead_s = 0;
  double receiver_delay_s = 0;
  double pack_photon_s = 0, unpack_photon_s = 0;
  std::vector<std::string> hosts;
  int stream_window = 0;            // 0: measured without streams
  std::vector<StreamSize> streams;  // strictly ascending bytes
  BurstProbe probe;                 // empty: measured without the probe
};

PingPongMeasurement load_pingpong_measurement(const std::string& path);

struct SizeSegment {
  std::int64_t first_bytes = 0, last_bytes = 0;  // measured sizes it covers
  double intercept_s = 0, seconds_per_byte = 0;
};

struct NetworkFit {
  double message_overhead_s = 0;
  bool overhead_capped = false;  // the measured send time exceeded 45% of the smallest messages' time
  double latency_s = 0;
  double bandwidth_Bps = 0;
  std::int64_t eager_threshold_bytes = 0;  // sends up to this size return at once
  bool eager_at_every_size = false;
  std::vector<SizeSegment> segments;
  MessageSizeFactors factors;
  double element_cost_s = 0;  // mean of packing and unpacking one photon
};

NetworkFit fit_network(const PingPongMeasurement& m);

// One-way seconds the model predicts for a message (the formula above, SimGrid's factor lookup).
double predicted_one_way_s(const NetworkFit& fit, std::int64_t bytes);
// Its bytes' part alone: s / (B bw_factor(s)).
double bytes_time_s(const NetworkFit& fit, std::int64_t bytes);

// The platform: `nodes` homogeneous hosts of reference speed, each value's origin naming `command`.
PlatformModel calibrated_platform(const NetworkFit& fit, const PingPongMeasurement& m, int nodes,
                                  const std::string& command, const std::string& file);

// The fit report: parameters, segments, and per size the measured, fitted and (when given,
// same length as m.sizes) simulated one-way times with their relative residuals.
std::string network_fit_report_markdown(const NetworkFit& fit, const PingPongMeasurement& m,
                                        const std::vector<double>& simulated_one_way_s, const std::string& command);

// The default ladder: 1 B to `largest` bytes, four sizes per doubling.
std::vector<std::int64_t> default_size_ladder(std::int64_t largest);

}  // namespace gisim
