#include "frontend/analysis/run_warnings.hpp"

#include <cstdio>
#include <map>
#include <regex>

namespace gisim {

namespace {
std::string format(const char* fmt, double a, double b = 0, double c = 0, double d = 0, double e = 0, double f = 0) {
  char buf[512];
  std::snprintf(buf, sizeof buf, fmt, a, b, c, d, e, f);
  return buf;
}
}  // namespace

std::vector<std::string> run_warnings(const std::vector<CellSummary>& cells, const std::vector<FrameRecord>& frames,
                                      int bounce_limit) {
  std::vector<std::string> w;
  // bounce limit: the largest share cut over the cells
  double worst_share = 0;
  std::map<int, std::pair<double, double>> by_cell;
  for (const auto& f : frames) {
    by_cell[f.cell].first += double(f.budget.cut_at_limit);
    by_cell[f.cell].second += double(f.budget.emitted);
  }
  for (const auto& [cell, ce] : by_cell) {
    if (ce.second > 0) worst_share = std::max(worst_share, ce.first / ce.second);
  }
  if (worst_share > kCutWarnShare)
    w.push_back(
        format("bounce limit %.0f cut up to %.1f %% of the emitted photons in a frame: the light "
               "they would have carried on is missing from the map; raise cycle.bounce_limit",
               bounce_limit, 100 * worst_share));
  // slaves: for each photon count, the fastest machine count against the most machines
  std::map<std::int64_t, std::vector<const CellSummary*>> by_photons;
  for (const auto& c : cells) by_photons[c.photons].push_back(&c);
  for (const auto& [photons, cs] : by_photons) {
    if (cs.size() < 2) continue;
    const CellSummary* fastest = cs.front();
    const CellSummary* most = cs.front();
    for (const auto* c : cs) {
      if (c->mean_ms < fastest->mean_ms) fastest = c;
      if (c->machines > most->machines) most = c;
    }
    if (most != fastest && most->mean_ms > (1 + kSlaveWarnSlowdown) * fastest->mean_ms) {
      w.push_back(format("%.0f photons: %.0f slaves take %.3f ms per frame and %.0f rounds, against %.3f ms and ",
                         double(photons), most->machines, most->mean_ms, most->rounds, fastest->mean_ms) +
                  format("%.0f rounds at %.0f slaves (", fastest->rounds, fastest->machines) + most->clock +
                  " clock): more slaves than this scene needs");
    }
  }
  for (const auto& c : cells) {
    if (!c.accuracy) continue;
    const auto& a = *c.accuracy;
    const std::string cell = std::to_string(c.machines) + " slaves x " + std::to_string(c.photons) + " photons: ";
    if (a.coincident_estimates > 0)
      w.push_back(cell + std::to_string(a.coincident_estimates) +
                  " estimates had r_k = 0 (coincident photons); they grew to the next distinct distance");
    if (a.edge_points > 0 && a.density_rule.find("+edge") == std::string::npos)
      w.push_back(cell + std::to_string(a.edge_points) +
                  " query points gather past an open edge, where the estimate is " +
                  format("%.1f %% off on average", 100 * a.edge_bias) +
                  "; set accuracy.density.boundary_correction to clip the disc to the surface");
  }
  return w;
}

std::vector<WarningGroup> group_warnings(const std::vector<std::string>& warnings) {
  const std::regex figure("[0-9]+([.][0-9]+)?");
  std::vector<WarningGroup> groups;
  std::map<std::string, std::size_t> index;  // the text with its figures blanked -> its group
  for (const auto& w : warnings) {
    const std::string shape = std::regex_replace(w, figure, "#");
    const auto [at, fresh] = index.emplace(shape, groups.size());
    if (fresh) groups.push_back({w, 0});
    ++groups[at->second].count;
  }
  return groups;
}

}  // namespace gisim
