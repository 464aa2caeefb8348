#pragma once
// One factory per design (one file each under sim/rank/designs/); make_design (registry.cpp) picks one.
#include "rank/design.hpp"

namespace gisim::designs {

// Each is collective over `channel`'s communicator.
std::unique_ptr<Design> worst_case(const RunPlan& plan, Channel& channel, int machines, std::int64_t photons);
std::unique_ptr<Design> master_blocking(const RunPlan& plan, Channel& channel, int machines, std::int64_t photons);
std::unique_ptr<Design> master_async(const RunPlan& plan, Channel& channel, int machines, std::int64_t photons);
std::unique_ptr<Design> peer_to_peer(const RunPlan& plan, Channel& channel, int machines, std::int64_t photons);
std::unique_ptr<Design> replicated(const RunPlan& plan, Channel& channel, int machines, std::int64_t photons);
std::unique_ptr<Design> image_space(const RunPlan& plan, Channel& channel, int machines, std::int64_t photons);

}  // namespace gisim::designs
