#include "common/documented_parameters.hpp"

#include <cmath>
#include <cstdint>
#include <string>

namespace gisim {

std::map<std::string, DocumentedParameter> read_documented_parameters(const JsonObjectReader& block,
                                                                      const std::vector<ParameterSpec>& specs) {
  std::map<std::string, DocumentedParameter> out;
  for (const auto& spec : specs) {
    const auto p = block.object(spec.name);
    DocumentedParameter value;
    value.value = p.number("value", spec.lo, spec.hi);
    // A byte count reaches SimGrid as an integer option: 3.5 B passed the range and aborted the run.
    if (std::string(spec.unit) == "B" && value.value != std::floor(value.value))
      p.fail("value", "is not a whole number of bytes; allowed: an integer in [" +
                          std::to_string(std::int64_t(spec.lo)) + ", " + std::to_string(std::int64_t(spec.hi)) + "]");
    value.unit = p.choice("unit", {spec.unit});
    value.origin = p.string("origin");
    if (value.origin.empty())
      p.fail("origin", "must say where the value comes from (paper, calibration, datasheet, measurement, assumption)");
    p.finish();
    out[spec.name] = value;
  }
  block.finish();
  return out;
}

nlohmann::ordered_json documented_parameters_json(const std::map<std::string, DocumentedParameter>& parameters,
                                                  const std::vector<ParameterSpec>& specs) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const auto& spec : specs) {
    const auto& p = parameters.at(spec.name);
    j[spec.name] = {{"value", p.value}, {"unit", p.unit}, {"origin", p.origin}};
  }
  return j;
}

}  // namespace gisim
