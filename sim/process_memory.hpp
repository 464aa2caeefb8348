#pragma once
// A process and everything it started (Linux /proc): who they are, so that gisim can end every
// rank a launch started, and the memory they hold, so that it can report it while they run.
#include <cstdint>
#include <sys/types.h>
#include <vector>

namespace gisim {

// Every process below `root` (children, theirs, ...), not `root` itself; empty where /proc is absent.
// MPI launchers may put ranks in process groups of their own, out of reach of a signal to a group.
std::vector<pid_t> process_descendants(pid_t root);

// Sum of the resident set sizes, in bytes, of `root` and all its descendants; 0 where /proc is absent.
std::uint64_t process_tree_resident_bytes(pid_t root);

}  // namespace gisim
