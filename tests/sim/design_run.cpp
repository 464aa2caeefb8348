#include "design_run.hpp"

#include "sim_test_support.hpp"

namespace gisim::test {

DesignRun run_cells(const std::string& name, const Scenario& s, const std::vector<Cell>& cells, Backend backend) {
  RunPlan plan = s.run_plan();
  plan.cells = cells;
  DesignRun r;
  r.maps = scratch_directory(name + "_maps");
  plan.physical.photon_map_directory = r.maps;
  r.frames = launch_cycle(plan, s.platform, scratch_directory(name + "_run"), backend).frames;
  return r;
}

}  // namespace gisim::test
