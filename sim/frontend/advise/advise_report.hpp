#pragma once
// The advisor's answer as files: advise.md (the answer, runners-up, Pareto front, what bounds it,
// the accuracy model and its check, the verification), advise.csv (every configuration evaluated),
// pareto.png (through the plotting module's tools/plot_advise.py), chosen.json, the chosen
// configuration as a scenario `gisim run` runs as it is, and accuracy.json, the scenario `accuracy`
// object (points and reference map) every map error was measured with, so that a run can be judged alike.
#include "frontend/advise/accuracy_measurement.hpp"
#include "frontend/advise/advise_request.hpp"
#include "frontend/advise/verification.hpp"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace gisim {

struct Advice {
  const AdviseRequest* request = nullptr;
  AccuracyPlan plan;
  std::optional<AccuracyModel> model;
  SearchResult search;
  std::vector<Verification> verified;
  std::optional<Candidate> answer;               // the best that met its targets once checked (answer_for)
  std::optional<nlohmann::ordered_json> chosen;  // the answer's scenario
  nlohmann::json accuracy;                       // the accuracy object of every measured map, density left out
  double accuracy_wall_s = 0, search_wall_s = 0, verify_wall_s = 0, total_wall_s = 0;
  int simulation_runs = 0;
  int maps_traced_here = 0;  // float maps measured without the cycle (AdviseRuns::measure_maps)
  int reference_traces = 0;  // of the runs and those, the ones that traced the reference map
  std::string command_line;
};

// The answer: the best-ranked configuration whose full run met both targets; with no verification,
// the best-ranked; none when nothing meets the targets or every checked one missed them.
std::optional<Candidate> answer_for(const SearchResult& search, const std::vector<Verification>& verified);
// Whether the search's first choice missed its targets once checked.
bool first_choice_missed(const Advice& advice);

std::string advise_csv(const Advice& advice);
std::string advise_markdown(const Advice& advice);
// The answer in a few lines, for the terminal.
std::string advise_summary(const Advice& advice);

// Writes the files into `folder` through `folder`.partial, published only once complete.
// Returns a line to show when pareto.png could not be drawn ("" otherwise).
std::string write_advice(const Advice& advice, const std::string& folder);

}  // namespace gisim
