#pragma once
// Model files (platforms, devices) give every parameter as {"value", "unit", "origin"}: where the
// number comes from is part of the data. This reads and writes such blocks against a spec.
#include "json_reader.hpp"

#include <map>
#include <string>
#include <vector>

namespace gisim {

struct DocumentedParameter {
  double value = 0.0;
  std::string unit;
  std::string origin;
};

// One parameter as the loader reads it and as the READMEs' generated tables show it.
struct ParameterSpec {
  const char* name;
  const char* unit;
  double lo, hi;
  const char* meaning;
};

// Reads every parameter of `specs` from `block` (all required, unknown keys rejected).
std::map<std::string, DocumentedParameter> read_documented_parameters(const JsonObjectReader& block,
                                                                      const std::vector<ParameterSpec>& specs);
nlohmann::ordered_json documented_parameters_json(const std::map<std::string, DocumentedParameter>& parameters,
                                                  const std::vector<ParameterSpec>& specs);

}  // namespace gisim
