#include "frontend/analysis/paper_table.hpp"

#include "json_reader.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace gisim {

namespace {
std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  std::string field;
  while (std::getline(s, field, ',')) out.push_back(field);
  return out;
}
}  // namespace

PaperTable load_paper_table(const std::string& path) {
  std::istringstream in(read_text_file(path));
  std::string line;
  if (!std::getline(in, line)) throw InputError(path + ": empty table");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const auto header = split_csv(line);
  PaperTable t;
  if (header.size() < 2 || header[0] != "photons")
    throw InputError(path + ": line 1: expected header \"photons,machines_1,...\"");
  const auto whole_number = [](const std::string& text, long long lo, long long hi, long long& out) {
    char* end = nullptr;
    errno = 0;
    out = text.empty() ? 0 : std::strtoll(text.c_str(), &end, 10);
    return !text.empty() && errno == 0 && *end == '\0' && out >= lo && out <= hi;
  };
  for (std::size_t i = 1; i < header.size(); ++i) {
    long long m = 0;
    if (header[i].rfind("machines_", 0) != 0 || !whole_number(header[i].substr(9), 1, 1 << 20, m))
      throw InputError(path + ": line 1: column \"" + header[i].substr(0, 40) +
                       "\" is not machines_<N>; allowed: N in [1, 1048576]");
    t.machines.push_back(int(m));
  }
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const auto fields = split_csv(line);
    if (fields.size() != header.size())
      throw InputError(path + ": line " + std::to_string(line_no) + ": expected " + std::to_string(header.size()) +
                       " fields, got " + std::to_string(fields.size()));
    long long photons = 0;
    if (!whole_number(fields[0], 1, 1LL << 31, photons))
      throw InputError(path + ": line " + std::to_string(line_no) + ": photons \"" + fields[0].substr(0, 40) +
                       "\"; allowed: an integer in [1, 2147483648]");
    t.photons.push_back(photons);
    std::vector<double> row;
    for (std::size_t i = 1; i < fields.size(); ++i) {
      // Relative errors divide by the paper's value: it must be a positive finite number.
      char* end = nullptr;
      const double x = fields[i].empty() ? NAN : std::strtod(fields[i].c_str(), &end);
      if (fields[i].empty() || *end != '\0' || !std::isfinite(x) || !(x > 0.0))
        throw InputError(path + ": line " + std::to_string(line_no) + ": value \"" + fields[i].substr(0, 40) +
                         "\"; allowed: a positive finite number");
      row.push_back(x);
    }
    t.values.push_back(row);
  }
  if (t.photons.empty()) throw InputError(path + ": no rows after the header; allowed: at least one row");
  return t;
}

std::string paper_table_csv(const PaperTable& t, int precision) {
  std::ostringstream s;
  s << "photons";
  for (int m : t.machines) s << ",machines_" << m;
  s << "\n" << std::fixed << std::setprecision(precision);
  for (std::size_t r = 0; r < t.photons.size(); ++r) {
    s << t.photons[r];
    for (double v : t.values[r]) s << "," << v;
    s << "\n";
  }
  return s.str();
}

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

std::string side_by_side_markdown(const PaperTable& paper, const PaperTable& sim, const std::string& title,
                                  int precision) {
  const PaperTable e = relative_error(sim, paper);
  std::ostringstream s;
  s << "### " << title << "\n\nEach cell: paper / simulated (relative error of the simulation).\n\n| photons |";
  for (int m : paper.machines) s << " " << m << " |";
  s << "\n|---:|";
  for (std::size_t i = 0; i < paper.machines.size(); ++i) s << "---:|";
  s << "\n";
  for (std::size_t r = 0; r < paper.photons.size(); ++r) {
    s << "| " << paper.photons[r] << " |";
    for (std::size_t c = 0; c < paper.machines.size(); ++c)
      s << " " << std::fixed << std::setprecision(precision) << paper.values[r][c] << " / " << sim.values[r][c]
        << " (" << std::showpos << std::setprecision(0) << e.values[r][c] * 100 << "%" << std::noshowpos << ") |";
    s << "\n";
  }
  const auto all = error_stats(e, RowSet::All), odd = error_stats(e, RowSet::Odd);
  s << std::fixed << std::setprecision(1) << "\n|relative error| over all " << all.cells
    << " cells: median " << all.median * 100 << "%, 90th percentile " << all.p90 * 100 << "%, max "
    << all.max * 100 << "%; held-out odd rows (" << odd.cells << " cells): median " << odd.median * 100
    << "%, 90th percentile " << odd.p90 * 100 << "%.\n";
  return s.str();
}

}  // namespace gisim
