#pragma once
// Launches the frame-cycle program: under smpirun on a generated platform (simulated clock), or
// under MPICH's mpiexec for real (wall clock). The user never types either command line.
#include "frame_record.hpp"
#include "platform_model.hpp"
#include "run_plan.hpp"

#include <functional>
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

// Where and how MPICH's mpiexec starts the ranks on real machines: a hydra hostfile (`-f`) and
// arguments passed to mpiexec exactly as given (e.g. `-launcher rsh -launcher-exec SCRIPT`,
// `-genv UCX_TLS tcp,self`). Empty: all ranks on this machine.
struct MpichLaunch {
  std::string hostfile;
  std::vector<std::string> arguments;
};

// "mpiexec.mpich [-f HOSTFILE] [ARGUMENTS...] -n RANKS", each word shell-quoted.
std::string mpiexec_command(const MpichLaunch& mpich, int ranks);
// "smpirun -platform ... -hostfile ... -np RANKS" with the platform's configuration, modelled compute only.
std::string smpirun_command(const GeneratedPlatform& platform, int ranks);
// Runs a shell command, passing its output through; throws when it exits non-zero. Returns wall seconds.
double run_command_line(const std::string& command);
std::string shell_quote(const std::string& s);

// Runs `plan` in `work_directory` (created if missing; it receives the plan, the generated
// platform and the raw frame records). The platform is ignored by the MPICH backend.
LaunchResult launch_cycle(const RunPlan& plan, const PlatformModel& platform, const std::string& work_directory,
                          Backend backend, const ProgressCallback& progress = {},
                          const MpichLaunch& mpich = {});

std::string cycle_program_path(Backend backend);
// A program gisim launches: the path in `environment_variable` when set, else where the build put it.
std::string program_path(const char* environment_variable, const std::string& built_path);

}  // namespace gisim
