#pragma once
// Resident memory of a process and everything it started (Linux /proc), so gisim can report what
// the simulation it launched holds while it runs.
#include <cstdint>
#include <sys/types.h>

namespace gisim {

// Sum of the resident set sizes, in bytes, of `root` and all its descendants; 0 where /proc is absent.
std::uint64_t process_tree_resident_bytes(pid_t root);

}  // namespace gisim
