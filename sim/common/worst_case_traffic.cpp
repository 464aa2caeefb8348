#include "common/worst_case_traffic.hpp"

#include <algorithm>

namespace gisim {

std::int64_t photons_for_slave(std::int64_t photons, int machines, int slave) {
  const std::int64_t base = photons / machines;
  return base + (slave <= photons % machines ? 1 : 0);
}

WorstCaseTraffic expected_worst_case_traffic(int machines, std::int64_t photons, int bounce_limit) {
  const std::uint64_t active = std::uint64_t(std::min<std::int64_t>(machines, photons));
  const std::uint64_t d = std::uint64_t(bounce_limit);
  const std::uint64_t n = std::uint64_t(photons);
  return WorstCaseTraffic{active * (d + 1), active * (2 * d + 1), n * (3 * d + 2)};
}

}  // namespace gisim
