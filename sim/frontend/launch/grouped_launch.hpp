#pragma once
// A sweep launched once per slave count above 64 (smaller ones share a launch): each smpirun has
// exactly the ranks its cells use, so no
// rank sits through communicator splits of cells it is not in (SimGrid 3.32 splits with a linear
// gather whose root waits on every rank: minutes at 4,097 ranks) or sizes its buffers for them.
#include "frontend/launch/launcher.hpp"

#include <vector>

namespace gisim {

// Runs `plan`'s cells, one launch for the cells of up to 64 slaves and one per larger slave count,
// in order of first appearance; the frame
// records come back in the plan's cell order, their `cell` set to `cell_ids[k]` for plan cell k.
// `progress` counts cells over all the launches.
LaunchResult launch_per_slave_count(const RunPlan& plan, const std::vector<std::size_t>& cell_ids,
                                    const PlatformModel& platform, const std::string& work_directory, Backend backend,
                                    const ProgressCallback& progress, const LaunchOptions& options);

}  // namespace gisim
