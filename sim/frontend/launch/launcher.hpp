#pragma once
// Launches the frame-cycle program: under smpirun on a generated platform (simulated clock), or
// under MPICH's mpiexec for real (wall clock). The user never types either command line.
#include "common/frame_record.hpp"
#include "common/run_plan.hpp"
#include "frontend/input/platform_model.hpp"
#include "frontend/input/smpi_options.hpp"
#include "frontend/launch/smpi_allocator.hpp"

#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace gisim {

enum class Backend { Smpi, Mpich };

struct LaunchResult {
  std::vector<FrameRecord> frames;
  double wall_s = 0.0;  // wall-clock seconds of the whole launch
  // smpirun's --cfg options as run: the platform's, gisim's scale defaults, then the user's
  // (later ones replace earlier ones of the same key). Empty for MPICH.
  SmpiOptions smpirun_cfg;
  std::optional<SmpiAllocator> smpi_allocator;  // the simulation process's (none for MPICH)
};

// Called after each cell with (cells done, cells in all).
using ProgressCallback = std::function<void(std::size_t, std::size_t)>;

// Where a running launch stands: reported after each frame and every few wall seconds between.
struct LaunchStatus {
  std::size_t cells_done = 0, cells_total = 0;
  std::size_t frames_done = 0, frames_total = 0;  // over all cells
  int cell = -1;                                  // index of the cell now running; -1 before the first
  int cell_machines = 0;                          // its slaves
  std::int64_t cell_photons = 0;                  // its photons per frame
  int cell_frames_done = 0;
  bool simulated = true;           // SMPI; false for MPICH, whose MPI clock is the wall clock
  double simulated_s = 0;          // simulated clock reached at the last finished frame, s (SMPI only)
  double wall_s = 0;               // wall seconds since the launch began
  double setup_wall_s = -1;        // wall seconds before the first cell began; -1 while still in setup
  std::uint64_t memory_bytes = 0;  // resident memory of gisim and the processes it launched, bytes
  std::string label;               // LaunchOptions::label
};
using StatusCallback = std::function<void(const LaunchStatus&)>;

// Where and how MPICH's mpiexec starts the ranks on real machines: a hydra hostfile (`-f`) and
// arguments passed to mpiexec exactly as given (e.g. `-launcher rsh -launcher-exec SCRIPT`,
// `-genv UCX_TLS tcp,self`). Empty: all ranks on this machine.
struct MpichLaunch {
  std::string hostfile;
  std::vector<std::string> arguments;
};

struct LaunchOptions {
  MpichLaunch mpich;               // --backend mpich only
  SmpiOptions smpi;                // the user's smpirun options, over the platform's and gisim's defaults
  StatusCallback status;           // optional
  double status_interval_s = 5.0;  // wall seconds between reports while no frame finishes
  // Wall seconds without a word from the program (a cell or frame begun or done) after which the
  // run is stopped and failed: a SIGSTOPped or hung rank would otherwise make MPICH wait forever.
  // 0: wait as long as it takes.
  double stall_timeout_s = 0.0;
  std::string label;  // names this launch among several in status lines
  // `gisim run --trace`: the cell (an index into the plan's cells) and frames to trace; the
  // scenario run gives it the folder the ranks write their fragments to.
  TracePlan trace;
};

// "mpiexec.mpich [-f HOSTFILE] [ARGUMENTS...] -n RANKS", each word shell-quoted.
std::string mpiexec_command(const MpichLaunch& mpich, int ranks);

// Why a frame-cycle program ended badly, in words ("rank 2 (slave) killed by signal 9 (Killed)"),
// never as a raw wait status. `wait_status` is the launch's (sh -c ...) as waitpid gave it;
// `exit_codes` what mpiexec printed after "Exit codes:" (-print-all-exitcodes: per host, each local
// process's raw wait status, "[HOST] S0,S1,..."), empty when there is none (SMPI, or mpiexec
// itself ended). mpiexec kills every other rank with SIGKILL once one ends, so a second rank killed
// by signal 9 may be its doing: then every candidate is named and the doubt said.
std::string describe_program_end(int wait_status, const std::string& exit_codes, bool mpich);
// The command that runs `program` (a path) with `arguments` (shell-quoted) as RANKS SMPI ranks on
// the platform XML and the hostfile's first RANKS hosts, with the --cfg options and modelled compute
// only: SimGrid's smpimain started as smpirun would start it, or smpirun itself where smpimain is
// not where libsimgrid-dev puts it; with the allocator smpi_allocator() chooses preloaded. The one
// place gisim spells an SMPI launch (the frame cycle and the simulated ping-pong).
std::string smpi_command(const std::string& platform_xml, const std::string& hostfile, int ranks,
                         const SmpiOptions& cfg, const std::string& program, const std::string& arguments);
// Runs a shell command, passing its output through; throws when it exits non-zero. Returns wall seconds.
double run_command_line(const std::string& command);
std::string shell_quote(const std::string& s);
// `environment_variable` when set, else `program_name` beside the gisim executable.
std::string program_path(const char* environment_variable, const std::string& program_name);

// The stall timeout of the MPICH backend when the user names none (`gisim run --stall-timeout`).
// Simulated runs get none: SMPI cannot be stopped from outside, and a big cell's setup may be long.
inline constexpr double kDefaultMpichStallTimeout_s = 600.0;

// A launch that ended before its last cell. `completed_frames` holds the records of the cells that
// had completed (cell ids as in the plan given to the launch), which the caller may keep.
class LaunchStopped : public std::runtime_error {
 public:
  LaunchStopped(const std::string& message, std::vector<FrameRecord> completed_frames, std::size_t cells_planned)
      : std::runtime_error(message), completed_frames(std::move(completed_frames)), cells_planned(cells_planned) {}
  std::vector<FrameRecord> completed_frames;
  std::size_t cells_planned;
};

// Stopped by SIGINT, SIGTERM or SIGHUP: the simulation was ended (exit status 128 + the signal).
class LaunchInterrupted : public LaunchStopped {
 public:
  LaunchInterrupted(const std::string& message, int signal_number, std::vector<FrameRecord> completed_frames,
                    std::size_t cells_planned)
      : LaunchStopped(message, std::move(completed_frames), cells_planned), signal_number(signal_number) {}
  int signal_number;
};

// The program failed (a rank's error, a full disk, a stall): a failed run (exit status 1).
class LaunchFailed : public LaunchStopped {
 public:
  using LaunchStopped::LaunchStopped;
};

// Runs `plan` in `work_directory` (created if missing; it receives the plan, the generated
// platform and the raw frame records). The platform is ignored by the MPICH backend.
LaunchResult launch_cycle(const RunPlan& plan, const PlatformModel& platform, const std::string& work_directory,
                          Backend backend, const ProgressCallback& progress = {}, const LaunchOptions& options = {});

std::string cycle_program_path(Backend backend);

// Every --cfg option smpirun gets on `generated` (made from `platform`): the platform's own, gisim's
// scale defaults, then `user`, later ones replacing earlier ones of the same key.
// The generated platform's own smpirun options (its network model and factors), as key/value pairs.
SmpiOptions platform_smpi_options(const GeneratedPlatform& generated);
SmpiOptions smpirun_options(const GeneratedPlatform& generated, const PlatformModel& platform, const SmpiOptions& user);

}  // namespace gisim
