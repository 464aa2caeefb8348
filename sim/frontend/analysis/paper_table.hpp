#pragma once
// Tables in the paper's layout (frontend/input/paper_table_file.hpp reads them): the sweep's cells
// laid out as one, written as CSV, their comparison cell by cell, and the error statistics the
// reproduction is judged by.
#include "frontend/analysis/cell_summary.hpp"
#include "frontend/input/paper_table_file.hpp"

#include <string>
#include <vector>

namespace gisim {

enum class TableMetric { Fps, MeanMs };
// The sweep's cells laid out like `layout`; throws if a cell of the layout was not run.
PaperTable table_from_cells(const std::vector<CellSummary>& cells, const PaperTable& layout, TableMetric metric);

// CSV in the paper's layout: a photons column, then machines_N.
std::string paper_table_csv(const PaperTable& table);

// The grid of the paper's Tables 5 and 6 (section 5.2): 1-8 machines x 1,000-20,000 photons in
// steps of 1,000 (scenarios/paper/ holds the tables; a test checks these against them).
constexpr int kPaperMaxMachines = 8;
constexpr std::int64_t kPaperPhotonStep = 1000, kPaperMaxPhotons = 20000;
bool on_paper_grid(const std::vector<int>& machines, const std::vector<std::int64_t>& photons);

// The file names of a sweep's FPS and mean-frame-time tables in the paper's layout: the paper's
// (table5_fps.csv, table6_ms.csv) where they are its Tables 5 and 6 -- the paper's worst-case cycle,
// a sweep compared with a table (`compared`), or any cycle on the paper's grid, cell by cell beside
// it -- and names that say what they hold elsewhere (an analytic scene's 40,000 photons).
struct SweepTableNames {
  std::string fps, mean_frame_ms;
};
SweepTableNames sweep_table_names(const std::string& traffic, bool compared, const std::vector<int>& machines,
                                  const std::vector<std::int64_t>& photons);

// Relative error (simulated - paper) / paper, per cell.
PaperTable relative_error(const PaperTable& simulated, const PaperTable& paper);

struct ErrorStats {
  std::size_t cells = 0;
  double median = 0, p90 = 0, max = 0;  // of |relative error|
};
// Statistics over all cells, or only rows whose photon count / 1000 is odd (held out of calibration)
// or even (fitted).
enum class RowSet { All, Odd, Even };
ErrorStats error_stats(const PaperTable& relative_errors, RowSet rows);
bool row_in_set(std::int64_t photons, RowSet rows);

// The sweep's frames per second and mean frame time, cell by cell in one table ("FPS / ms"), for a
// sweep compared with nothing: what the terminal shows after a physical, design or what-if run.
std::string sweep_result_markdown(const PaperTable& fps, const PaperTable& ms, const std::string& clock);
// Markdown: paper and simulated values side by side with the error per cell.
std::string side_by_side_markdown(const PaperTable& paper, const PaperTable& simulated, const std::string& title,
                                  int precision);

double percentile(std::vector<double> values, double p);

}  // namespace gisim
