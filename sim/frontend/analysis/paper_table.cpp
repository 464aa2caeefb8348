#include "frontend/analysis/paper_table.hpp"

#include "frontend/analysis/csv_table.hpp"
#include "json_reader.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace gisim {

PaperTable table_from_cells(const std::vector<CellSummary>& cells, const PaperTable& layout, TableMetric metric) {
  PaperTable t;
  t.photons = layout.photons;
  t.machines = layout.machines;
  for (std::int64_t n : layout.photons) {
    std::vector<double> row;
    for (int m : layout.machines) {
      const auto it = std::find_if(cells.begin(), cells.end(),
                                   [&](const CellSummary& c) { return c.machines == m && c.photons == n; });
      if (it == cells.end())
        throw InputError("the sweep has no cell for " + std::to_string(m) + " machines x " + std::to_string(n) +
                         " photons, which the compared table needs");
      row.push_back(metric == TableMetric::Fps ? it->fps : it->mean_ms);
    }
    t.values.push_back(row);
  }
  return t;
}

std::string paper_table_csv(const PaperTable& table) {
  std::vector<std::string> columns{"photons"};
  for (int m : table.machines) columns.push_back("machines_" + std::to_string(m));
  CsvTable t(columns);
  for (std::size_t r = 0; r < table.photons.size(); ++r) {
    t.add(table.photons[r]);
    for (double v : table.values[r]) t.add(v);
    t.end_row();
  }
  return t.str();
}

bool on_paper_grid(const std::vector<int>& machines, const std::vector<std::int64_t>& photons) {
  for (int m : machines)
    if (m < 1 || m > kPaperMaxMachines) return false;
  for (std::int64_t n : photons)
    if (n < kPaperPhotonStep || n > kPaperMaxPhotons || n % kPaperPhotonStep != 0) return false;
  return true;
}

SweepTableNames sweep_table_names(const std::string& traffic, bool compared, const std::vector<int>& machines,
                                  const std::vector<std::int64_t>& photons) {
  if (traffic == "worst_case" || compared || on_paper_grid(machines, photons))
    return {"table5_fps.csv", "table6_ms.csv"};
  return {"fps_by_photons_and_machines.csv", "mean_frame_ms_by_photons_and_machines.csv"};
}

PaperTable relative_error(const PaperTable& simulated, const PaperTable& paper) {
  PaperTable e = paper;
  for (std::size_t r = 0; r < paper.values.size(); ++r)
    for (std::size_t c = 0; c < paper.values[r].size(); ++c)
      e.values[r][c] = (simulated.values[r][c] - paper.values[r][c]) / paper.values[r][c];
  return e;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  // Linear interpolation between closest ranks (numpy's default).
  const double pos = p / 100.0 * double(v.size() - 1);
  const std::size_t lo = std::size_t(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (v[hi] - v[lo]) * (pos - double(lo));
}

bool row_in_set(std::int64_t photons, RowSet rows) {
  const bool odd = (photons / 1000) % 2 == 1;
  return rows == RowSet::All || (rows == RowSet::Odd) == odd;
}

ErrorStats error_stats(const PaperTable& e, RowSet rows) {
  std::vector<double> abs_errors;
  for (std::size_t r = 0; r < e.values.size(); ++r) {
    if (!row_in_set(e.photons[r], rows)) continue;
    for (double x : e.values[r]) abs_errors.push_back(std::fabs(x));
  }
  ErrorStats s;
  s.cells = abs_errors.size();
  s.median = percentile(abs_errors, 50);
  s.p90 = percentile(abs_errors, 90);
  s.max = abs_errors.empty() ? 0.0 : *std::max_element(abs_errors.begin(), abs_errors.end());
  return s;
}

namespace {

// A sweep table's Markdown head: a photons column, then one right-aligned column per machine count.
void markdown_head(std::ostream& s, const std::vector<int>& machines) {
  s << "| photons |";
  for (int m : machines) s << " " << m << " |";
  s << "\n|---:|";
  for (std::size_t i = 0; i < machines.size(); ++i) s << "---:|";
  s << "\n";
}

}  // namespace

std::string sweep_result_markdown(const PaperTable& fps, const PaperTable& ms, const std::string& clock) {
  std::ostringstream s;
  s << "### Frames per second / mean time per frame in ms (" << clock
    << " clock)\n\nEach cell: FPS / ms; one column per slave count.\n\n";
  markdown_head(s, fps.machines);
  for (std::size_t r = 0; r < fps.photons.size(); ++r) {
    s << "| " << fps.photons[r] << " |";
    for (std::size_t c = 0; c < fps.machines.size(); ++c) {
      const double f = fps.values[r][c], t = ms.values[r][c];
      s << " " << std::fixed << std::setprecision(f < 10 ? 2 : 1) << f << " / " << std::setprecision(t < 10 ? 2 : 1)
        << t << " |";
    }
    s << "\n";
  }
  return s.str();
}

std::string side_by_side_markdown(const PaperTable& paper, const PaperTable& sim, const std::string& title,
                                  int precision) {
  const PaperTable e = relative_error(sim, paper);
  std::ostringstream s;
  s << "### " << title << "\n\nEach cell: paper / simulated (relative error of the simulation).\n\n";
  markdown_head(s, paper.machines);
  for (std::size_t r = 0; r < paper.photons.size(); ++r) {
    s << "| " << paper.photons[r] << " |";
    for (std::size_t c = 0; c < paper.machines.size(); ++c)
      s << " " << std::fixed << std::setprecision(precision) << paper.values[r][c] << " / " << sim.values[r][c] << " ("
        << std::showpos << std::setprecision(0) << e.values[r][c] * 100 << "%" << std::noshowpos << ") |";
    s << "\n";
  }
  const auto all = error_stats(e, RowSet::All), odd = error_stats(e, RowSet::Odd);
  s << std::fixed << std::setprecision(1) << "\n|relative error| over all " << all.cells << " cells: median "
    << all.median * 100 << "%, 90th percentile " << all.p90 * 100 << "%, max " << all.max * 100
    << "%; held-out odd rows (" << odd.cells << " cells): median " << odd.median * 100 << "%, 90th percentile "
    << odd.p90 * 100 << "%.\n";
  return s.str();
}

}  // namespace gisim
