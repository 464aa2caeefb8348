#pragma once
// The round report a slave sends ahead of its hits. Common, not rank: the memory estimates that
// validate uses (slave_memory) count its bytes too.
#include <cstdint>

namespace gisim {

// Terminal photons a slave counted in one batch, sent ahead of its hits.
struct SlaveRoundReport {
  std::uint64_t absorbed = 0;
  std::uint64_t cut_at_limit = 0;
  std::uint64_t numerical = 0;
};

}  // namespace gisim
