#pragma once
// A scenario: one JSON file that says what to run. Every key is documented in scenarios/README.md
// and validated here before anything runs (design principle 8).
//
// {
//   "name": "paper_vm_sweep",                  identifier; also the default output folder name
//   "description": "...",                      free text (optional)
//   "platform": "../platforms/x.json",         platform model, relative to this file
//   "cycle": { "traffic": "worst_case" | "physical" | "sampled", "variant": "blocking" | "async", "bounce_limit": 3,
//              "frames": 10, worst_case: "photon_bytes": 36, "hit_bytes": 36;
//              physical and sampled: "wire_format": "float" | "compact", "seed": 1;
//              sampled: "sample_fraction": 0.1 },
//   physical only: "scene": "scenes/x.json", "devices": {"master": "...json", "slave": "...json"},
//                  "memory_limit_per_rank_MiB": 4096 (optional)
//   "sweep": { "machines": [1, 2, ...] | {"from": 1, "to": 8, "step": 1},
//              "photons":  [1000, ...]  | {"from": 1000, "to": 20000, "step": 1000} },
//   "compare": { "table5_fps": "paper/table5_fps.csv", "table6_ms": "paper/table6_ms.csv" },  optional
//   physical only, optional: "accuracy": {...}, "outputs": {...} (accuracy_spec.hpp)
//   "output": "../results/runs/paper_vm_sweep" optional, relative to this file (default:
//             results/runs/<name> under the current folder, so an installed scenario runs anywhere)
//   "smpi": {"smpi/barrier": "ompi_tree", ...}  optional smpirun --cfg options (smpi_options.hpp)
// }
#include "accuracy_spec.hpp"
#include "platform_model.hpp"
#include "run_plan.hpp"
#include "smpi_options.hpp"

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
  SmpiOptions smpi;  // the scenario's smpirun options, validated

  std::vector<std::string> input_files;  // every file it reads: no output folder may hold one

  RunPlan run_plan() const;  // every (machines, photons) cell, machines-major
};

Scenario load_scenario(const std::string& path);

// Directory part of a path ("." when none), and a path resolved relative to a file's directory.
std::string directory_of(const std::string& path);
std::string resolve_relative_to(const std::string& file, const std::string& relative);

}  // namespace gisim
