#pragma once
// Sharding a sweep over a real cluster: `gisim run --shard i/n` runs a deterministic subset of the
// scenario's cells (cell k belongs to shard (k mod n) + 1, so every shard gets small and large cells
// alike) into a shard folder; `gisim merge` joins the n shard folders into the results one
// unsharded run writes. A job array of the cluster's scheduler runs the shards (tools/slurm_shards.sh).
#include "frontend/input/scenario.hpp"
#include "frontend/launch/launcher.hpp"

#include <string>
#include <vector>

namespace gisim {

struct ShardSpec {
  int index = 1;  // 1-based
  int count = 1;
};

// "i/n" with 1 <= i <= n <= 100000; InputError naming `where` otherwise.
ShardSpec parse_shard(const std::string& text, const std::string& where);

// Indices into the scenario's cells (Scenario::run_plan order) that shard `spec` runs.
std::vector<std::size_t> shard_cells(std::size_t cells, const ShardSpec& spec);

// Runs the shard's cells; the frame records carry the cells' indices in the whole sweep.
LaunchResult run_shard(const Scenario& scenario, const ShardSpec& spec, Backend backend,
                       const std::string& scratch_directory, const ProgressCallback& progress,
                       const LaunchOptions& options);

// Writes `directory` (atomically, as a gisim folder): shard.json and the shard's frame records.
void write_shard_folder(const Scenario& scenario, const ShardSpec& spec, Backend backend, const LaunchResult& launch,
                        const std::string& directory);

struct MergedShards {
  std::vector<FrameRecord> frames;  // every cell's, in the scenario's cell order
  double launch_wall_s = 0;         // sum over the shards
  SmpiOptions smpirun_cfg;
  Backend backend = Backend::Smpi;
};

// Reads n shard folders of `scenario`; InputError naming the folder when one is missing, belongs to
// another scenario or shard count, or when a cell is missing or run twice.
MergedShards merge_shard_folders(const Scenario& scenario, const std::vector<std::string>& directories);

// The default shard folder: the scenario's output folder with ".shard-I-of-N" appended.
std::string default_shard_directory(const Scenario& scenario, const ShardSpec& spec);

}  // namespace gisim
