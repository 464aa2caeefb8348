#pragma once
// The arithmetic of the paper's worst-case traffic (section 5.1, Fig. 5), shared by the cycle, the
// front end and the tests. No MPI here.
#include <cstdint>

namespace gisim {

// Photons of `photons` given to slave `slave` (1-based) of `machines`: an even split, the
// remainder going to the first slaves.
std::int64_t photons_for_slave(std::int64_t photons, int machines, int slave);

// Expected Fig. 5 arithmetic for one frame: the tests check the simulated frames' messages and
// elements against it.
struct WorstCaseTraffic {
  std::uint64_t master_messages_sent;
  std::uint64_t master_messages_received;
  std::uint64_t elements;  // photons sent + bounced photons returned + hits returned
};
WorstCaseTraffic expected_worst_case_traffic(int machines, std::int64_t photons, int bounce_limit);

}  // namespace gisim
