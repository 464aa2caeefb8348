#pragma once
// A process and everything it started (Linux /proc): who they are, so that gisim can end every
// rank a launch started, and the memory they hold, so that it can report it while they run.
#include <sys/types.h>
#include <cstdint>
#include <vector>

namespace gisim {

// Every process below `root` (children, theirs, ...), not `root` itself, zombies included; empty
// where /proc is absent.
// MPI launchers may put ranks in process groups of their own, out of reach of a signal to a group.
std::vector<pid_t> process_descendants(pid_t root);

// A process as gisim saw it start: the pid with its start time, since a pid is reused once the
// process ends and gisim must never signal a process it did not start.
struct StartedProcess {
  pid_t pid = 0;
  std::uint64_t start_ticks = 0;  // clock ticks after boot, /proc/PID/stat field 22
};

// The processes among `pids` that exist now, each with its start time.
std::vector<StartedProcess> started_processes(const std::vector<pid_t>& pids);

// Whether the process still runs: false once it has ended, even while it waits (a zombie) to be
// reaped, and false where its pid now names another process.
bool process_running(const StartedProcess& process);

// Sends `signal` to the process if it still runs (not to a process that took over its pid).
void signal_process(const StartedProcess& process, int signal);

// While it lives, this process adopts every orphan among its descendants (Linux's child subreaper),
// so that a rank whose launcher has died is still found below it, and not lost to init.
class AdoptOrphans {
 public:
  AdoptOrphans();
  ~AdoptOrphans();  // reaps the adopted processes that have ended, then restores the old setting
  AdoptOrphans(const AdoptOrphans&) = delete;
  AdoptOrphans& operator=(const AdoptOrphans&) = delete;

 private:
  int was_subreaper_ = 0;
};

// Kills every process below this one and reaps those that were its children, until none runs or
// `limit_s` of wall clock has passed; with AdoptOrphans alive, orphaned ranks are among them.
// Only for a process whose every child is one it means to end (gisim's launch, single-threaded).
void kill_every_descendant(double limit_s);

// Sum of the resident set sizes, in bytes, of `root` and all its descendants; 0 where /proc is absent.
std::uint64_t process_tree_resident_bytes(pid_t root);

}  // namespace gisim
