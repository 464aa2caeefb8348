#include "frontend/advise/accuracy_model.hpp"

#include "json_reader.hpp"

#include <gsl/gsl_fit.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <stdexcept>
#include <utility>

namespace gisim {

double PowerLaw::at(double photons) const { return a * std::pow(photons, -b); }

PowerLaw fit_power_law(const std::vector<ErrorSample>& samples) {
  std::vector<double> x, y;
  std::set<std::int64_t> counts;
  for (const auto& s : samples) {
    if (!(s.rms_rel_error > 0) || s.photons <= 0)
      throw InputError("accuracy model: the map of " + std::to_string(s.photons) +
                       " photons has no positive error to fit (" + std::to_string(s.rms_rel_error) + ")");
    x.push_back(std::log(double(s.photons)));
    y.push_back(std::log(s.rms_rel_error));
    counts.insert(s.photons);
  }
  if (counts.size() < 2) throw InputError("accuracy model: a power law needs maps of at least two photon counts");
  double c0 = 0, c1 = 0, cov00 = 0, cov01 = 0, cov11 = 0, sumsq = 0;
  gsl_fit_linear(x.data(), 1, y.data(), 1, x.size(), &c0, &c1, &cov00, &cov01, &cov11, &sumsq);
  return {std::exp(c0), -c1};
}

HeldOutCheck check_held_out(const PowerLaw& law, const ErrorSample& held_out, double tolerance) {
  HeldOutCheck c;
  c.measured = held_out;
  c.predicted = law.at(double(held_out.photons));
  c.relative_miss = held_out.rms_rel_error > 0 ? std::abs(c.predicted / held_out.rms_rel_error - 1) : INFINITY;
  c.tolerance = tolerance;
  return c;
}

double model_margin(const RuleErrorModel& m, const std::string& wire_format) {
  double margin = m.held_out.relative_miss;
  for (const auto& s : m.fitted)
    if (s.rms_rel_error > 0) margin = std::max(margin, std::abs(m.law.at(double(s.photons)) / s.rms_rel_error - 1));
  return margin + (wire_format == "compact" ? m.compact_spread : 0.0);
}

void set_compact_factor(RuleErrorModel& m, const std::vector<ErrorSample>& float_maps,
                        const std::vector<ErrorSample>& compact_maps) {
  std::vector<double> ratios;
  for (const auto& c : compact_maps)
    for (const auto& f : float_maps)
      if (f.photons == c.photons && f.rms_rel_error > 0 && c.rms_rel_error > 0)
        ratios.push_back(c.rms_rel_error / f.rms_rel_error);
  m.compact_samples = compact_maps;
  m.compact_factor = 0;  // none measured: the rule is unusable (rule_model_problem)
  m.compact_spread = 0;
  if (ratios.empty()) return;
  double log_sum = 0;
  for (double r : ratios) log_sum += std::log(r);
  m.compact_factor = std::exp(log_sum / double(ratios.size()));
  for (double r : ratios) m.compact_spread = std::max(m.compact_spread, std::abs(r / m.compact_factor - 1));
}

std::string rule_model_problem(const RuleErrorModel& m) {
  char text[320];
  if (!m.held_out.passed()) {
    std::snprintf(text, sizeof text,
                  "%s: the fitted law predicts %.4g at the held-out %lld photons, the map measured %.4g: a miss of "
                  "%.1f %%, more than the %.1f %% tolerance",
                  m.rule.c_str(), m.held_out.predicted, static_cast<long long>(m.held_out.measured.photons),
                  m.held_out.measured.rms_rel_error, 100 * m.held_out.relative_miss, 100 * m.held_out.tolerance);
    return text;
  }
  if (!(m.law.b > 0)) {
    std::snprintf(text, sizeof text, "%s: the error does not fall with photons (exponent b = %.3g)", m.rule.c_str(),
                  m.law.b);
    return text;
  }
  if (!(m.compact_factor > 0)) return m.rule + ": no compact-format factor was measured";
  return "";
}

std::optional<double> measured_error(const RuleErrorModel& m, const std::string& wire_format, std::int64_t photons) {
  for (const auto& s : wire_format == "compact" ? m.measured_compact : m.measured)
    if (s.photons == photons) return s.rms_rel_error;
  return std::nullopt;
}

AccuracyModel::AccuracyModel(std::vector<RuleErrorModel> rules) : rules_(std::move(rules)) {}

std::vector<std::string> AccuracyModel::usable_rules() const {
  std::vector<std::string> out;
  for (const auto& r : rules_)
    if (rule_model_problem(r).empty()) out.push_back(r.rule);
  return out;
}

const RuleErrorModel& AccuracyModel::rule_model(const std::string& rule) const {
  for (const auto& r : rules_)
    if (r.rule == rule) return r;
  throw std::logic_error("accuracy model: no rule " + rule);
}

RuleErrorModel& AccuracyModel::rule_model(const std::string& rule) {
  return const_cast<RuleErrorModel&>(std::as_const(*this).rule_model(rule));
}

void AccuracyModel::add_measured(const std::string& rule, const std::string& wire_format, const ErrorSample& map) {
  RuleErrorModel& m = rule_model(rule);
  if (!measured_error(m, wire_format, map.photons))
    (wire_format == "compact" ? m.measured_compact : m.measured).push_back(map);
}

double AccuracyModel::predicted_error(const std::string& rule, const std::string& wire_format,
                                      std::int64_t photons) const {
  const RuleErrorModel& m = rule_model(rule);
  if (const auto e = measured_error(m, wire_format, photons)) return *e;
  return m.law.at(double(photons)) * (wire_format == "compact" ? m.compact_factor : 1.0);
}

double AccuracyModel::error_bound(const std::string& rule, const std::string& wire_format, std::int64_t photons) const {
  const RuleErrorModel& m = rule_model(rule);
  if (const auto e = measured_error(m, wire_format, photons)) return *e;
  return predicted_error(rule, wire_format, photons) * (1 + model_margin(m, wire_format));
}

std::optional<std::size_t> AccuracyModel::fewest_on_axis(const std::string& rule, const std::string& wire_format,
                                                         double max_error,
                                                         const std::vector<std::int64_t>& axis) const {
  if (!rule_model_problem(rule_model(rule)).empty()) return std::nullopt;
  for (std::size_t i = 0; i < axis.size(); ++i)
    if (error_bound(rule, wire_format, axis[i]) <= max_error) return i;
  return std::nullopt;
}

}  // namespace gisim
