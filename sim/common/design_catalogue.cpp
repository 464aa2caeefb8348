#include "common/design_catalogue.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace gisim {

// Each implementation file's facts (its own function, GISIM_DESIGN_FACTS_ONLY in the front end).
namespace design_facts {
#define GISIM_DESIGN(stem) DesignFacts stem();
#include "design_list.inc"
#undef GISIM_DESIGN
}  // namespace design_facts

const std::vector<DesignFacts>& design_catalogue() {
  static const std::vector<DesignFacts> catalogue{
#define GISIM_DESIGN(stem) design_facts::stem(),
#include "design_list.inc"
#undef GISIM_DESIGN
  };
  return catalogue;
}

bool runs_traffic(const DesignFacts& facts, const std::string& traffic) {
  return std::find(facts.traffic.begin(), facts.traffic.end(), traffic) != facts.traffic.end();
}

const DesignFacts* find_design(const std::string& distribution, const std::string& variant,
                               const std::string& traffic) {
  for (const DesignFacts& f : design_catalogue())
    if (f.distribution == distribution && f.variant == variant && runs_traffic(f, traffic)) return &f;
  return nullptr;
}

namespace {
std::vector<const char*> distinct(const std::string DesignFacts::*field) {
  std::vector<const char*> out;
  for (const DesignFacts& f : design_catalogue()) {
    const std::string& v = f.*field;
    if (v.empty() || std::any_of(out.begin(), out.end(), [&](const char* o) { return v == o; })) continue;
    out.push_back(v.c_str());
  }
  return out;
}
}  // namespace

std::vector<const char*> distribution_choices() { return distinct(&DesignFacts::distribution); }
std::vector<const char*> variant_choices() { return distinct(&DesignFacts::variant); }

namespace {
std::string design_words(const DesignFacts& f) {
  return f.variant.empty() ? f.distribution : f.distribution + " (" + f.variant + ")";
}
std::string joined(const std::vector<std::string>& words) {
  std::vector<std::string> said;
  std::string out;
  for (const std::string& w : words) {
    if (std::find(said.begin(), said.end(), w) != said.end()) continue;
    said.push_back(w);
    out += (out.empty() ? "" : ", ") + w;
  }
  return out;
}
}  // namespace

std::string designs_running(const std::string& traffic) {
  std::vector<std::string> names;
  for (const DesignFacts& f : design_catalogue())
    if (runs_traffic(f, traffic)) names.push_back(design_words(f));
  return joined(names);
}

std::string traffic_models_of(const std::string& distribution, const std::string& variant) {
  std::vector<std::string> models;
  for (const DesignFacts& f : design_catalogue())
    if (f.distribution == distribution && f.variant == variant)
      models.insert(models.end(), f.traffic.begin(), f.traffic.end());
  return joined(models);
}

bool is_design_key(const std::string& key) {
  for (const DesignFacts& f : design_catalogue())
    if (design_takes_key(f, key)) return true;
  return false;
}

bool design_takes_key(const DesignFacts& facts, const std::string& key) {
  return std::find(facts.own_keys.begin(), facts.own_keys.end(), key) != facts.own_keys.end();
}

int first_tag(const DesignFacts& facts) {
  const auto& all = design_catalogue();
  for (std::size_t i = 0; i < all.size(); ++i)
    if (all[i].source == facts.source) {
      if (facts.tags > kTagBlock)
        throw std::logic_error(facts.source + ": " + std::to_string(facts.tags) + " MPI tags; a design has at most " +
                               std::to_string(kTagBlock));
      for (int tag : facts.payload_tags)
        if (tag < 0 || tag >= facts.tags)
          throw std::logic_error(facts.source + ": payload tag " + std::to_string(tag) + " is not one of its " +
                                 std::to_string(facts.tags) + " tags");
      if (runs_traffic(facts, "sampled") && facts.payload_tags.empty())
        throw std::logic_error(facts.source + ": runs traffic \"sampled\" but names no payload tag to scale");
      return kSharedTags + kTagBlock * int(i);
    }
  throw std::logic_error(facts.source + ": design " + facts.design + " is not in the catalogue");
}

namespace {
std::string joined_code(const std::vector<std::string>& words) {
  std::string out;
  for (const std::string& w : words) out += (out.empty() ? "" : "`, `") + w;
  return out;
}
}  // namespace

std::string design_table() {
  std::ostringstream s;
  s << "| results name | `cycle.distribution` | `cycle.traffic` | file (under `sim/`) | who sends a photon where | "
       "when a frame ends | what a slave holds |\n|---|---|---|---|---|---|---|\n";
  for (const DesignFacts& f : design_catalogue())
    s << "| `" << (f.results_name.empty() ? f.design : f.results_name) << "` | `" << f.distribution << "`"
      << (f.variant.empty() ? "" : " + `variant: " + f.variant + "`") << " | `" << joined_code(f.traffic) << "` | `"
      << f.source << "` | " << f.sends << " | " << f.frame_ends << " | " << f.holds << " |\n";
  return s.str();
}

}  // namespace gisim
