#include "density_rule.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace gisim {

const char* density_rule_name(DensityRuleKind kind) {
  switch (kind) {
    case DensityRuleKind::FixedK:
      return "fixed_k";
    case DensityRuleKind::GrowingK:
      return "growing_k";
    case DensityRuleKind::FixedRadius:
      return "fixed_radius";
    case DensityRuleKind::ShrinkingRadius:
      return "shrinking_radius";
  }
  return "?";
}

std::string density_rule_label(const DensityRule& rule) {
  std::ostringstream s;
  s << density_rule_name(rule.kind) << "(";
  if (rule.kind == DensityRuleKind::FixedK) s << rule.k;
  if (rule.kind == DensityRuleKind::GrowingK) s << rule.k << "@" << rule.reference_photons << "^" << rule.exponent;
  if (rule.kind == DensityRuleKind::FixedRadius) s << rule.radius;
  if (rule.kind == DensityRuleKind::ShrinkingRadius)
    s << rule.radius << "@" << rule.reference_photons << "^" << rule.alpha;
  s << ")" << (rule.boundary_correction ? "+edge" : "");
  return s.str();
}

std::string density_rule_problem(const DensityRule& rule) {
  const bool radius_rule = rule.kind == DensityRuleKind::FixedRadius || rule.kind == DensityRuleKind::ShrinkingRadius;
  if (!radius_rule && rule.k < kMinDensityNeighbours)
    return "k = " + std::to_string(rule.k) +
           " neighbours: the k-NN estimate's variance is infinite below 3; allowed k >= 3";
  if (rule.kind == DensityRuleKind::GrowingK || rule.kind == DensityRuleKind::ShrinkingRadius)
    if (!(rule.reference_photons >= 1)) return "reference_photons must be >= 1";
  if (rule.kind == DensityRuleKind::ShrinkingRadius && !(rule.alpha > 0 && rule.alpha < 1))
    return "alpha must lie in (0, 1)";
  if (rule.kind == DensityRuleKind::GrowingK) {
    if (!(rule.exponent > 0 && rule.exponent <= 1)) return "exponent must lie in (0, 1]";
  }
  if (radius_rule && !(rule.radius > 0.f && std::isfinite(rule.radius)))
    return "radius must be a positive finite length (scene units)";
  return "";
}

float radius_for(const DensityRule& rule, double emitted) {
  if (rule.kind == DensityRuleKind::FixedRadius) return rule.radius;
  if (rule.kind != DensityRuleKind::ShrinkingRadius) return 0.f;
  return static_cast<float>(rule.radius * std::pow(emitted / rule.reference_photons, -(1 - rule.alpha) / 2));
}

std::uint32_t neighbours_for(const DensityRule& rule, double emitted) {
  if (rule.kind == DensityRuleKind::FixedRadius || rule.kind == DensityRuleKind::ShrinkingRadius) return 0;
  if (rule.kind == DensityRuleKind::FixedK) return rule.k;
  const double k = std::round(rule.k * std::pow(emitted / rule.reference_photons, rule.exponent));
  return static_cast<std::uint32_t>(std::max<double>(kMinDensityNeighbours, std::min(k, 1e9)));
}

IrradianceEstimate estimate_irradiance(const PhotonMap& map, Vec3 q, Vec3 n, const DensityRule& rule, double emitted,
                                       std::vector<Neighbour>& scratch, WorkCounters& counters) {
  if (const float r = radius_for(rule, emitted); r > 0.f) return map.irradiance_within(q, n, r, scratch, counters);
  return map.irradiance(q, n, neighbours_for(rule, emitted), scratch, counters);
}

}  // namespace gisim
