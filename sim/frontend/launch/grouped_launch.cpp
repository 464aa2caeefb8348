#include "frontend/launch/grouped_launch.hpp"

#include <algorithm>
#include <filesystem>

namespace gisim {

LaunchResult launch_per_slave_count(const RunPlan& plan, const std::vector<std::size_t>& cell_ids,
                                    const PlatformModel& platform, const std::string& work_directory, Backend backend,
                                    const ProgressCallback& progress, const LaunchOptions& options) {
  // Up to kSharedLaunchSlaves slaves, a split costs milliseconds while a launch costs a process
  // start: those cells share one launch (group key 0); each larger slave count gets its own.
  constexpr int kSharedLaunchSlaves = 64;
  auto group_of = [&](int machines) { return machines <= kSharedLaunchSlaves ? 0 : machines; };
  std::vector<int> counts;
  for (const auto& c : plan.cells)
    if (std::find(counts.begin(), counts.end(), group_of(c.machines)) == counts.end())
      counts.push_back(group_of(c.machines));
  LaunchResult all;
  for (std::size_t g = 0; g < counts.size(); ++g) {
    RunPlan part = plan;
    part.cells.clear();
    part.trace.cell = -1;  // unless the traced cell is in this launch
    std::vector<std::size_t> ids;
    for (std::size_t k = 0; k < plan.cells.size(); ++k)
      if (group_of(plan.cells[k].machines) == counts[g]) {
        if (int(k) == plan.trace.cell) part.trace.cell = int(part.cells.size());
        part.cells.push_back(plan.cells[k]);
        ids.push_back(cell_ids.at(k));
      }
    LaunchOptions o = options;
    if (counts.size() > 1)
      o.label = "launch " + std::to_string(g + 1) + "/" + std::to_string(counts.size()) + " (" +
                (counts[g] == 0 ? "up to " + std::to_string(kSharedLaunchSlaves) : std::to_string(counts[g])) +
                " slaves)";
    const std::size_t before = all.frames.size() / std::size_t(std::max(1, plan.cycle.frames));
    const ProgressCallback overall = [&](std::size_t done, std::size_t) {
      if (progress) progress(before + done, plan.cells.size());
    };
    // The cycle names a cell's photon map by its index in `part`; give each launch its own map
    // folder and move the maps to the scenario's cell ids afterwards.
    const std::string maps = plan.physical.photon_map_directory;
    if (!maps.empty()) {
      part.physical.photon_map_directory = maps + "/launch" + std::to_string(g);
      std::filesystem::create_directories(part.physical.photon_map_directory);
    }
    auto to_scenario_ids = [&](std::vector<FrameRecord>& frames) {
      for (auto& f : frames) f.cell = int(ids.at(std::size_t(f.cell)));
    };
    LaunchResult r;
    try {
      r = launch_cycle(part, platform, work_directory, backend, overall, o);
    } catch (LaunchStopped& stop) {
      // What the earlier launches completed is kept too, in the caller's cell ids; rethrown as it is
      // (interrupted or failed), with the whole sweep's cells.
      to_scenario_ids(stop.completed_frames);
      all.frames.insert(all.frames.end(), stop.completed_frames.begin(), stop.completed_frames.end());
      stop.completed_frames = std::move(all.frames);
      stop.cells_planned = plan.cells.size();
      throw;
    }
    to_scenario_ids(r.frames);
    for (std::size_t k = 0; !maps.empty() && k < ids.size(); ++k) {
      const std::string local = part.physical.photon_map_directory + "/cell" + std::to_string(k) + ".hits";
      if (std::filesystem::exists(local))
        std::filesystem::rename(local, maps + "/cell" + std::to_string(ids[k]) + ".hits");
    }
    all.frames.insert(all.frames.end(), r.frames.begin(), r.frames.end());
    all.wall_s += r.wall_s;
    all.smpirun_cfg = r.smpirun_cfg;
    all.smpi_allocator = r.smpi_allocator;
  }
  std::stable_sort(all.frames.begin(), all.frames.end(), [](const FrameRecord& a, const FrameRecord& b) {
    return a.cell != b.cell ? a.cell < b.cell : a.frame < b.frame;
  });
  return all;
}

}  // namespace gisim
