#!/usr/bin/env bash
# Runs a gisim sweep sharded over a Slurm cluster: one job-array task per shard, then one merge job
# that starts when every task succeeded. Each task runs `gisim run --shard I/N` on one node; the
# merge joins the shard folders into the results an unsharded run writes (sim/frontend/launch/sweep_shard.hpp).
#
#   tools/slurm_shards.sh submit SCENARIO N [sbatch options...]   submit N shard tasks + the merge
#   tools/slurm_shards.sh task SCENARIO                           one shard (what each array task runs;
#                                                                 reads SLURM_ARRAY_TASK_ID/_COUNT)
#   tools/slurm_shards.sh merge SCENARIO N                        join the N shard folders
#   tools/slurm_shards.sh --help                                  this text
#
# Where results go is gisim's answer, not this tool's guess: `gisim validate --print-output` (with
# --shard I/N for each shard folder) names the folders `gisim run` writes: the scenario's "output"
# (relative to the scenario file), else results/runs/NAME under the folder the job was submitted
# from, plus ".shard-I-of-N" for a shard; they must be on a file system every node sees.
# Slurm's logs (slurm-JOB_TASK.out, slurm-JOB.out for the merge) go to OUTPUT.slurm/ while the jobs
# run, and into OUTPUT/slurm/ once the merge has written OUTPUT (a failed job's stay in OUTPUT.slurm/).
# sbatch options go, as they are, to both sbatch calls (after this tool's own, so --output= and
# --error= of yours win). --nice=N among them is Slurm's scheduling priority of the jobs (sbatch
# --nice), not the OS niceness gisim runs at on the nodes; that is the cluster's (with slurm.conf
# PropagatePrioProcess, the niceness this tool was started with: nice -n 10 tools/slurm_shards.sh ...).
# gisim: $GISIM, else the gisim installed beside this tool, else the source tree's build/sim/gisim
# (tools/gisim_tools/locate.py); the tasks and the merge run the one submit found.
# Exit status: 64 a usage error (unknown mode, missing or malformed argument), 2 bad input (no such
# scenario, no gisim); otherwise sbatch's or gisim's.
# Example: tools/slurm_shards.sh submit scenarios/whatif/paper_sweep_gigabit_4096.json 6 --time=02:00:00 --mem=8G
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
. "$here/lib/cli.sh"
. "$here/lib/locate_gisim.sh"

case "${1:-}" in
  -h|--help) tool_help "$0"; exit 0 ;;
  submit|task|merge) mode=$1 ;;
  "") usage_error "no mode given (submit, task or merge)" ;;
  *) usage_error "unknown mode '$1' (submit, task or merge)" ;;
esac
[ $# -ge 2 ] || usage_error "$mode needs a SCENARIO"
scenario=$2
[ -f "$scenario" ] || bad_input "SCENARIO $scenario: no such file"
shard_count() {  # the N argument
  [ -n "${1:-}" ] || usage_error "$mode needs the number of shards N after SCENARIO"
  [[ $1 =~ ^[1-9][0-9]*$ ]] || usage_error "N must be a whole number of shards >= 1, got '$1'"
  echo "$1"
}
case "$mode" in
  submit) shards=$(shard_count "${3:-}") ;;
  merge) shards=$(shard_count "${3:-}"); [ $# -eq 3 ] || usage_error "merge takes SCENARIO N only, got: ${*:4}" ;;
  task) [ $# -eq 2 ] || usage_error "task takes SCENARIO only, got: ${*:3}" ;;
esac
gisim=$(locate_gisim slurm_shards.sh) || exit $EXIT_BAD_INPUT

# The folder gisim run writes for the scenario (and shard I/N when given), as gisim says.
output_of() {  # [I/N]
  "$gisim" validate "$scenario" --print-output ${1:+--shard "$1"}
}

case "$mode" in
  submit)
    shift 3
    "$gisim" validate "$scenario" --shard "1/$shards" >&2
    out=$(output_of) || exit
    logs=$out.slurm
    mkdir -p "$logs"  # Slurm opens its log files there and makes no folder
    array=$(sbatch --parsable --array="1-$shards" --job-name=gisim-shard --cpus-per-task=1 \
      --output="$logs/slurm-%A_%a.out" "$@" \
      --export=ALL,GISIM="$gisim" --wrap="'$here/slurm_shards.sh' task '$scenario'")
    merge=$(sbatch --parsable --dependency="afterok:$array" --job-name=gisim-merge \
      --output="$logs/slurm-%j.out" "$@" \
      --export=ALL,GISIM="$gisim" --wrap="'$here/slurm_shards.sh' merge '$scenario' $shards")
    echo "submitted shard array $array (tasks 1-$shards) and merge job $merge"
    echo "results: $out (shards: $out.shard-I-of-$shards); Slurm logs: $logs, moved into $out/slurm after the merge"
    ;;
  task)
    i=${SLURM_ARRAY_TASK_ID:-}
    n=${SLURM_ARRAY_TASK_COUNT:-}
    [ -n "$i" ] && [ -n "$n" ] || usage_error "task runs inside a Slurm array task (SLURM_ARRAY_TASK_ID and _COUNT unset)"
    exec "$gisim" run "$scenario" --shard "$i/$n"
    ;;
  merge)
    out=$(output_of) || exit
    folders=()
    for i in $(seq 1 "$shards"); do
      folder=$(output_of "$i/$shards") || exit
      folders+=("$folder")
    done
    "$gisim" merge "$scenario" "${folders[@]}"
    # The jobs' logs join the results (the merge's own keeps being written through the move).
    if [ -d "$out.slurm" ] && [ ! -e "$out/slurm" ]; then
      mv "$out.slurm" "$out/slurm" && echo "slurm_shards.sh: the Slurm logs are in $out/slurm"
    fi
    ;;
esac
