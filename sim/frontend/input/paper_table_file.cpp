#include "frontend/input/paper_table_file.hpp"

#include "json_reader.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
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

}  // namespace gisim
