#include "frontend/advise/advise_report.hpp"

#include "frontend/analysis/csv_table.hpp"
#include "frontend/input/result_folder.hpp"
#include "frontend/launch/plot_module.hpp"
#include "json_reader.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace gisim {

namespace {

std::string fmt(const char* format, double x) {
  char text[64];
  std::snprintf(text, sizeof text, format, x);
  return text;
}

const char* objective_text(Objective objective) {
  switch (objective) {
    case Objective::Slaves:
      return "fewest slaves first, then the highest FPS";
    case Objective::FrameMs:
      return "shortest frame first";
    case Objective::Error:
      return "smallest error first";
  }
  return "";
}

std::string platform_name(const std::string& file) { return std::filesystem::path(file).stem().string(); }

bool same_config(const Candidate& a, const Candidate& b) {
  return !(a.config < b.config) && !(b.config < a.config) && a.density_rule == b.density_rule;
}

const Verification* verification_of(const Advice& a, const Candidate& c) {
  for (const auto& v : a.verified)
    if (same_config(v.candidate, c)) return &v;
  return nullptr;
}

std::string config_text(const Candidate& c) {
  return c.config.design + " on " + std::to_string(c.config.slaves) + " slaves of " + platform_name(c.config.platform) +
         ", " + std::to_string(c.config.photons) + " photons, " + c.config.wire_format + " wire format, " +
         c.density_rule;
}

std::string prediction_text(const Candidate& c) {
  std::string out = fmt("%.2f", c.fps()) + " FPS (" + fmt("%.3f", c.speed.frame_ms) + " ms a frame, simulated clock, " +
                    c.speed.traffic + " traffic";
  if (c.speed.model_error_bound > 0) out += fmt(", within %.1f %%", 100 * c.speed.model_error_bound);
  return out + "), predicted RMS error " + fmt("%.4f", c.predicted_error) + " (up to " + fmt("%.4f", c.error_bound) +
         " with the accuracy model's margin)";
}

void table_row(std::ostringstream& md, const Candidate& c) {
  md << "| " << c.config.design << " | " << platform_name(c.config.platform) << " | " << c.config.slaves << " | "
     << c.config.photons << " | " << c.config.wire_format << " | " << c.density_rule << " | " << fmt("%.2f", c.fps())
     << " | " << fmt("%.4f", c.predicted_error) << " (" << fmt("%.4f", c.error_bound) << ") | " << c.speed.bound
     << " |\n";
}

const char* kTableHead =
    "| design | platform | slaves | photons | wire | density rule | FPS (simulated) | predicted error (with margin) | "
    "bound |\n"
    "|---|---|---:|---:|---|---|---:|---:|---|\n";

}  // namespace

std::optional<Candidate> answer_for(const SearchResult& search, const std::vector<Verification>& verified) {
  if (search.ranked.empty()) return std::nullopt;
  if (verified.empty()) return search.ranked.front();
  for (const auto& v : verified)
    if (v.problem.empty() && v.meets_targets) return v.candidate;
  return std::nullopt;
}

bool first_choice_missed(const Advice& a) {
  return !a.verified.empty() && (!a.verified.front().problem.empty() || !a.verified.front().meets_targets);
}

std::string advise_csv(const Advice& a) {
  CsvTable t({"rank",
              "answer",
              "pareto",
              "design",
              "platform",
              "slaves",
              "photons",
              "wire_format",
              "density_rule",
              "traffic",
              "sim_frame_ms",
              "predicted_fps",
              "frame_time_model_bound",
              "predicted_error",
              "error_bound",
              "meets_targets",
              "bound",
              "refused",
              "verified_fps",
              "verified_error"});
  for (const auto& c : a.search.evaluated) {
    int rank = 0;
    for (std::size_t i = 0; i < a.search.ranked.size() && rank == 0; ++i)
      if (same_config(a.search.ranked[i], c)) rank = int(i) + 1;
    bool on_front = false;
    for (const auto& p : a.search.pareto) on_front = on_front || same_config(p, c);
    t.add(rank)
        .add(a.answer && same_config(*a.answer, c) ? "yes" : "no")
        .add(on_front ? "yes" : "no")
        .add(c.config.design)
        .add(platform_name(c.config.platform));
    t.add(c.config.slaves).add(c.config.photons).add(c.config.wire_format).add(c.density_rule);
    t.add(c.speed.traffic);
    if (c.ran()) t.add(c.speed.frame_ms).add(c.fps()).add(c.speed.model_error_bound);
    else t.add_empty().add_empty().add_empty();
    t.add(c.predicted_error)
        .add(c.error_bound)
        .add(meets_targets(c, a.request->targets) ? "yes" : "no")
        .add(c.speed.bound);
    t.add(c.speed.refused);
    if (const Verification* v = verification_of(a, c); v && v->problem.empty())
      t.add(v->verified_fps).add(v->verified_error);
    else t.add_empty().add_empty();
    t.end_row();
  }
  return t.str();
}

std::string advise_summary(const Advice& a) {
  const Targets& t = a.request->targets;
  std::ostringstream out;
  out << "Target: " << fmt("%g", t.fps) << " FPS (simulated clock) at RMS error <= " << fmt("%g", t.max_error) << "; "
      << objective_text(t.objective) << ".\n";
  for (const auto& n : a.search.notes) out << "note: " << n << "\n";
  if (a.answer) {
    const Candidate& c = *a.answer;
    out << "Answer: " << config_text(c) << ": " << prediction_text(c) << "; bound: " << c.speed.bound << ".\n";
    if (first_choice_missed(a))
      out << "  (the search's first choice missed its targets once checked; the answer is the best-ranked that met "
             "them)\n";
  } else if (!a.search.ranked.empty()) {
    out << "No answer: every configuration checked by a full run missed its targets (below); the search's first "
           "choice was "
        << config_text(a.search.ranked.front()) << ".\n";
  } else {
    out << "Infeasible: no configuration in the space meets both targets. Nearest:\n";
    for (const auto& c : a.search.nearest) out << "  " << config_text(c) << ": " << shortfall(c, t) << "\n";
  }
  for (const auto& v : a.verified) {
    if (!v.problem.empty()) {
      out << "checked: " << config_text(v.candidate) << ": the full run failed (" << v.problem << ")\n";
      continue;
    }
    out << "checked: " << config_text(v.candidate) << ": " << fmt("%.2f", v.verified_fps)
        << " FPS (physical, simulated clock, " << fmt("%+.1f %%", 100 * v.fps_prediction_error())
        << " predicted), RMS error " << fmt("%.4f", v.verified_error) << " ("
        << fmt("%+.1f %%", 100 * v.error_prediction_error()) << " predicted)"
        << (v.meets_targets ? "" : ": MISSES ITS TARGETS once checked") << "\n";
  }
  out << "Search: " << a.search.evaluations << " frame-time evaluations against a grid of " << a.search.grid_size
      << " configurations; " << a.simulation_runs << " simulator runs and " << a.maps_traced_here
      << " float-map measurements without the cycle in all (" << a.reference_traces << " tracing the reference map), "
      << fmt("%.1f", a.total_wall_s) << " s wall (accuracy model " << fmt("%.1f", a.accuracy_wall_s) << " s, search "
      << fmt("%.1f", a.search_wall_s) << " s, verification " << fmt("%.1f", a.verify_wall_s) << " s).\n";
  return out.str();
}

std::string advise_markdown(const Advice& a) {
  const AdviseRequest& r = *a.request;
  std::ostringstream md;
  md << "# gisim advise: " << r.base.name << "\n\n";
  md << "Made by `" << a.command_line
     << "`. Frame rates and frame times are on the simulated clock; wall times are "
        "wall-clock seconds of this advice.\n\n";
  md << "## Answer\n\n```\n" << advise_summary(a) << "```\n\n";
  if (!a.search.ranked.empty()) {
    md << "## The search's ranking: the first choice and runners-up\n\n" << kTableHead;
    for (std::size_t i = 0; i < a.search.ranked.size() && i < 4; ++i) table_row(md, a.search.ranked[i]);
    if (a.chosen) {
      md << "\nThe answer runs as it is: `gisim run chosen.json` (physical cycle";
      if (a.chosen->contains("accuracy")) md << ", its map's error measured";
      md << ").\n\n";
    } else {
      md << "\nNo answer: every configuration checked by a full run missed its targets.\n\n";
    }
  } else {
    md << "## Infeasible\n\nNo configuration of the space meets both targets. The nearest, with what stops each:\n\n";
    for (const auto& c : a.search.nearest) md << "- " << config_text(c) << ": " << shortfall(c, r.targets) << "\n";
    md << "\n";
  }
  md << "## Pareto front (FPS x error x slaves, of the configurations evaluated)\n\n" << kTableHead;
  for (const auto& c : a.search.pareto) table_row(md, c);
  md << "\n## Verification (full physical cycle, map error measured)\n\n";
  if (a.verified.empty()) md << "None run.\n";
  else {
    md << "| configuration | predicted FPS | verified FPS | FPS prediction error | predicted error | verified error | "
          "error prediction error | meets targets |\n|---|---:|---:|---:|---:|---:|---:|---|\n";
    for (const auto& v : a.verified) {
      if (!v.problem.empty()) {
        md << "| " << config_text(v.candidate) << " | " << fmt("%.2f", v.candidate.fps()) << " | failed: " << v.problem
           << " | | | | | no |\n";
        continue;
      }
      md << "| " << config_text(v.candidate) << " | " << fmt("%.2f", v.candidate.fps()) << " | "
         << fmt("%.2f", v.verified_fps) << " | " << fmt("%+.1f %%", 100 * v.fps_prediction_error()) << " | "
         << fmt("%.4f", v.candidate.predicted_error) << " | " << fmt("%.4f", v.verified_error) << " | "
         << fmt("%+.1f %%", 100 * v.error_prediction_error()) << " | "
         << (v.meets_targets ? "yes" : "**no: misses its targets**") << " |\n";
    }
  }
  md << "\n## Accuracy model\n\n";
  if (a.model) {
    md << "Per density rule, e = a N^-b fitted in log space to 1-slave physical maps (float wire format: the same map "
          "for every design and slave count) against the reference, checked on a held-out map (tolerance "
       << fmt("%.0f %%", 100 * r.fit_tolerance)
       << "); the compact format's error is the float law times a factor "
          "measured on compact maps at the fitted counts. A configuration meets the error target when the prediction "
          "times (1 + margin) does, the margin being the law's largest miss at its own maps and the held-out one (for "
          "the compact format, plus the factor's spread). Reference: "
       << r.reference_photons << "-photon map unless the scenario names its own.\n\n"
       << "| density rule | a | b | fitted at (photons: error) | held out: measured, predicted, miss | margin (float) "
          "| compact factor | usable |\n|---|---:|---:|---|---|---:|---:|---|\n";
    for (const auto& m : a.model->rules()) {
      md << "| " << m.rule << " | " << fmt("%.4g", m.law.a) << " | " << fmt("%.4f", m.law.b) << " | ";
      for (const auto& s : m.fitted) md << s.photons << ": " << fmt("%.4f", s.rms_rel_error) << "; ";
      md << " | " << m.held_out.measured.photons << ": " << fmt("%.4f", m.held_out.measured.rms_rel_error) << ", "
         << fmt("%.4f", m.held_out.predicted) << ", " << fmt("%.1f %%", 100 * m.held_out.relative_miss) << " | "
         << fmt("%.1f %%", 100 * model_margin(m)) << " | " << fmt("%.3f", m.compact_factor) << " (spread "
         << fmt("%.1f %%", 100 * m.compact_spread) << ", at " << m.compact_samples.size() << " counts) | ";
      const std::string problem = rule_model_problem(m);
      md << (problem.empty() ? "yes" : "no: " + problem) << " |\n";
    }
    md << "\nMaps measured on the 1-slave blocking master (the fitted and held-out ones, and those near the "
          "target): at these counts the measured error stands instead of the law, without a margin (a compact map "
          "differs a little between designs and slave counts; the verification measures the answer's own).\n\n";
    for (const auto& m : a.model->rules())
      for (const char* wire : {"float", "compact"}) {
        std::vector<ErrorSample> maps = std::string(wire) == "compact" ? m.measured_compact : m.measured;
        std::sort(maps.begin(), maps.end(), [](const auto& x, const auto& y) { return x.photons < y.photons; });
        md << "- " << m.rule << ", " << wire << ": ";
        for (const auto& s : maps) md << s.photons << ": " << fmt("%.4f", s.rms_rel_error) << "; ";
        md << "\n";
      }
  }
  md << "\n## Search\n\nSpace: designs ";
  for (const auto& d : r.space.designs) md << d << " ";
  md << "x slaves ";
  for (int s : r.space.slaves) md << s << " ";
  md << "x photons " << r.space.photons_described << " x wire formats float, compact x "
     << (a.model ? a.model->rules().size() : 0) << " density rules x platforms ";
  for (const auto& p : r.space.platforms) md << platform_name(p) << " ";
  md << "= " << a.search.grid_size << " configurations. The search evaluated the frame time of " << a.search.evaluations
     << " (" << a.simulation_runs << " simulator runs with the accuracy model's and the "
     << "verification's; the accuracy model's float maps, the same hit for hit whatever the design, "
     << a.maps_traced_here << " measurements traced without the cycle).\n";
  return md.str();
}

std::string write_advice(const Advice& a, const std::string& folder) {
  const std::string partial = folder + ".partial";
  make_gisim_folder(partial);
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream out(partial + "/" + name);
    out << text;
    out.close();
    if (!out) throw InputError(partial + "/" + name + ": cannot write");
  };
  write("advise.csv", advise_csv(a));
  write("advise.md", advise_markdown(a));
  if (a.chosen) write("chosen.json", a.chosen->dump(2) + "\n");
  if (!a.accuracy.is_null()) write("accuracy.json", a.accuracy.dump(2) + "\n");
  const PlotToolRun plot =
      run_plotting_tool("tools/plot_advise.py", {partial + "/advise.csv", "--out", partial + "/pareto.png"});
  publish_gisim_folder(partial, folder);
  return plot.worth_saying ? "gisim advise: " + plot.why + "; advise.md, advise.csv and chosen.json are written" : "";
}

}  // namespace gisim
