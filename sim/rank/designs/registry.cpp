#include "rank/designs/designs.hpp"

#include "rank/traffic/sampled_blocking_master.hpp"

#include <stdexcept>

namespace gisim {

std::string design_name(const CycleParameters& cycle) {
  if (cycle.traffic == "worst_case") return "worst_case";
  if (cycle.traffic == "sampled") return "sampled";
  if (cycle.distribution == "master") return "master_" + cycle.variant;
  return cycle.distribution;
}

std::unique_ptr<Design> make_design(const RunPlan& plan, Channel& channel, int machines, std::int64_t photons) {
  const std::string name = design_name(plan.cycle);
  if (name == "worst_case") return designs::worst_case(plan, channel, machines, photons);
  if (name == "sampled") return sampled_cycle(plan, channel, machines, photons);
  if (name == "master_blocking") return designs::master_blocking(plan, channel, machines, photons);
  if (name == "master_async") return designs::master_async(plan, channel, machines, photons);
  if (name == "peer_to_peer") return designs::peer_to_peer(plan, channel, machines, photons);
  if (name == "replicated") return designs::replicated(plan, channel, machines, photons);
  if (name == "image_space") return designs::image_space(plan, channel, machines, photons);
  throw std::invalid_argument("no frame-cycle design named \"" + name + "\"");
}

}  // namespace gisim
