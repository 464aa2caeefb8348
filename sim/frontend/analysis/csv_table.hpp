#pragma once
// The one writer of every CSV table gisim writes (RFC 4180): integers as integers, floating point
// at the shortest precision that reads back to the same value, text quoted where it must be.
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

namespace gisim {

// One field's text.
std::string csv_integer(std::int64_t value);
std::string csv_integer(std::uint64_t value);
// The fewest significant digits (15, 16 or 17, %g-style) that parse back to exactly `value`;
// "inf", "-inf" and "nan" for the non-finite.
std::string csv_number(double value);
// A float's own shortest round trip (6 to 9 digits), not its widened double's.
std::string csv_number(float value);
// Quoted, with inner quotes doubled, when it holds a comma, a quote, a line break or an edge space.
std::string csv_text(const std::string& value);

// A table built row by row; every row must have one field per column.
class CsvTable {
 public:
  explicit CsvTable(const std::vector<std::string>& columns);

  template <typename Integer, std::enable_if_t<std::is_integral_v<Integer> && !std::is_same_v<Integer, bool>, int> = 0>
  CsvTable& add(Integer value) {
    if constexpr (std::is_signed_v<Integer>) return add_field(csv_integer(std::int64_t(value)));
    else return add_field(csv_integer(std::uint64_t(value)));
  }
  CsvTable& add(double value) { return add_field(csv_number(value)); }
  CsvTable& add(float value) { return add_field(csv_number(value)); }
  CsvTable& add(const std::string& value) { return add_field(csv_text(value)); }
  CsvTable& add(const char* value) { return add_field(csv_text(value)); }
  // A field left empty: a figure that does not exist for this row.
  CsvTable& add_empty() { return add_field(""); }
  // A number, or an empty field where it is NaN (no figure).
  CsvTable& add_or_empty(double value);

  // Ends the row; throws std::logic_error when it has fewer or more fields than columns.
  CsvTable& end_row();
  // The table's text; throws std::logic_error while a row is unfinished.
  std::string str() const;

 private:
  CsvTable& add_field(const std::string& text);

  std::size_t columns_;
  std::size_t fields_in_row_ = 0;
  std::string text_;
};

}  // namespace gisim
