#include "frontend/analysis/csv_table.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>
#include <system_error>

namespace gisim {

namespace {

template <typename Integer>
std::string integer_text(Integer value) {
  char buffer[24];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, r.ptr);
}

// Tries each precision in turn; to_chars and from_chars ignore the locale, so a decimal point is always '.'.
template <typename Floating>
std::string shortest_round_trip(Floating value, int from_digits, int to_digits) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[64];
  std::to_chars_result r{};
  for (int digits = from_digits; digits <= to_digits; ++digits) {
    r = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::general, digits);
    Floating back = 0;
    const auto parsed = std::from_chars(buffer, r.ptr, back);
    if (parsed.ec == std::errc() && back == value) break;
  }
  return std::string(buffer, r.ptr);
}

}  // namespace

std::string csv_integer(std::int64_t value) { return integer_text(value); }
std::string csv_integer(std::uint64_t value) { return integer_text(value); }
std::string csv_number(double value) { return shortest_round_trip(value, 15, 17); }
std::string csv_number(float value) { return shortest_round_trip(value, 6, 9); }

std::string csv_text(const std::string& value) {
  const bool quoted = value.find_first_of(",\"\r\n") != std::string::npos ||
                      (!value.empty() && (value.front() == ' ' || value.back() == ' '));
  if (!quoted) return value;
  std::string out = "\"";
  for (char c : value) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

CsvTable::CsvTable(const std::vector<std::string>& columns) : columns_(columns.size()) {
  if (columns.empty()) throw std::logic_error("CSV table without columns");
  for (const auto& c : columns) add(c);
  end_row();
}

CsvTable& CsvTable::add_or_empty(double value) { return std::isnan(value) ? add_empty() : add(value); }

CsvTable& CsvTable::add_field(const std::string& text) {
  if (fields_in_row_ == columns_)
    throw std::logic_error("CSV row has more fields than the " + std::to_string(columns_) + " columns");
  if (fields_in_row_ > 0) text_ += ',';
  text_ += text;
  ++fields_in_row_;
  return *this;
}

CsvTable& CsvTable::end_row() {
  if (fields_in_row_ != columns_)
    throw std::logic_error("CSV row has " + std::to_string(fields_in_row_) + " fields, the table " +
                           std::to_string(columns_) + " columns");
  text_ += '\n';
  fields_in_row_ = 0;
  return *this;
}

std::string CsvTable::str() const {
  if (fields_in_row_ != 0) throw std::logic_error("CSV table read while a row is unfinished");
  return text_;
}

}  // namespace gisim
