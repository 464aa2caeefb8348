#!/usr/bin/env bash
# tools/slurm_shards.sh end to end without a cluster: `submit` against a stand-in sbatch on PATH
# that records what it is given (the array of N tasks, the merge after them, the sbatch options on
# both, the gisim found passed on in GISIM); then the recorded jobs run as Slurm would run them (each
# array task with its SLURM_ARRAY_TASK_ID, then the merge), and the merged results equal an
# unsharded run's. The scenario lies in another folder and has no "output", so the folders are
# results/runs/NAME under the folder the jobs run from, as `gisim validate --print-output` says; the
# Slurm logs go to results/runs/NAME.slurm and, after the merge, into results/runs/NAME/slurm.
# Then the command line: usage errors exit 64, bad input 2.
#   test_slurm_shards.sh GISIM
set -u
. "$(dirname "$0")/tool_test_lib.sh"
gisim=${1:?usage: test_slurm_shards.sh GISIM}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
mkdir -p "$dir/bin" "$dir/jobs" "$dir/scen"
# Stand-in sbatch: records its arguments (one per line) and prints a job id.
printf '%s\n' '#!/usr/bin/env bash' 'n=$(ls "$SBATCH_LOG" | wc -l)' 'printf "%s\n" "$@" > "$SBATCH_LOG/job$n"' \
  'echo $((4200 + n))' > "$dir/bin/sbatch"
chmod +x "$dir/bin/sbatch"
cd "$dir" || exit 1
printf '{"name": "tiny_shards", "platform": "%s",
 "cycle": {"traffic": "worst_case", "variant": "blocking", "bounce_limit": 3, "frames": 2},
 "sweep": {"machines": [1, 2], "photons": [1000, 2000]}}\n' "$root/platforms/vm_alpha_calibrated.json" > scen/tiny.json
cp scen/tiny.json tiny.json  # for the command-line checks below

out=$(PATH="$dir/bin:$PATH" SBATCH_LOG="$dir/jobs" GISIM="$gisim" bash "$tools/slurm_shards.sh" submit scen/tiny.json 2 --time=00:10:00 2>&1)
rc=$?
if [ $rc -eq 0 ] && grep -qF "submitted shard array 4200 (tasks 1-2) and merge job 4201" <<<"$out"; then
  echo "ok: submit made an array and a merge job"
else
  fail "submit: exit $rc: $out"
fi
given() { [ "$(grep -c -x -F -- "$2" "$dir/jobs/$1" 2>/dev/null)" = 1 ]; }  # JOB LINE: the job was given LINE once
logs=$dir/results/runs/tiny_shards.slurm
for line in "--array=1-2" "--time=00:10:00" "--export=ALL,GISIM=$gisim" "--output=$logs/slurm-%A_%a.out"; do
  given job0 "$line" || fail "the shard array was not given $line: $(cat "$dir/jobs/job0" 2>&1)"
done
for line in "--dependency=afterok:4200" "--time=00:10:00" "--export=ALL,GISIM=$gisim" "--output=$logs/slurm-%j.out"; do
  given job1 "$line" || fail "the merge job was not given $line: $(cat "$dir/jobs/job1" 2>&1)"
done
[ -d "$logs" ] || fail "submit made no folder for the Slurm logs ($logs): Slurm would write none"
echo "a task's log" > "$logs/slurm-4200_1.out"  # what Slurm would write there
wrap() { sed -n 's/^--wrap=//p' "$dir/jobs/$1" 2>/dev/null; }
# What Slurm does with them: every array task, then the merge, each from the submit folder.
for i in 1 2; do
  GISIM="$gisim" SLURM_ARRAY_TASK_ID=$i SLURM_ARRAY_TASK_COUNT=2 bash -c "$(wrap job0)" > "task$i.log" 2>&1 ||
    fail "array task $i: $(cat "task$i.log")"
done
GISIM="$gisim" bash -c "$(wrap job1)" > merge.log 2>&1 || fail "merge: $(cat merge.log)"
if [ -s results/runs/tiny_shards/slurm/slurm-4200_1.out ] && [ ! -e "$logs" ]; then
  echo "ok: the Slurm logs moved into the merged results folder"
else
  fail "the Slurm logs are not in results/runs/tiny_shards/slurm: $(ls -R results/runs 2>&1)"
fi
"$gisim" run scen/tiny.json --output unsharded > run.log 2>&1 || fail "unsharded run: $(cat run.log)"
if [ -s results/runs/tiny_shards/cells.csv ] && same_table results/runs/tiny_shards/cells.csv unsharded/cells.csv; then
  echo "ok: the merged shards' cells.csv equals the unsharded run's to 12 digits ($(($(wc -l < unsharded/cells.csv) - 1)) cells)"
else
  fail "the merged cells.csv is missing or differs from the unsharded run's: $(ls results/runs 2>&1)"
fi

expect 64 "unknown mode 'sideways'" -- bash "$tools/slurm_shards.sh" sideways tiny.json
expect 64 "N must be a whole number of shards >= 1, got '0'" -- bash "$tools/slurm_shards.sh" submit tiny.json 0
expect 64 "merge needs the number of shards N" -- bash "$tools/slurm_shards.sh" merge tiny.json
expect 64 "task runs inside a Slurm array task" -- env -u SLURM_ARRAY_TASK_ID GISIM="$gisim" bash "$tools/slurm_shards.sh" task tiny.json
expect 2 "SCENARIO missing.json: no such file" -- bash "$tools/slurm_shards.sh" merge missing.json 2
expect 2 "GISIM=$dir/no-gisim: not an executable file" -- env GISIM="$dir/no-gisim" bash "$tools/slurm_shards.sh" merge tiny.json 2
finish
