#pragma once
// Runs the ping-pong program (sim/rank/pingpong_main.cpp): for real under MPICH, placed as the user
// says, or on a platform under SMPI (the simulated clock), and reads what it measured.
#include "frontend/calibration/network_fit.hpp"
#include "frontend/launch/launcher.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace gisim {

struct PingPongSettings {
  std::vector<std::int64_t> sizes;  // ascending bytes
  int repeats = 20;                 // round trips timed per size
  int window = 0;                   // messages per stream window (0: no streams)
};

std::string pingpong_program_path(Backend backend);

// Runs it under mpiexec; `out_json` receives the raw measurement.
PingPongMeasurement measure_pingpong(const MpichLaunch& mpich, const PingPongSettings& settings,
                                     const std::string& out_json);

// Runs it under smpirun on `platform` (two of its hosts) in `directory`; one-way simulated
// seconds per size as the frame cycle would see them: the network's time plus the per-message
// overhead that sim/rank/channel.cpp charges on each side (the ping-pong itself charges none). The
// platform's token bucket, where it has one, paces the simulated sends as it paces the frame cycle's.
std::vector<double> simulate_pingpong(const PlatformModel& platform, const PingPongSettings& settings,
                                      const std::string& directory);

}  // namespace gisim
