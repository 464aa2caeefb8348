#include "frontend/advise/advise_search.hpp"

#include "json_reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <tuple>

namespace gisim {

bool SpeedQuery::operator<(const SpeedQuery& o) const {
  return std::tie(design, platform, slaves, photons, wire_format) <
         std::tie(o.design, o.platform, o.slaves, o.photons, o.wire_format);
}

Objective objective_named(const std::string& name) {
  if (name == "slaves") return Objective::Slaves;
  if (name == "frame_ms") return Objective::FrameMs;
  if (name == "error") return Objective::Error;
  throw InputError("--minimize: \"" + name + "\" is no objective; allowed: slaves, frame_ms, error");
}

const char* objective_name(Objective objective) {
  switch (objective) {
    case Objective::Slaves:
      return "slaves";
    case Objective::FrameMs:
      return "frame_ms";
    case Objective::Error:
      return "error";
  }
  return "?";
}

bool meets_targets(const Candidate& c, const Targets& t) {
  return c.ran() && c.meets_error && c.error_bound <= t.max_error && c.fps_bound() >= t.fps;
}

std::int64_t round_up_photons(std::int64_t photons) {
  if (photons < 100) return photons;
  std::int64_t unit = 1;
  while (photons / unit >= 100) unit *= 10;
  return (photons + unit - 1) / unit * unit;
}

std::vector<std::int64_t> photon_axis(std::int64_t min, std::int64_t max) {
  std::vector<std::int64_t> axis;
  for (std::int64_t p = round_up_photons(min); p <= max; p = round_up_photons(p + 1)) axis.push_back(p);
  return axis;
}

std::uint64_t grid_size(const SearchSpace& s, std::size_t density_rules) {
  return std::uint64_t(s.designs.size()) * s.slaves.size() * s.photons.size() * s.wire_formats.size() * density_rules *
         s.platforms.size();
}

std::string shortfall(const Candidate& c, const Targets& t) {
  if (!c.ran()) return c.speed.refused;
  char text[400];
  std::string out;
  if (c.fps_bound() < t.fps) {
    std::snprintf(text, sizeof text, "%.3g FPS (simulated clock) < %g; bound: %s", c.fps_bound(), t.fps,
                  c.speed.bound.c_str());
    out = text;
  }
  if (!c.meets_error || c.error_bound > t.max_error) {
    std::snprintf(text, sizeof text,
                  "%sRMS error up to %.4g (predicted %.4g) > %.4g at %lld photons (bound: photon-map error)",
                  out.empty() ? "" : "; ", c.error_bound, c.predicted_error, t.max_error,
                  static_cast<long long>(c.config.photons));
    out += text;
  }
  return out;
}

namespace {

constexpr std::size_t kNearest = 3;  // configurations an infeasible answer names

// Orders candidates meeting the targets, best first.
bool better(const Candidate& a, const Candidate& b, Objective objective) {
  switch (objective) {
    case Objective::Slaves:
      return std::make_tuple(a.config.slaves, a.speed.frame_ms, a.error_bound) <
             std::make_tuple(b.config.slaves, b.speed.frame_ms, b.error_bound);
    case Objective::FrameMs:
      return std::make_tuple(a.speed.frame_ms, a.config.slaves, a.error_bound) <
             std::make_tuple(b.speed.frame_ms, b.config.slaves, b.error_bound);
    case Objective::Error:
      return std::make_tuple(a.error_bound, a.config.slaves, a.speed.frame_ms) <
             std::make_tuple(b.error_bound, b.config.slaves, b.speed.frame_ms);
  }
  return false;
}

bool dominates(const Candidate& a, const Candidate& b) {
  const bool no_worse =
      a.fps_bound() >= b.fps_bound() && a.error_bound <= b.error_bound && a.config.slaves <= b.config.slaves;
  const bool better_somewhere =
      a.fps_bound() > b.fps_bound() || a.error_bound < b.error_bound || a.config.slaves < b.config.slaves;
  return no_worse && better_somewhere;
}

// How far a candidate misses the targets: 0 when it meets them.
double miss_distance(const Candidate& c, const Targets& t) {
  if (!c.ran()) return std::numeric_limits<double>::infinity();
  return std::max(0.0, t.fps / std::max(c.fps_bound(), 1e-12) - 1) + std::max(0.0, c.error_bound / t.max_error - 1);
}

// The rule (and photons) a walk runs at for one wire format: the fewest photons meeting the error
// target over the usable rules, or, when none meets it in the range, the most accurate at the most photons.
struct PhotonChoice {
  std::string rule;
  std::int64_t photons = 0;
  bool meets_error = false;
};

PhotonChoice choose_photons(const AccuracyModel& model, const std::string& wire, const SearchSpace& space,
                            double max_error) {
  PhotonChoice best;
  for (const std::string& rule : model.usable_rules()) {
    const auto index = model.fewest_on_axis(rule, wire, max_error, space.photons);
    if (!index) continue;
    const std::int64_t photons = space.photons[*index];
    if (!best.meets_error || photons < best.photons) best = {rule, photons, true};
  }
  if (best.meets_error) return best;
  for (const std::string& rule : model.usable_rules())
    if (best.rule.empty() ||
        model.error_bound(rule, wire, space.max_photons()) < model.error_bound(best.rule, wire, space.max_photons()))
      best = {rule, space.max_photons(), false};
  return best;
}

// The most accurate usable rule at `photons`.
std::string most_accurate_rule(const AccuracyModel& model, const std::string& wire, std::int64_t photons) {
  std::string best;
  for (const std::string& rule : model.usable_rules())
    if (best.empty() || model.error_bound(rule, wire, photons) < model.error_bound(best, wire, photons)) best = rule;
  return best;
}

struct Walk {
  std::string platform, design, wire;
  PhotonChoice photons;
  bool active = true;
  double previous_ms = std::numeric_limits<double>::infinity();
};

}  // namespace

SearchResult search_space(const SearchSpace& space, const Targets& targets, const AccuracyModel& model,
                          SpeedEvaluator& evaluator, const std::function<double()>& wall_seconds) {
  SearchResult r;
  r.grid_size = grid_size(space, model.rules().size());
  for (const auto& rule : model.rules())
    if (const std::string problem = rule_model_problem(rule); !problem.empty())
      r.notes.push_back("density rule left out: " + problem);
  if (model.usable_rules().empty()) {
    r.notes.push_back("no density rule has a usable accuracy model: nothing to advise");
    return r;
  }
  std::map<SpeedQuery, SpeedEstimate> cache;
  const double start = wall_seconds();
  auto evaluate = [&](const SpeedQuery& q) -> const SpeedEstimate* {
    if (auto hit = cache.find(q); hit != cache.end()) return &hit->second;
    if (space.wall_budget_s > 0 && wall_seconds() - start > space.wall_budget_s) {
      r.budget_exhausted = true;
      return nullptr;
    }
    return &cache.emplace(q, evaluator.estimate(q)).first->second;
  };
  auto candidate = [&](const SpeedQuery& q, const std::string& rule, bool meets_error, const SpeedEstimate& e) {
    Candidate c;
    c.config = q;
    c.density_rule = rule;
    c.predicted_error = model.predicted_error(rule, q.wire_format, q.photons);
    c.error_bound = model.error_bound(rule, q.wire_format, q.photons);
    c.meets_error = meets_error && c.error_bound <= targets.max_error;
    c.speed = e;
    return c;
  };

  auto meets_rate = [&](const SpeedEstimate& e) {
    return e.refused.empty() && e.frame_ms > 0 && 1000.0 / e.frame_ms / (1 + e.model_error_bound) >= targets.fps;
  };

  std::vector<Walk> walks;
  for (const auto& platform : space.platforms)
    for (const auto& design : space.designs)
      for (const auto& wire : space.wire_formats)
        walks.push_back({platform, design, wire, choose_photons(model, wire, space, targets.max_error)});

  // When no walk's photons reach the error target (the most photons, the most accurate rule), no
  // configuration meets the targets and none misses them by less than the least error of the walks:
  // once kNearest evaluated ones meet the frame rate at that error, any further one can only tie
  // behind them (the nearest keep the search's order), so the search stops there.
  bool error_out_of_reach = !walks.empty();
  double least_error = std::numeric_limits<double>::infinity();
  for (const Walk& w : walks) {
    const double e = model.error_bound(w.photons.rule, w.wire, w.photons.photons);
    if (w.photons.meets_error || e <= targets.max_error) error_out_of_reach = false;
    least_error = std::min(least_error, e);
  }
  std::size_t at_least_error = 0;
  auto nearest_certain = [&](const Candidate& c) {
    if (!error_out_of_reach || !c.ran() || c.fps_bound() < targets.fps || c.error_bound > least_error) return false;
    return ++at_least_error >= kNearest;
  };

  for (int slaves : space.slaves) {
    bool any_feasible = false;
    for (Walk& w : walks) {
      if (!w.active || r.budget_exhausted) continue;
      SpeedQuery q{w.design, w.platform, slaves, w.photons.photons, w.wire};
      const SpeedEstimate* e = evaluate(q);
      if (!e) break;
      Candidate c = candidate(q, w.photons.rule, w.photons.meets_error, *e);
      // Most accurate within the frame rate: bisect upwards over the photon axis for the most photons
      // that still meet it (frame time rises with photons).
      if (targets.objective == Objective::Error && meets_targets(c, targets) && q.photons < space.max_photons()) {
        const auto& axis = space.photons;
        std::size_t lo = std::size_t(std::lower_bound(axis.begin(), axis.end(), q.photons) - axis.begin());
        std::size_t hi = axis.size() - 1;
        SpeedQuery top = q;
        top.photons = axis[hi];
        const SpeedEstimate* at_top = evaluate(top);
        if (at_top && meets_rate(*at_top)) {
          lo = hi;
        } else {
          // Invariant: axis[lo] meets the rate, axis[hi] does not.
          while (at_top && hi - lo > 1) {
            const std::size_t mid = lo + (hi - lo) / 2;
            SpeedQuery m = q;
            m.photons = axis[mid];
            const SpeedEstimate* em = evaluate(m);
            if (!em) break;
            if (meets_rate(*em)) lo = mid;
            else hi = mid;
          }
        }
        if (axis[lo] != q.photons) {
          SpeedQuery best = q;
          best.photons = axis[lo];
          r.evaluated.push_back(c);
          c = candidate(best, most_accurate_rule(model, w.wire, best.photons), true, cache.at(best));
        }
      }
      r.evaluated.push_back(c);
      if (nearest_certain(c)) break;
      // A refusal may ease with more slaves (a smaller share each, a replica count that divides them).
      if (!c.ran()) continue;
      any_feasible = any_feasible || meets_targets(c, targets);
      // The most accurate answer lies at the most photons: there the frame time says whether more
      // slaves still help, which at the walk's own photons it may stop saying sooner.
      double walk_ms = e->frame_ms;
      if (targets.objective == Objective::Error && q.photons < space.max_photons()) {
        SpeedQuery top = q;
        top.photons = space.max_photons();
        if (const SpeedEstimate* at_top = evaluate(top); at_top && at_top->refused.empty()) walk_ms = at_top->frame_ms;
      }
      if (walk_ms >= w.previous_ms) w.active = false;  // past this walk's fastest slave count
      w.previous_ms = std::min(w.previous_ms, walk_ms);
    }
    if (r.budget_exhausted || at_least_error >= kNearest) break;
    if (any_feasible && targets.objective == Objective::Slaves) break;
  }
  r.evaluations = cache.size();
  if (at_least_error >= kNearest) {
    char text[300];
    std::snprintf(text, sizeof text,
                  "no density rule reaches RMS error %.4g even at %lld photons (at best %.4g): the search "
                  "stopped once %zu configurations met the frame rate at that error, the nearest there can be",
                  targets.max_error, static_cast<long long>(space.max_photons()), least_error, kNearest);
    r.notes.push_back(text);
  }
  if (r.budget_exhausted) {
    char text[200];
    std::snprintf(text, sizeof text,
                  "the wall budget (%.0f s) ran out after %zu evaluations: the answer is the best "
                  "of those",
                  space.wall_budget_s, r.evaluations);
    r.notes.push_back(text);
  }

  for (const auto& c : r.evaluated)
    if (meets_targets(c, targets)) r.ranked.push_back(c);
  std::stable_sort(r.ranked.begin(), r.ranked.end(),
                   [&](const Candidate& a, const Candidate& b) { return better(a, b, targets.objective); });
  for (const auto& c : r.evaluated) {
    if (!c.ran()) continue;
    bool dominated = false;
    for (const auto& o : r.evaluated) dominated = dominated || (o.ran() && dominates(o, c));
    if (!dominated) r.pareto.push_back(c);
  }
  if (r.ranked.empty()) {
    std::vector<Candidate> near = r.evaluated;
    std::stable_sort(near.begin(), near.end(), [&](const Candidate& a, const Candidate& b) {
      return miss_distance(a, targets) < miss_distance(b, targets);
    });
    for (std::size_t i = 0; i < near.size() && r.nearest.size() < kNearest; ++i) r.nearest.push_back(near[i]);
  }
  return r;
}

}  // namespace gisim
