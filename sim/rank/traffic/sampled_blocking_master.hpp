#pragma once
// cycle.traffic "sampled": the blocking master cycle's traffic at the full photon count, from a
// sample bounced for real (sampled_traffic.hpp), for scenes whose physical cycle costs too much wall
// time. The master measures the frame's sample, then runs the physical cycle's rounds with messages
// of the full counts' sizes and the modelled compute of the full counts; the slaves hold no geometry.
//
// Who sends where: as master_blocking (sim/rank/designs/master_blocking.cpp): in each round the master
// sends every slave with photons its photon message, then takes slave 1's bounced photons and hits,
// then slave 2's, and so on. The payloads carry no photons; the first 24 bytes of a photon message
// (the smallest holds one 24-byte compact photon) tell the slave its modelled compute and the sizes
// of its two replies. When the frame ends: after the last round the master sends every slave an
// end-of-frame message. What each rank holds: the master the scene, the k-d tree, every slave's share
// and BVH (for the sample); a slave one buffer of a frame's photons and one of its replies.
#include "rank/design.hpp"

#include <memory>

namespace gisim {

std::unique_ptr<Design> sampled_cycle(const RunPlan& plan, Channel& channel, int machines, std::int64_t photons);

}  // namespace gisim
