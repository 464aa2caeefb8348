#include "frontend/analysis/generated_docs.hpp"

#include "common/design_catalogue.hpp"
#include "frontend/input/platform_model.hpp"
#include "frontend/input/scenario_keys.hpp"
#include "json_reader.hpp"

#include <sstream>
#include <string>

namespace gisim {

namespace {

constexpr const char* kBegin = "<!-- generated: ";
constexpr const char* kEnd = "<!-- end generated -->";

// As the stream prints it (1e+12), unless that loses the value: 2147483647, not 2.14748e+09.
std::string bound_text(double v) {
  std::ostringstream s;
  s << v;
  if (std::stod(s.str()) == v) return s.str();
  std::ostringstream exact;
  exact.precision(17);
  exact << v;
  return exact.str();
}

std::string range_text(double lo, double hi) { return "[" + bound_text(lo) + ", " + bound_text(hi) + "]"; }

std::string parameter_table(const std::vector<ParameterSpec>& specs) {
  std::ostringstream s;
  s << "| parameter | unit | range | meaning |\n|---|---|---|---|\n";
  for (const auto& p : specs)
    s << "| `" << p.name << "` | " << p.unit << " | " << range_text(p.lo, p.hi) << " | " << p.meaning << " |\n";
  return s.str();
}

const char* type_text(KeyType t) {
  switch (t) {
    case KeyType::Integer:
      return "integer";
    case KeyType::Number:
      return "number";
    case KeyType::Boolean:
      return "boolean";
    case KeyType::String:
      return "string";
    case KeyType::Choice:
      return "string";
    case KeyType::Path:
      return "path";
    case KeyType::Series:
      return "list or `{from,to,step}`";
    case KeyType::Object:
      return "object";
  }
  return "?";
}

// The range or choices the loader checks, then what else it checks, in words.
std::string allowed_text(const ScenarioKey& k) {
  std::string out;
  if (k.type == KeyType::Integer || k.type == KeyType::Number) out = range_text(k.lo, k.hi);
  if (k.type == KeyType::Series) out = "each in " + range_text(k.lo, k.hi);
  for (const char* c : k.choices) out += (out.empty() ? "`\"" : ", `\"") + std::string(c) + "\"`";
  if (k.type == KeyType::Boolean) out = "`true`, `false`";
  if (out.empty() && !*k.condition) out = "any";
  if (*k.condition) out += (out.empty() ? "" : "; ") + std::string(k.condition);
  return out;
}

std::string default_text(const ScenarioKey& k) {
  if (k.fallback) return "`" + std::string(k.fallback) + "`";
  return k.absent ? k.absent : "required";
}

std::string scenario_keys_table() {
  std::ostringstream s;
  s << "| key | type | allowed | default | meaning |\n|---|---|---|---|---|\n";
  for (const ScenarioKey& k : scenario_keys())
    s << "| `" << k.path << "` | " << type_text(k.type) << " | " << allowed_text(k) << " | " << default_text(k) << " | "
      << k.meaning << " |\n";
  return s.str();
}

}  // namespace

std::string generated_block(const std::string& name) {
  if (name == "platform costs") return parameter_table(cost_parameter_specs());
  if (name == "scenario keys") return scenario_keys_table();
  if (name == "designs") return design_table();
  if (name == "platform oversubscription")
    return parameter_table(oversubscription_specs_of("switched_cluster", [](const char*) { return true; }));
  const std::string prefix = "platform ";
  if (name.rfind(prefix, 0) == 0) {
    const auto& specs = kind_parameter_specs(name.substr(prefix.size()));
    if (!specs.empty()) return parameter_table(specs);
  }
  throw InputError(
      "no generated table is called \"" + name +
      "\"; allowed: \"scenario keys\", \"designs\", \"platform costs\", \"platform oversubscription\", \"platform "
      "vm_host\", \"platform switched_cluster\", \"platform fat_tree_cluster\"");
}

std::string with_generated_blocks(const std::string& text, const std::string& file) {
  std::string out;
  std::size_t at = 0;
  for (;;) {
    const std::size_t begin = text.find(kBegin, at);
    if (begin == std::string::npos) break;
    const std::size_t name_start = begin + std::string(kBegin).size();
    const std::size_t line_end = text.find('\n', begin);
    const std::size_t end = text.find(kEnd, begin);
    if (line_end == std::string::npos || end == std::string::npos)
      throw InputError(file + ": a generated block opened at byte " + std::to_string(begin) + " has no \"" + kEnd +
                       "\"");
    // The name runs to " (" (the hint on how to regenerate) or to " -->".
    std::size_t name_end = text.find(" (", name_start);
    if (name_end == std::string::npos || name_end > line_end) name_end = text.find(" -->", name_start);
    const std::string name = text.substr(name_start, name_end - name_start);
    out += text.substr(at, line_end + 1 - at);
    try {
      out += generated_block(name);
    } catch (const InputError& e) {
      throw InputError(file + ": " + e.what());
    }
    at = end;
  }
  return out + text.substr(at);
}

}  // namespace gisim
