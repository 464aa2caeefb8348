// gisim merge: the shard folders of `gisim run --shard` joined into the results one run gives.
#include "commands.hpp"

#include "json_reader.hpp"
#include "result_folder.hpp"
#include "scenario.hpp"
#include "scenario_run.hpp"
#include "sweep_shard.hpp"

#include <cstdio>
#include <iostream>
#include <memory>

namespace gisim::cli {
namespace {

struct MergeRequest {
  std::string scenario_path, output;
  std::vector<std::string> shards;
};

int merge_command(const MergeRequest& q) {
  const Scenario scenario = load_scenario(q.scenario_path);
  const std::string out_dir = q.output.empty() ? scenario.output_directory : q.output;
  if (!q.output.empty()) check_result_folder(out_dir, scenario.input_files, "--output");
  for (const auto& dir : q.shards)
    if (!is_gisim_folder(dir))
      throw InputError(dir + ": not a shard folder gisim wrote (no " + std::string(kResultFolderMarker) + ")");
  auto merged = merge_shard_folders(scenario, q.shards);
  const auto result =
      summarise_scenario(scenario, std::move(merged.frames), merged.launch_wall_s, std::move(merged.smpirun_cfg));
  write_scenario_results(scenario, result, merged.backend, out_dir);
  if (!result.comparison_markdown.empty()) std::cout << result.comparison_markdown << "\n";
  std::printf("%zu cells from %zu shard folders.\nResults: %s\n", result.cells.size(), q.shards.size(), out_dir.c_str());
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
