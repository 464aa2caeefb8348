#pragma once
// The advisor's search over design x slaves x photons x wire format x density rule x platform. Error
// falls with photons and frame time rises with them, so the fewest photons meeting the error target
// (the first count of the photon axis the accuracy model says meets it) are also the fastest: per
// (platform, design, wire format) the search walks slave counts up (powers of two) at those photons
// and evaluates only the frame time, stopping a walk once its frame time stops falling (more slaves
// past that point are dominated) and, when the fewest slaves are wanted, once a slave count has a
// configuration meeting both targets; when no photon count reaches the error target, once the
// nearest three are certain.
// The frame time comes from a SpeedEvaluator: the simulator (simulated_evaluator.hpp) or, in tests,
// a synthetic one.
#include "frontend/advise/accuracy_model.hpp"

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace gisim {

struct SpeedQuery {
  std::string design;    // the design's results name (master_blocking, peer_to_peer, ...)
  std::string platform;  // its file
  int slaves = 0;
  std::int64_t photons = 0;
  std::string wire_format;
  bool operator<(const SpeedQuery& o) const;
};

struct SpeedEstimate {
  double frame_ms = 0;           // mean frame time, simulated clock, ms
  double model_error_bound = 0;  // relative bound on frame_ms from the traffic model that gave it
  std::string traffic;           // "physical" or "sampled"
  std::string bound;             // what bounds the frame (frame_bound.hpp)
  std::string refused;           // not runnable, and why ("" when it ran)
};

class SpeedEvaluator {
 public:
  virtual ~SpeedEvaluator() = default;
  virtual SpeedEstimate estimate(const SpeedQuery& query) = 0;
};

struct Candidate {
  SpeedQuery config;
  std::string density_rule;
  double predicted_error = 0;
  double error_bound = 0;  // predicted_error with the accuracy model's margin: what meets the target
  SpeedEstimate speed;
  bool meets_error = false;
  double fps() const { return speed.frame_ms > 0 ? 1000.0 / speed.frame_ms : 0.0; }
  // The frame rate the traffic model's bound still guarantees: what meets the target.
  double fps_bound() const { return fps() / (1 + speed.model_error_bound); }
  bool ran() const { return speed.refused.empty(); }
};

enum class Objective { Slaves, FrameMs, Error };
Objective objective_named(const std::string& name);  // "slaves", "frame_ms", "error"
const char* objective_name(Objective objective);

struct Targets {
  double fps = 0;
  double max_error = 0;
  Objective objective = Objective::Slaves;
};

bool meets_targets(const Candidate& c, const Targets& t);

struct SearchSpace {
  std::vector<std::string> designs, platforms, wire_formats;
  std::vector<int> slaves;            // ascending
  std::vector<std::int64_t> photons;  // the photon axis, ascending: the only counts the search answers with
  std::string photons_described;      // how the axis was given, for the report
  double wall_budget_s = 0;           // 0: none; the search stops evaluating once its wall time passes it
  std::int64_t min_photons() const { return photons.front(); }
  std::int64_t max_photons() const { return photons.back(); }
};

// Photon counts at two significant digits (1,000, 1,100, ..., 9,900, 10,000, 11,000, ...): the
// resolution the search answers in when it is given a range.
std::int64_t round_up_photons(std::int64_t photons);
// Every such count in [min, max].
std::vector<std::int64_t> photon_axis(std::int64_t min, std::int64_t max);
// designs x slaves x photons x wire formats x density rules x platforms.
std::uint64_t grid_size(const SearchSpace& space, std::size_t density_rules);

struct SearchResult {
  std::vector<Candidate> evaluated;  // every configuration evaluated, in the search's order
  std::vector<Candidate> ranked;     // those meeting both targets, best first for the objective
  std::vector<Candidate> pareto;     // evaluated ones no other beats on FPS, error and slaves at once
  std::vector<Candidate> nearest;    // when none meets the targets: the closest three
  std::size_t evaluations = 0;       // frame-time evaluations (distinct queries; the rest came from the cache)
  std::uint64_t grid_size = 0;
  bool budget_exhausted = false;
  std::vector<std::string> notes;  // what the search left out and why
};

// `wall_seconds` reads a wall clock (seconds since some start), for the wall budget.
SearchResult search_space(const SearchSpace& space, const Targets& targets, const AccuracyModel& model,
                          SpeedEvaluator& evaluator, const std::function<double()>& wall_seconds);

// Why `c` misses the targets, in words ("" when it meets them).
std::string shortfall(const Candidate& c, const Targets& t);

}  // namespace gisim
