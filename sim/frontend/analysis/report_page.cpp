#include "frontend/analysis/report_page.hpp"

#include "frontend/analysis/run_warnings.hpp"

#include <cstdio>
#include <sstream>

namespace gisim {

std::string html_escaped(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

namespace {

std::string figure(double value, const char* format) {
  char text[64];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

}  // namespace

std::string plain_report_html(const ReportFacts& f, const std::string& why_no_plots) {
  const std::string clock = f.cells.empty() ? "simulated" : f.cells.front().clock;
  bool accuracy = false;
  for (const auto& c : f.cells) accuracy = accuracy || (c.accuracy && c.accuracy->points > 0);
  std::ostringstream s;
  s << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>gisim run "
    << html_escaped(f.scenario_name) << "</title>\n"
    << "<style>body{font-family:sans-serif;margin:1.5em}table{border-collapse:collapse}"
       "td,th{border:1px solid #bbb;padding:2px 8px;text-align:right}th{background:#eee}</style>\n"
    << "</head><body>\n<h1>gisim run " << html_escaped(f.scenario_name) << (f.partial ? " (partial)" : "")
    << "</h1>\n<p class=\"no-plots\">A plain page written by gisim: " << html_escaped(why_no_plots)
    << ". It has the cells' table only; the CSVs beside it hold every figure.</p>\n";
  s << "<h2>Cells</h2>\n<table id=\"cells\"><thead><tr><th>slaves</th><th>photons</th><th>frames</th>"
    << "<th>mean frame time, ms (" << clock << " clock)</th><th>FPS, frames per " << clock << " second</th>";
  if (accuracy) s << "<th>photon-map RMS relative error</th>";
  s << "</tr></thead><tbody>\n";
  for (const auto& c : f.cells) {
    s << "<tr><td>" << c.machines << "</td><td>" << c.photons << "</td><td>" << c.frames << "</td><td>"
      << figure(c.mean_ms, "%.3f") << "</td><td>" << figure(c.fps, "%.2f") << "</td>";
    if (accuracy)
      s << "<td>" << (c.accuracy && c.accuracy->points > 0 ? figure(c.accuracy->rms_rel_error, "%.4f") : "not measured")
        << "</td>";
    s << "</tr>\n";
  }
  s << "</tbody></table>\n";
  const auto groups = group_warnings(f.warnings);
  if (!groups.empty()) {
    s << "<h2>Warnings</h2>\n<ul id=\"warnings\">\n";
    for (const auto& g : groups)
      s << "<li>" << (g.count > 1 ? std::to_string(g.count) + " alike, the first: " : "") << html_escaped(g.first)
        << "</li>\n";
    s << "</ul>\n";
  }
  s << "<h2>Scenario and platform</h2>\n<p>Scenario: " << html_escaped(f.scenario_file)
    << "<br>Platform: " << html_escaped(f.platform_file) << "<br>Back end: " << html_escaped(f.backend)
    << "</p>\n</body></html>\n";
  return s.str();
}

}  // namespace gisim
