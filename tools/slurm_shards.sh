#!/usr/bin/env bash
# Runs a gisim sweep sharded over a Slurm cluster: one job-array task per shard, then one merge job
# that starts when every task succeeded. Each task runs `gisim run --shard I/N` on one node; the
# merge joins the shard folders into the results an unsharded run writes (sim/frontend/launch/sweep_shard.hpp).
#
#   tools/slurm_shards.sh submit SCENARIO N [sbatch options...]   submit N shard tasks + the merge
#   tools/slurm_shards.sh task SCENARIO                           one shard (what each array task runs;
#                                                                 reads SLURM_ARRAY_TASK_ID/_COUNT)
#   tools/slurm_shards.sh merge SCENARIO N                        join the N shard folders
#
# The folders are the scenario's "output" plus ".shard-I-of-N"; they must be on a file system every
# node sees. GISIM (default: build/sim/gisim beside this script) names the gisim binary.
# Example: tools/slurm_shards.sh submit scenarios/whatif/paper_sweep_gigabit_4096.json 6 --time=02:00:00 --mem=8G
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
gisim=${GISIM:-$here/../build/sim/gisim}
mode=${1:?usage: slurm_shards.sh submit|task|merge SCENARIO [N] [sbatch options]}
scenario=${2:?scenario JSON file}

# The scenario's output folder, as gisim resolves it (relative to the scenario file).
output_of() {
  python3 - "$1" <<'PY'
import json, os, sys
path = sys.argv[1]
doc = json.load(open(path))
out = doc.get("output", "../results/runs/" + doc["name"])
print(os.path.normpath(os.path.join(os.path.dirname(path), out)) if not out.startswith("/") else out)
PY
}

case "$mode" in
  submit)
    shards=${3:?number of shards}
    shift 3
    "$gisim" validate "$scenario" --shard "1/$shards" >&2
    array=$(sbatch --parsable --array="1-$shards" --job-name=gisim-shard --cpus-per-task=1 "$@" \
      --export=ALL,GISIM="$gisim" --wrap="'$here/slurm_shards.sh' task '$scenario'")
    merge=$(sbatch --parsable --dependency="afterok:$array" --job-name=gisim-merge "$@" \
      --export=ALL,GISIM="$gisim" --wrap="'$here/slurm_shards.sh' merge '$scenario' $shards")
    echo "submitted shard array $array (tasks 1-$shards) and merge job $merge"
    ;;
  task)
    i=${SLURM_ARRAY_TASK_ID:?not inside a Slurm array task (SLURM_ARRAY_TASK_ID unset)}
    n=${SLURM_ARRAY_TASK_COUNT:?SLURM_ARRAY_TASK_COUNT unset}
    exec "$gisim" run "$scenario" --shard "$i/$n"
    ;;
  merge)
    shards=${3:?number of shards}
    out=$(output_of "$scenario")
    folders=()
    for i in $(seq 1 "$shards"); do folders+=("$out.shard-$i-of-$shards"); done
    exec "$gisim" merge "$scenario" "${folders[@]}"
    ;;
  *)
    echo "slurm_shards.sh: unknown mode '$mode' (submit, task or merge)" >&2
    exit 2
    ;;
esac
