#include "common/design_catalogue.hpp"
#include "rank/design.hpp"

#include <stdexcept>

namespace gisim {

namespace {

using Factory = std::unique_ptr<Design> (*)(const DesignContext&);

// Every design's factory, in the catalogue's order (both come from the same list).
const std::vector<Factory>& factories() {
  static const std::vector<Factory> all{
#define GISIM_DESIGN(stem) &designs::stem,
#include "design_list.inc"
#undef GISIM_DESIGN
  };
  return all;
}

}  // namespace

const DesignFacts& selected_design(const CycleParameters& cycle) {
  const std::string variant = cycle.distribution == "master" ? cycle.variant : "";
  const DesignFacts* facts = find_design(cycle.distribution, variant, cycle.traffic);
  if (!facts)
    throw std::invalid_argument("no frame-cycle design runs distribution \"" + cycle.distribution +
                                "\" with traffic \"" + cycle.traffic + "\"");
  return *facts;
}

std::string design_name(const CycleParameters& cycle) {
  const DesignFacts& f = selected_design(cycle);
  return f.results_name.empty() ? f.design : f.results_name;
}

std::unique_ptr<Design> make_design(const RunPlan& plan, Channel& channel, int machines, std::int64_t photons) {
  const DesignFacts& facts = selected_design(plan.cycle);
  const auto index = std::size_t(&facts - design_catalogue().data());
  int rank = 0;
  MPI_Comm_rank(channel.comm(), &rank);
  const DesignContext cell{plan, channel, machines, photons, rank, wire_format_of(plan)};
  return factories()[index](cell);
}

}  // namespace gisim
