// gisim merge: the shard folders of `gisim run --shard` joined into the results one run gives.
#include "cli/commands.hpp"

#include "frontend/input/install_paths.hpp"
#include "frontend/input/result_folder.hpp"
#include "frontend/input/scenario.hpp"
#include "frontend/launch/output_lock.hpp"
#include "frontend/launch/scenario_run.hpp"
#include "frontend/launch/sweep_shard.hpp"
#include "json_reader.hpp"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

namespace gisim::cli {
namespace {

struct MergeRequest {
  std::string scenario_path, output;
  std::vector<std::string> shards;
};

int merge_command(const MergeRequest& q) {
  const Scenario scenario = load_scenario(scenario_argument(q.scenario_path));
  std::vector<std::string> inputs = scenario.input_files;
  inputs.insert(inputs.end(), q.shards.begin(), q.shards.end());
  const std::string out_dir = check_result_folder(q.output.empty() ? scenario.output_directory : q.output, inputs,
                                                  q.output.empty() ? q.scenario_path + ": output" : "--output");
  for (const auto& dir : q.shards) {
    if (!is_gisim_folder(dir))
      throw InputError(dir + ": not a shard folder gisim wrote (no " + std::string(kResultFolderMarker) + ")");
    if (std::filesystem::exists(dir + "/PARTIAL.md"))
      throw InputError(dir +
                       ": the partial result of an interrupted shard (see its PARTIAL.md), not a complete shard "
                       "folder; run that shard again (gisim run SCENARIO --shard I/N) and merge its folder");
  }
  const OutputLock lock(out_dir);
  auto merged = merge_shard_folders(scenario, q.shards);
  const auto result =
      summarise_scenario(scenario, std::move(merged.frames), merged.launch_wall_s, std::move(merged.smpirun_cfg));
  const std::string plot_note = write_scenario_results(scenario, result, merged.backend, out_dir);
  if (!plot_note.empty()) std::fprintf(stderr, "%s\n", plot_note.c_str());
  if (!result.comparison_markdown.empty()) std::cout << result.comparison_markdown << "\n";
  std::printf("%zu cells from %zu shard folders.\nResults: %s\n", result.cells.size(), q.shards.size(),
              out_dir.c_str());
  return kExitDone;
}

}  // namespace

void add_merge_command(CLI::App& app, Subcommands& out) {
  auto q = std::make_shared<MergeRequest>();
  auto* merge = app.add_subcommand("merge", "Join the shard folders of `gisim run --shard` into one run's results");
  merge->add_option("SCENARIO", q->scenario_path, "the scenario the shards ran")->required();
  merge->add_option("SHARDS", q->shards, "every shard folder, in any order")->required();
  merge->add_option("--output", q->output, "results folder (default: the scenario's \"output\")");
  out.push_back({merge, [q](const std::string&) { return merge_command(*q); }});
}

}  // namespace gisim::cli
