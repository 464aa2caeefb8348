#pragma once
// Running one physical scenario's design on given cells, keeping each cell's last photon map: what the
// design tests (test_designs.cpp, test_moving_objects.cpp) compare.
#include "frontend/input/scenario.hpp"
#include "frontend/launch/launcher.hpp"

#include <string>
#include <vector>

namespace gisim::test {

struct DesignRun {
  std::vector<FrameRecord> frames;
  std::string maps;  // folder of cellN.hits
};

DesignRun run_cells(const std::string& name, const Scenario& s, const std::vector<Cell>& cells,
                    Backend backend = Backend::Smpi);

}  // namespace gisim::test
