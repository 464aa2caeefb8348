#!/usr/bin/env bash
# tools/slurm_shards.sh on a real one-node Slurm cluster: starts munged, slurmctld and slurmd (Debian's
# munge and slurm-wlm) on this machine with their own key, ports, spool and state under a scratch
# folder, submits a 4-shard array and its merge for a 2 x 2-cell sweep from a folder that is not the
# scenario's, waits for the merge, and checks the merged cells.csv against an unsharded run (to 12
# significant digits, as test_slurm_shards.sh explains) and the Slurm logs in the results folder.
# Stops every daemon it started (by pid) and removes the scratch folder, whatever happens.
#   test_slurm_cluster.sh GISIM
# Exit status: 0 passed, 1 failed, 77 skipped (not root, Slurm or munge not installed, or the cluster
# did not come up: the reason is printed; tools/install_deps.sh --slurm installs them).
set -u
. "$(dirname "$0")/tool_test_lib.sh"
gisim=${1:?usage: test_slurm_cluster.sh GISIM}
skip() { echo "SKIP: $*"; exit 77; }
[ "$(id -u)" -eq 0 ] || skip "needs root to start munged, slurmctld and slurmd"
for program in munged slurmctld slurmd sbatch squeue scontrol sinfo; do
  command -v "$program" > /dev/null || skip "no $program (apt-get install slurm-wlm munge, or tools/install_deps.sh --slurm)"
done
dir=$(mktemp -d /tmp/gisim-slurm.XXXXXX)
pids=()
teardown() {
  local pid
  for pid in "${pids[@]}"; do kill "$pid" 2> /dev/null; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2> /dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2> /dev/null
  done
  rm -rf "$dir"
}
trap teardown EXIT
mkdir -p "$dir/munge" "$dir/state" "$dir/spool" "$dir/log" "$dir/scen" "$dir/submit"
chmod 700 "$dir/munge"

# munge: a fresh key, its own socket.
dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$dir/munge/munge.key"
socket=$dir/munge/munge.socket
munged --foreground --force --key-file="$dir/munge/munge.key" --socket="$socket" --pid-file="$dir/munge/munged.pid" \
  --seed-file="$dir/munge/munged.seed" --log-file="$dir/log/munged.log" > "$dir/log/munged.out" 2>&1 &
pids+=($!)
free_port() { python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
host=$(hostname -s)
cpus=$(nproc)
export SLURM_CONF=$dir/slurm.conf
cat > "$SLURM_CONF" <<EOF
ClusterName=gisimtest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$(free_port)
SlurmdPort=$(free_port)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool/%n
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
SlurmdParameters=config_overrides
MinJobAge=600
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=gisimtest Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
for _ in $(seq 50); do [ -S "$socket" ] && break; sleep 0.1; done
[ -S "$socket" ] || skip "munged did not start: $(tail -n 3 "$dir/log/munged.out" "$dir/log/munged.log" 2>&1)"
slurmctld -D -i -f "$SLURM_CONF" > "$dir/log/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" -N "$host" > "$dir/log/slurmd.out" 2>&1 &
pids+=($!)
up=
for _ in $(seq 150); do
  if [ "$(sinfo -h -n "$host" -o %t 2> /dev/null)" = idle ]; then up=1; break; fi
  sleep 0.2
done
[ -n "$up" ] || skip "the one-node cluster did not come up in 30 s: node state '$(sinfo -h -o %t 2>&1)';" \
  "slurmctld: $(tail -n 3 "$dir/log/slurmctld.log" 2>&1); slurmd: $(tail -n 3 "$dir/log/slurmd.log" 2>&1)"
echo "ok: one-node Slurm cluster up on $host ($cpus CPUs) in $SECONDS s"

# The sweep: 4 cells, 4 shards; the scenario in another folder than the one the jobs are submitted from.
printf '{"name": "tiny_cluster", "platform": "%s",
 "cycle": {"traffic": "worst_case", "variant": "blocking", "bounce_limit": 3, "frames": 2},
 "sweep": {"machines": [1, 2], "photons": [1000, 2000]}}\n' "$root/platforms/vm_alpha_calibrated.json" > "$dir/scen/tiny.json"
cd "$dir/submit" || exit 1
out=$(GISIM="$gisim" bash "$tools/slurm_shards.sh" submit ../scen/tiny.json 4 --time=00:05:00 2>&1)
rc=$?
merge=$(sed -n 's/.* and merge job \([0-9]*\)$/\1/p' <<<"$out")
[ $rc -eq 0 ] && [ -n "$merge" ] || { fail "submit: exit $rc: $out"; finish; exit 1; }
echo "ok: submitted: $out"
state=
for _ in $(seq 600); do
  state=$(scontrol show job "$merge" 2> /dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p')
  case "$state" in COMPLETED | FAILED | CANCELLED | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY) break ;; esac
  sleep 0.2
done
results=$dir/submit/results/runs/tiny_cluster
if [ "$state" = COMPLETED ]; then
  echo "ok: the merge job $merge completed ($SECONDS s since the start)"
else
  fail "the merge job $merge ended $state: $(squeue 2>&1; cat "$results".slurm/* "$results"/slurm/* 2>&1 | tail -n 20)"
fi
"$gisim" run ../scen/tiny.json --output unsharded > run.log 2>&1 || fail "unsharded run: $(cat run.log)"
if [ -s "$results/cells.csv" ] && same_table "$results/cells.csv" unsharded/cells.csv; then
  echo "ok: the merged cells.csv equals the unsharded run's to 12 digits ($(($(wc -l < unsharded/cells.csv) - 1)) cells)"
else
  fail "the merged cells.csv is missing or differs from the unsharded run's: $(ls -R results 2>&1 | head -30)"
fi
logs=$(ls "$results/slurm" 2> /dev/null | grep -c '^slurm-.*\.out$')
if [ "$logs" -eq 5 ] && [ ! -e "$results.slurm" ] && ! ls slurm-*.out > /dev/null 2>&1; then
  echo "ok: the 4 tasks' and the merge's Slurm logs are in $results/slurm, none in the submit folder"
else
  fail "want 5 Slurm logs in $results/slurm and none beside: $(ls "$results/slurm" "$results.slurm" . 2>&1)"
fi
finish
