// gisim advise's search and accuracy model on a synthetic space (no SMPI): the search finds the
// optimum an exhaustive walk of the same grid finds, with fewer evaluations; an infeasible target is
// reported with the bound that stops each nearest configuration; an accuracy model whose fit is
// broken fails its held-out check and the search refuses to advise with it.
#include "frontend/advise/accuracy_model.hpp"
#include "frontend/advise/advise_search.hpp"
#include "frontend/advise/frame_bound.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

using namespace gisim;

namespace {

// Frame time = work / slaves + per-slave overhead x slaves, on the compact format 0.8 of the float's
// work; design "wide" refuses more than 32 slaves for memory.
struct Costs {
  double work_ms_per_kphoton, overhead_ms_per_slave;
};
const std::map<std::string, Costs> kDesigns = {{"narrow", {20, 2}}, {"wide", {30, 0.5}}};

double synthetic_ms(const SpeedQuery& q) {
  const Costs c = kDesigns.at(q.design);
  const double work = c.work_ms_per_kphoton * double(q.photons) / 1000 * (q.wire_format == "compact" ? 0.8 : 1.0);
  return work / q.slaves + c.overhead_ms_per_slave * q.slaves;
}

struct SyntheticEvaluator : SpeedEvaluator {
  int calls = 0;
  SpeedEstimate estimate(const SpeedQuery& q) override {
    ++calls;
    SpeedEstimate e;
    e.traffic = "synthetic";
    if (q.design == "wide" && q.slaves > 32) {
      e.refused = "memory_limit_per_rank_MiB: over the limit";
      e.bound = "memory";
      return e;
    }
    e.frame_ms = synthetic_ms(q);
    e.bound = "slave compute (synthetic)";
    return e;
  }
};

RuleErrorModel exact_rule(const std::string& name, double a, double b, double compact_factor) {
  RuleErrorModel m;
  m.rule = name;
  m.law = {a, b};
  m.held_out = check_held_out(m.law, {30000, a * std::pow(30000.0, -b)}, 0.1);
  m.compact_factor = compact_factor;
  return m;
}

// e = 2 / sqrt(N) and e = 3 / N^0.45, the compact format 10 % worse.
AccuracyModel synthetic_model() {
  return AccuracyModel({exact_rule("sqrt_rule", 2, 0.5, 1.1), exact_rule("slow_rule", 3, 0.45, 1.1)});
}

SearchSpace synthetic_space() {
  SearchSpace s;
  s.designs = {"narrow", "wide"};
  s.platforms = {"synthetic_platform.json"};
  s.wire_formats = {"float", "compact"};
  s.slaves = {1, 2, 4, 8, 16, 32, 64};
  s.photons = photon_axis(1000, 100000);
  return s;
}

// The best configuration of the whole grid (every photon count at the search's resolution), found by
// walking all of it.
std::optional<Candidate> exhaustive_best(const SearchSpace& s, const Targets& t, const AccuracyModel& m) {
  std::optional<Candidate> best;
  SyntheticEvaluator ev;
  for (const auto& design : s.designs)
    for (int slaves : s.slaves)
      for (const auto& wire : s.wire_formats)
        for (const auto& rule : m.usable_rules())
          for (std::int64_t n : s.photons) {
            Candidate c;
            c.config = {design, s.platforms[0], slaves, n, wire};
            c.density_rule = rule;
            c.predicted_error = m.predicted_error(rule, wire, n);
            c.error_bound = m.error_bound(rule, wire, n);
            c.meets_error = c.error_bound <= t.max_error;
            c.speed = ev.estimate(c.config);
            if (!meets_targets(c, t)) continue;
            auto key = [&](const Candidate& x) {
              switch (t.objective) {
                case Objective::Slaves:
                  return std::make_tuple(double(x.config.slaves), x.speed.frame_ms, 0.0);
                case Objective::FrameMs:
                  return std::make_tuple(x.speed.frame_ms, double(x.config.slaves), 0.0);
                case Objective::Error:
                  return std::make_tuple(x.error_bound, double(x.config.slaves), 0.0);
              }
              return std::make_tuple(0.0, 0.0, 0.0);
            };
            if (!best || key(c) < key(*best)) best = c;
          }
  return best;
}

double no_clock() { return 0.0; }

// `saving`: how many times fewer evaluations than the grid has configurations the search must make.
void check_against_exhaustive(Objective objective, double fps, double max_error,
                              const SearchSpace& space = synthetic_space(), std::size_t saving = 10) {
  const AccuracyModel model = synthetic_model();
  const Targets targets{fps, max_error, objective};
  SyntheticEvaluator ev;
  const SearchResult r = search_space(space, targets, model, ev, no_clock);
  const auto best = exhaustive_best(space, targets, model);
  REQUIRE(best);
  REQUIRE_FALSE(r.ranked.empty());
  const Candidate& chosen = r.ranked.front();
  INFO("objective " << objective_name(objective) << ": search chose " << chosen.config.design << " x "
                    << chosen.config.slaves << " " << chosen.config.wire_format << " " << chosen.config.photons
                    << " photons; exhaustive " << best->config.design << " x " << best->config.slaves << " "
                    << best->config.wire_format << " " << best->config.photons);
  CHECK(chosen.config.design == best->config.design);
  CHECK(chosen.config.slaves == best->config.slaves);
  CHECK(chosen.config.wire_format == best->config.wire_format);
  if (objective != Objective::Slaves) CHECK(chosen.config.photons == best->config.photons);
  CHECK(std::abs(chosen.speed.frame_ms - best->speed.frame_ms) <=
        1e-9 * best->speed.frame_ms + (objective == Objective::Slaves ? 1e9 : 0));
  CHECK(r.evaluations == std::size_t(ev.calls));
  CHECK(r.evaluations * saving < r.grid_size);
  CHECK(r.grid_size == 2u * 7u * space.photons.size() * 2u * 2u * 1u);
  for (const auto& c : r.evaluated)
    CHECK(std::find(space.photons.begin(), space.photons.end(), c.config.photons) != space.photons.end());
}

// The photon axis a benchmark's grid uses: a few listed counts instead of every count at two
// significant digits.
SearchSpace listed_space() {
  SearchSpace s = synthetic_space();
  s.photons = {1000, 2000, 5000, 12000, 30000, 100000};
  return s;
}

}  // namespace

TEST_CASE("advise search finds the exhaustive grid's fewest-slaves optimum on a synthetic space") {
  // 30 FPS at 2 %: 10,000 photons (float) or 12,100 (compact); only "wide" reaches 33.3 ms, at 16 slaves.
  check_against_exhaustive(Objective::Slaves, 30, 0.02);
}

TEST_CASE("advise search finds the exhaustive grid's fastest-frame optimum on a synthetic space") {
  check_against_exhaustive(Objective::FrameMs, 30, 0.02);
}

TEST_CASE("advise search finds the exhaustive grid's smallest-error optimum on a synthetic space") {
  check_against_exhaustive(Objective::Error, 30, 0.02);
}

TEST_CASE("advise search finds the exhaustive optimum over a listed photon axis for every objective") {
  // 30 FPS at 2 %: 10,000 photons are not listed, so the search must answer with 12,000 (float). On
  // six counts the grid is small: the search must still make three times fewer evaluations.
  check_against_exhaustive(Objective::Slaves, 30, 0.02, listed_space(), 3);
  check_against_exhaustive(Objective::FrameMs, 30, 0.02, listed_space(), 3);
  check_against_exhaustive(Objective::Error, 30, 0.02, listed_space(), 3);
  // The most accurate answer needs more slaves than the fastest frame at the fewest photons does.
  check_against_exhaustive(Objective::Error, 10, 0.05, listed_space(), 3);
}

TEST_CASE("advise search stops a slave walk where its frame time stops falling") {
  SyntheticEvaluator ev;
  const SearchResult r =
      search_space(synthetic_space(), {30, 0.02, Objective::FrameMs}, synthetic_model(), ev, no_clock);
  for (const auto& c : r.evaluated)
    if (c.config.design == "narrow") CHECK(c.config.slaves <= 16);  // 200/s + 2s is least at 8 and 16 is slower
}

TEST_CASE("advise search reports an infeasible frame rate with the nearest configurations and their bound") {
  SyntheticEvaluator ev;
  const Targets targets{1000, 0.02, Objective::Slaves};
  const SearchResult r = search_space(synthetic_space(), targets, synthetic_model(), ev, no_clock);
  CHECK(r.ranked.empty());
  REQUIRE(r.nearest.size() == 3);
  for (const auto& c : r.nearest) {
    CHECK(c.ran());
    CHECK(shortfall(c, targets).find("FPS (simulated clock) < 1000; bound: slave compute (synthetic)") !=
          std::string::npos);
  }
  // The nearest is the fastest configuration meeting the error: wide, float, 32 slaves.
  CHECK(r.nearest.front().config.design == "wide");
  CHECK(r.nearest.front().config.slaves == 32);
  CHECK(r.nearest.front().config.wire_format == "float");
}

TEST_CASE("advise search reports an error target no photon count of the range meets") {
  SyntheticEvaluator ev;
  const Targets targets{1, 0.001, Objective::Slaves};  // 2/sqrt(N) <= 0.001 needs 4e6 photons, above 1e5
  const SearchResult r = search_space(synthetic_space(), targets, synthetic_model(), ev, no_clock);
  CHECK(r.ranked.empty());
  REQUIRE_FALSE(r.nearest.empty());
  for (const auto& c : r.nearest) {
    CHECK(c.config.photons == 100000);
    CHECK(shortfall(c, targets).find("bound: photon-map error") != std::string::npos);
  }
}

TEST_CASE("advise search stops at the nearest three when no photon count meets the error target") {
  const SearchSpace space = synthetic_space();
  const AccuracyModel model = synthetic_model();
  const Targets targets{1, 0.001, Objective::Slaves};  // out of reach; 1 FPS needs a few slaves at 1e5 photons
  // Every point a full walk could name, in its order (slaves, then design, then wire format), at the
  // most photons and the most accurate rule, ranked by how far it misses (a stable sort keeps ties
  // in that order): the nearest three a search evaluating all of them would name.
  SyntheticEvaluator all;
  std::vector<std::pair<double, SpeedQuery>> walked;
  for (int slaves : space.slaves)
    for (const auto& design : space.designs)
      for (const auto& wire : space.wire_formats) {
        const SpeedQuery q{design, space.platforms[0], slaves, space.max_photons(), wire};
        const SpeedEstimate e = all.estimate(q);
        if (!e.refused.empty()) continue;
        const double error =
            std::min(model.error_bound("sqrt_rule", wire, q.photons), model.error_bound("slow_rule", wire, q.photons));
        const double miss = std::max(0.0, targets.fps * e.frame_ms / 1000 - 1) + (error / targets.max_error - 1);
        walked.push_back({miss, q});
      }
  std::stable_sort(walked.begin(), walked.end(), [](const auto& a, const auto& b) { return a.first < b.first; });

  SyntheticEvaluator ev;
  const SearchResult r = search_space(space, targets, model, ev, no_clock);
  CHECK(r.ranked.empty());
  REQUIRE(r.nearest.size() == 3);
  for (std::size_t i = 0; i < 3; ++i) {
    INFO("nearest " << i << ": " << r.nearest[i].config.design << " x " << r.nearest[i].config.slaves << " "
                    << r.nearest[i].config.wire_format);
    CHECK(r.nearest[i].config.design == walked[i].second.design);
    CHECK(r.nearest[i].config.slaves == walked[i].second.slaves);
    CHECK(r.nearest[i].config.wire_format == walked[i].second.wire_format);
  }
  // It stopped at the third of them: the four walks at 1, 2 and 4 slaves, then narrow on the float
  // format at 8 (a full walk goes on to 64 slaves).
  CHECK(r.evaluated.back().config.slaves == 8);
  CHECK(ev.calls == 13);
  REQUIRE(r.notes.size() == 1);
  CHECK(r.notes.front().find("the nearest there can be") != std::string::npos);
}

TEST_CASE("advise search stops evaluating once its wall budget is spent") {
  SyntheticEvaluator ev;
  SearchSpace space = synthetic_space();
  space.wall_budget_s = 5;
  double now = 0;
  const SearchResult r = search_space(space, {30, 0.02, Objective::FrameMs}, synthetic_model(), ev, [&] {
    now += 1;  // each look at the clock: one more wall second
    return now;
  });
  CHECK(r.budget_exhausted);
  CHECK(ev.calls <= 5);
}

TEST_CASE("accuracy model recovers an exact power law and finds the fewest photons on the axis") {
  std::vector<ErrorSample> samples;
  for (std::int64_t n : {1000, 10000, 100000}) samples.push_back({n, 2.0 * std::pow(double(n), -0.5)});
  const PowerLaw law = fit_power_law(samples);
  CHECK(law.a == Approx(2.0));
  CHECK(law.b == Approx(0.5));
  const AccuracyModel model({exact_rule("sqrt_rule", law.a, law.b, 1.0)});
  const std::vector<std::int64_t> axis = photon_axis(1000, 100000);
  const auto i = model.fewest_on_axis("sqrt_rule", "float", 0.0199, axis);
  REQUIRE(i);
  REQUIRE(*i > 0);
  CHECK(axis[*i] == 11000);  // 2 / sqrt(N) <= 0.0199 from N = 10,101
  CHECK(model.predicted_error("sqrt_rule", "float", axis[*i]) <= 0.0199);
  CHECK(model.predicted_error("sqrt_rule", "float", axis[*i - 1]) > 0.0199);
  CHECK_FALSE(model.fewest_on_axis("sqrt_rule", "float", 0.001, axis));
}

TEST_CASE("accuracy model carries its margin into the photons it asks for") {
  // The law misses its held-out map by 10 %: the photons asked for meet the target with 10 % to spare.
  RuleErrorModel m = exact_rule("sqrt_rule", 2, 0.5, 1.0);
  m.held_out = check_held_out(m.law, {30000, 1.1 * 2 / std::sqrt(30000.0)}, 0.25);
  CHECK(model_margin(m) == Approx(1 - 1 / 1.1));
  const AccuracyModel model({m});
  const std::vector<std::int64_t> axis = photon_axis(1000, 100000);
  const auto i = model.fewest_on_axis("sqrt_rule", "float", 0.02, axis);
  REQUIRE(i);
  const std::int64_t n = axis[*i];
  CHECK(model.error_bound("sqrt_rule", "float", n) <= 0.02);
  CHECK(model.predicted_error("sqrt_rule", "float", n) * (1 + model_margin(m)) <= 0.02);
  CHECK(n > 10000);  // the central prediction alone would have asked for 10,000
}

TEST_CASE("accuracy model measures the compact factor over several maps and adds its spread to the margin") {
  RuleErrorModel m = exact_rule("sqrt_rule", 2, 0.5, 1.0);
  const std::vector<ErrorSample> float_maps = {{1000, 0.2}, {10000, 0.1}, {100000, 0.05}};
  set_compact_factor(m, float_maps, {{1000, 0.18}, {10000, 0.11}});  // ratios 0.9 and 1.1
  CHECK(m.compact_factor == Approx(std::sqrt(0.9 * 1.1)));
  CHECK(m.compact_spread == Approx(1.1 / std::sqrt(0.99) - 1));
  CHECK(model_margin(m, "compact") == Approx(model_margin(m, "float") + m.compact_spread));
  const AccuracyModel model({m});
  CHECK(model.error_bound("sqrt_rule", "compact", 10000) == Approx(0.02 * m.compact_factor * (1 + m.compact_spread)));
  set_compact_factor(m, float_maps, {{5000, 0.1}});  // no float map at that count: no factor
  CHECK_FALSE(rule_model_problem(m).empty());
}

TEST_CASE("accuracy model held-out check fails when the fit is broken on purpose") {
  // The maps follow e = 2 / sqrt(N); a fit broken to e = 2 / N^0.3 (as a fit to a plateauing error
  // would be) misses the held-out map at 31,623 photons by far more than the tolerance.
  const ErrorSample held_out{31623, 2.0 / std::sqrt(31623.0)};
  RuleErrorModel broken;
  broken.rule = "broken_rule";
  broken.law = {2.0, 0.3};
  broken.held_out = check_held_out(broken.law, held_out, 0.25);
  CHECK_FALSE(broken.held_out.passed());
  CHECK(rule_model_problem(broken).find("more than the 25.0 % tolerance") != std::string::npos);
  RuleErrorModel sound = broken;
  sound.law = {2.0, 0.5};
  sound.held_out = check_held_out(sound.law, held_out, 0.25);
  CHECK(sound.held_out.passed());

  const AccuracyModel model({broken});
  CHECK(model.usable_rules().empty());
  CHECK_FALSE(model.fewest_on_axis("broken_rule", "float", 0.5, photon_axis(1000, 100000)));
  SyntheticEvaluator ev;
  const SearchResult r = search_space(synthetic_space(), {30, 0.02, Objective::Slaves}, model, ev, no_clock);
  CHECK(r.ranked.empty());
  CHECK(ev.calls == 0);
  REQUIRE(r.notes.size() == 2);
  CHECK(r.notes[0].find("broken_rule") != std::string::npos);
  CHECK(r.notes[1].find("nothing to advise") != std::string::npos);
}

TEST_CASE("frame bound names the master link when the master's sends and receives take the frame") {
  FrameRecord f;
  f.clock = "simulated";
  f.frame_s = 1.0;
  f.rounds = 6;
  f.rank_times = {{0.05, 0.5, 0.3, 0.15}, {0.4, 0.1, 0.1, 0.4}, {0.3, 0.1, 0.1, 0.5}};
  FrameBound b = frame_bound({f}, 5);
  CHECK(b.kind == "master link");
  CHECK(b.share == Approx(0.8));
  CHECK(b.text == "master link (80 % of the simulated frame in the master's sends and receives)");
  f.rank_times[2] = {0.9, 0.05, 0.05, 0.0};
  CHECK(frame_bound({f}, 5).kind == "slave compute");
  f.rank_times[2] = {0.1, 0.5, 0.45, 0.0};
  f.rounds = 14;
  CHECK(frame_bound({f}, 5).kind == "hand-off rounds");
}

TEST_CASE("accuracy model takes a measured map instead of its law at that count and wire format only") {
  // The law with a 10 % margin asks for more photons than e = 2 / sqrt(N) alone; the map measured
  // at 10,000 photons meets 0.02 and stands there, for its wire format only.
  RuleErrorModel m = exact_rule("sqrt_rule", 2, 0.5, 1.0);
  m.held_out = check_held_out(m.law, {30000, 1.1 * 2 / std::sqrt(30000.0)}, 0.25);
  AccuracyModel model({m});
  const std::vector<std::int64_t> axis = {2000, 5000, 10000, 20000, 50000};
  REQUIRE(model.fewest_on_axis("sqrt_rule", "float", 0.02, axis) == std::optional<std::size_t>(3));
  model.add_measured("sqrt_rule", "float", {10000, 0.0195});
  CHECK(model.error_bound("sqrt_rule", "float", 10000) == Approx(0.0195));
  CHECK(model.predicted_error("sqrt_rule", "float", 10000) == Approx(0.0195));
  CHECK(model.fewest_on_axis("sqrt_rule", "float", 0.02, axis) == std::optional<std::size_t>(2));
  CHECK(model.error_bound("sqrt_rule", "float", 20000) == Approx(2 / std::sqrt(20000.0) * (1 + model_margin(m))));
  CHECK(model.error_bound("sqrt_rule", "compact", 10000) == Approx(0.02 * (1 + model_margin(m, "compact"))));
  model.add_measured("sqrt_rule", "compact", {10000, 0.0199});
  CHECK(model.error_bound("sqrt_rule", "compact", 10000) == Approx(0.0199));
  CHECK(model.error_bound("sqrt_rule", "float", 10000) == Approx(0.0195));
  model.add_measured("sqrt_rule", "float", {10000, 0.5});  // a count already measured keeps its first map
  CHECK(model.error_bound("sqrt_rule", "float", 10000) == Approx(0.0195));
}

TEST_CASE("accuracy model answers the fewest photons on the axis even where a measured map breaks the fall") {
  // The law with its margin misses 0.02 up to 10,000 photons; a map measured at 2,000 meets it (a
  // density rule whose error hardly falls, measured noise): 2,000 is the fewest on the axis, which a
  // bisection, assuming the bound falls along the axis, would skip for 20,000.
  RuleErrorModel m = exact_rule("sqrt_rule", 2, 0.5, 1.0);
  m.held_out = check_held_out(m.law, {30000, 1.1 * 2 / std::sqrt(30000.0)}, 0.25);
  AccuracyModel model({m});
  const std::vector<std::int64_t> axis = {2000, 5000, 10000, 20000, 50000};
  model.add_measured("sqrt_rule", "float", {2000, 0.0199});
  CHECK(model.error_bound("sqrt_rule", "float", 5000) > 0.02);
  CHECK(model.fewest_on_axis("sqrt_rule", "float", 0.02, axis) == std::optional<std::size_t>(0));
  CHECK(model.fewest_on_axis("sqrt_rule", "compact", 0.02, axis) == std::optional<std::size_t>(3));
  CHECK_FALSE(model.fewest_on_axis("sqrt_rule", "float", 0.001, axis));
}
