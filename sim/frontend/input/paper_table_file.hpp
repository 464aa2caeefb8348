#pragma once
// A table in the paper's CSV layout (photons down, machines_1..machines_N across), read. Input, not
// analysis: validate reads a compared table before anything runs (paper_table_csv writes one).
#include <cstdint>
#include <string>
#include <vector>

namespace gisim {

struct PaperTable {
  std::vector<std::int64_t> photons;        // rows
  std::vector<int> machines;                // columns
  std::vector<std::vector<double>> values;  // values[row][column]
};

PaperTable load_paper_table(const std::string& path);

}  // namespace gisim
