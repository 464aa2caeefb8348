#pragma once
// The advisor's model of a scene's photon-map error: per density rule, a power law e = a N^-b in
// the photon count N, fitted in log space to a few measured maps and checked on one more map it was
// not fitted to. The float wire format gives the same map whatever the design and the slave count,
// so the law holds for every design; the compact format's quantised positions change the map, so
// its error is the float law times a factor measured once per rule.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace gisim {

struct ErrorSample {
  std::int64_t photons = 0;
  double rms_rel_error = 0;  // the map's RMS relative error at the accuracy points
};

struct PowerLaw {
  double a = 0, b = 0;  // e = a * N^-b
  double at(double photons) const;
};

// Least squares of log e on log N (GSL). InputError when fewer than two distinct counts or an error
// that is not positive.
PowerLaw fit_power_law(const std::vector<ErrorSample>& samples);

struct HeldOutCheck {
  ErrorSample measured;
  double predicted = 0;
  double relative_miss = 0;  // |predicted / measured - 1|
  double tolerance = 0;
  bool passed() const { return relative_miss <= tolerance; }
};

HeldOutCheck check_held_out(const PowerLaw& law, const ErrorSample& held_out, double tolerance);

struct RuleErrorModel {
  std::string rule;  // its label, e.g. "growing_k(20@1000^0.5)"
  PowerLaw law;      // float wire format
  std::vector<ErrorSample> fitted;
  HeldOutCheck held_out;
  // The compact format's error over the float's at the same photons: the geometric mean over the
  // fitted counts, and how far the ratio at any of them strays from it (added to the margin).
  double compact_factor = 1;
  double compact_spread = 0;
  std::vector<ErrorSample> compact_samples;  // the compact maps it was measured on
  // Every map measured on the 1-slave blocking master (fitted, held out, and near the target), per
  // wire format: at these counts the measurement stands instead of the law. The float map is the
  // same for every design and slave count; a compact map differs a little between them, which the
  // verification's full runs check.
  std::vector<ErrorSample> measured, measured_compact;
};

// The map of `wire_format` measured at `photons`, if it was.
std::optional<double> measured_error(const RuleErrorModel& model, const std::string& wire_format, std::int64_t photons);

// How far the law may be off, relative: the larger of its held-out miss and its largest miss at
// the maps it was fitted to, plus the compact factor's spread for the compact format. The advisor
// asks the law's prediction times (1 + margin) to meet a target.
double model_margin(const RuleErrorModel& model, const std::string& wire_format = "float");

// The compact factor and its spread from compact maps at some of the float maps' counts.
void set_compact_factor(RuleErrorModel& model, const std::vector<ErrorSample>& float_maps,
                        const std::vector<ErrorSample>& compact_maps);

// What limits each rule's use: "" when the rule may be used, else why not (a failed held-out check,
// an error that does not fall with photons).
std::string rule_model_problem(const RuleErrorModel& model);

class AccuracyModel {
 public:
  explicit AccuracyModel(std::vector<RuleErrorModel> rules);
  const std::vector<RuleErrorModel>& rules() const { return rules_; }
  // The rules whose model passed its checks.
  std::vector<std::string> usable_rules() const;
  // The measured map's error where there is one, else the law's.
  double predicted_error(const std::string& rule, const std::string& wire_format, std::int64_t photons) const;
  // The prediction times (1 + model_margin), or a measured map's error as it is: what the advisor
  // holds against a target.
  double error_bound(const std::string& rule, const std::string& wire_format, std::int64_t photons) const;
  // The index of the fewest photons on `axis` (ascending counts) whose error bound is at most
  // `max_error`; none when no count meets it or the rule is unusable. Every count
  // is looked at: where maps were measured their errors stand for the law's, and a measured map may
  // meet the target below a count whose law-with-margin misses it, so the bound need not fall
  // monotonically along the axis.
  std::optional<std::size_t> fewest_on_axis(const std::string& rule, const std::string& wire_format, double max_error,
                                            const std::vector<std::int64_t>& axis) const;
  // Adds a map measured at some count (RuleErrorModel::measured, measured_compact).
  void add_measured(const std::string& rule, const std::string& wire_format, const ErrorSample& map);
  // The model of `rule` (std::logic_error when there is none).
  const RuleErrorModel& rule_model(const std::string& rule) const;

 private:
  RuleErrorModel& rule_model(const std::string& rule);
  std::vector<RuleErrorModel> rules_;
};

}  // namespace gisim
