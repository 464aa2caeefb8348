#pragma once
// A scenario: one JSON file that says what to run, validated here before anything runs (design
// principle 8). Every key it may hold, with its type, range, default and meaning, is in one table,
// sim/frontend/input/scenario_keys.cpp, which the loader reads each key through and scenarios/README.md is
// generated from. In short:
//   {"name", "description", "platform", "cycle": {traffic, variant, distribution, bounce_limit,
//    frames, ...}, physical (and sampled) only: "scene", "devices", "memory_limit_per_rank_MiB", "accuracy",
//    "outputs"; "sweep": {machines, photons}, "compare", "output", "smpi"}
#include "common/run_plan.hpp"
#include "frontend/input/accuracy_spec.hpp"
#include "frontend/input/platform_model.hpp"
#include "frontend/input/smpi_options.hpp"

#include <optional>
#include <string>
#include <vector>

namespace gisim {

struct Scenario {
  std::string file;
  std::string name;
  std::string description;
  PlatformModel platform;
  CycleParameters cycle;
  PhysicalParameters physical;  // traffic "physical" only
  std::vector<int> machines;
  std::vector<std::int64_t> photons;
  std::string compare_table5;  // paths, empty when not compared
  std::string compare_table6;
  std::string output_directory;
  std::optional<AccuracySpec> accuracy;  // physical only
  OutputSpec outputs;                    // physical only
  SmpiOptions smpi;                      // the scenario's smpirun options, validated

  std::vector<std::string> input_files;  // every file it reads: no output folder may hold one
  // What loading found worth a warning but not a refusal (validate prints them, run adds them to
  // its own): each with the figure behind it.
  std::vector<std::string> warnings;

  RunPlan run_plan() const;  // every (machines, photons) cell, machines-major
};

Scenario load_scenario(const std::string& path);

// Directory part of a path ("." when none), and a path resolved relative to a file's directory.
std::string directory_of(const std::string& path);
std::string resolve_relative_to(const std::string& file, const std::string& relative);

}  // namespace gisim
