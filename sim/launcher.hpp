#pragma once
// Launches the frame-cycle program: under smpirun on a generated platform (simulated clock), or
// under MPICH's mpiexec for real (wall clock). The user never types either command line.
#include "frame_record.hpp"
#include "platform_model.hpp"
#include "run_plan.hpp"

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace gisim {

enum class Backend { Smpi, Mpich };

struct LaunchResult {
  std::vector<FrameRecord> frames;
  double wall_s = 0.0;  // wall-clock seconds of the whole launch
};

// Called after each cell with (cells done, cells in all).
using ProgressCallback = std::function<void(std::size_t, std::size_t)>;

// SIGINT or SIGTERM reached gisim during a launch: the ranks were stopped, and `frames` holds the
// records of the cells that had completed.
class LaunchInterrupted : public std::runtime_error {
 public:
  LaunchInterrupted(std::vector<FrameRecord> completed, std::size_t cells_done, std::size_t cells_total)
      : std::runtime_error("interrupted"), frames(std::move(completed)), done(cells_done), total(cells_total) {}
  std::vector<FrameRecord> frames;
  std::size_t done, total;
};

// No cell completed for `stall_timeout_s` seconds of wall clock (0: wait as long as it takes). The
// MPICH backend's default, since a stopped rank would make it wait forever.
inline constexpr double kDefaultMpichStallTimeout_s = 600.0;

// Runs `plan` in `work_directory` (created if missing; it receives the plan, the generated
// platform and the raw frame records). The platform is ignored by the MPICH backend.
// Throws LaunchInterrupted on SIGINT/SIGTERM, std::runtime_error when the program fails or stalls.
LaunchResult launch_cycle(const RunPlan& plan, const PlatformModel& platform, const std::string& work_directory,
                          Backend backend, const ProgressCallback& progress = {}, double stall_timeout_s = 0.0);

std::string cycle_program_path(Backend backend);

}  // namespace gisim
