#pragma once
// report.html written by gisim itself, for when the plotting module cannot run (no Python, no
// matplotlib): one self-contained page with the cells' table, the warnings grouped with their
// counts, the scenario and the platform, and a line saying why it has no plots. The full page,
// with the plots and renders inlined, is the plotting module's (tools/gisim_tools/report.py).
#include "frontend/analysis/cell_summary.hpp"

#include <string>
#include <vector>

namespace gisim {

struct ReportFacts {
  std::string scenario_name, scenario_file, platform_file, backend;
  std::vector<CellSummary> cells;
  std::vector<std::string> warnings;
  bool partial = false;  // the run ended early: only its completed cells are here
};

std::string plain_report_html(const ReportFacts& facts, const std::string& why_no_plots);

// Text made safe inside HTML elements and attribute values.
std::string html_escaped(const std::string& text);

}  // namespace gisim
