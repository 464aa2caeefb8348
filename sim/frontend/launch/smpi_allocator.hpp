#pragma once
// The memory allocator SimGrid's simulation process runs with. SimGrid keeps every pending
// communication in linked lists of small nodes and walks them on each completion; jemalloc keeps
// small objects of one size class together where glibc's allocator mixes them with the ranks'
// buffers, and a large cell's simulation takes much less wall time with it
// (results/scaling/README.md). The simulated figures do not depend on it.
//
// GISIM_SMPI_ALLOCATOR chooses: "jemalloc" (the default where the build found libjemalloc and the
// environment preloads nothing else) or "system" (glibc's). An LD_PRELOAD of the user's own is kept
// as it is; an explicit "jemalloc" is added after it.
#include <string>

namespace gisim {

struct SmpiAllocator {
  std::string name;     // "jemalloc" or "system"
  std::string library;  // the preloaded library ("" for system)
  std::string why;      // how it was chosen
  // wall_clock.json's "smpi_allocator" holds the three.
};

// Throws InputError for a GISIM_SMPI_ALLOCATOR that is not one of the two, or "jemalloc" where
// the library is missing.
SmpiAllocator smpi_allocator();

// The environment assignment that gives a command the allocator ("LD_PRELOAD='...' " or "").
std::string allocator_environment(const SmpiAllocator& allocator);

}  // namespace gisim
