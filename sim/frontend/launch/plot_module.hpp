#pragma once
// The plots and report.html of a result folder. The plotting module (tools/plot_results.py in
// gisim's data folder, matplotlib) draws them where Python and matplotlib are present; elsewhere
// gisim writes report.html itself, the cells' table only (frontend/analysis/report_page.hpp). The
// CSVs are written before either, so a missing plot never costs a result.
//
// The interpreter: GISIM_PYTHON, else /usr/bin/python3 (Debian's, which python3-matplotlib
// serves), else python3 on PATH. GISIM_PLOTS=off skips the module (the tests' default, to keep
// the suite fast); the plain page is still written. The module may take GISIM_PLOT_TIMEOUT_S wall
// seconds (default 300); past that it is stopped and the plain page written.
#include "frontend/analysis/report_page.hpp"

#include <string>
#include <vector>

namespace gisim {

// Writes the plots and `folder`/report.html. Returns one line for the terminal when the plots could
// not be drawn (no interpreter, no matplotlib, the module failed or ran out of time), saying why
// and what to install;
// empty when they were drawn or turned off.
std::string write_plots_and_report(const std::string& folder, const ReportFacts& facts);

struct PlotToolRun {
  bool drawn = false;
  std::string why;            // why not, when not drawn
  bool worth_saying = false;  // not drawn for a reason other than GISIM_PLOTS=off
};

// Runs the plotting tool at `tool_path` (relative to gisim's data folder) with `arguments`, under
// the interpreter below; what happened.
PlotToolRun run_plotting_tool(const std::string& tool_path, const std::vector<std::string>& arguments);

// The interpreter the plotting module would run under ("" when none is found).
std::string plotting_interpreter();

}  // namespace gisim
