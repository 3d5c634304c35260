#!/usr/bin/env bash
# The study job scripts on a real Slurm: starts munge, slurmctld and slurmd on this machine (one node on
# 127.0.0.1, no systemd, everything under a temporary folder), submits examples/slurm/submit-study.sh's 4-shard
# array of `uvs plan study` and its dependent merge job, waits, and checks that the merged summary.json,
# trials.csv and failures.csv equal one `--jobs 2` run of the same study byte for byte. Every daemon it
# started is stopped by its pid file whatever happens, and the test fails if one is left running.
#   scripts/test-slurm.sh [BUILD_DIR]       (default build; packages: slurm-wlm munge, see install-deps.sh)
# Variables, to measure a larger study the same way: UVS_SLURM_TRIALS (60), UVS_SLURM_SCENARIO (none: the
# default scenario), UVS_SLURM_COMPARE (1; 0: skip the single run and the comparison), UVS_SLURM_KEEP (a
# folder to copy the merged study and the shards' logs into before the temporary folder is removed).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$root/build}" && pwd)
uvs=$build/apps/uvs
trials=${UVS_SLURM_TRIALS:-60}
for tool in munged mungekey slurmctld slurmd sbatch squeue scontrol sinfo; do
  command -v "$tool" > /dev/null || { echo "test-slurm: $tool is missing (apt-get install slurm-wlm munge)" >&2; exit 1; }
done
[ -x "$uvs" ] || { echo "test-slurm: $uvs is missing (build first)" >&2; exit 1; }
[ "$(id -u)" = 0 ] || { echo "test-slurm: needs root (slurmd runs the jobs as root here)" >&2; exit 1; }

work=$(mktemp -d /tmp/uvs-slurm.XXXXXX)
chmod 755 "$work"
say() { echo "test-slurm: $*"; }
stop_daemons() {
  local rc=$?
  set +e
  for name in slurmd slurmctld munged; do
    local pidfile=$work/$name.pid
    [ -s "$pidfile" ] || continue
    local pid
    pid=$(cat "$pidfile")
    kill "$pid" 2> /dev/null
    for _ in $(seq 50); do kill -0 "$pid" 2> /dev/null || break; sleep 0.1; done
    if kill -0 "$pid" 2> /dev/null; then kill -9 "$pid" 2> /dev/null; sleep 0.2; fi
    if kill -0 "$pid" 2> /dev/null; then say "$name (pid $pid) is still running"; rc=1; fi
  done
  # Job steps that outlived their daemon (slurmstepd) belong to this test too.
  pkill -9 -f "slurmstepd.*$work" 2> /dev/null
  sleep 0.2
  if pgrep -f "$work" > /dev/null; then say "processes left running: $(pgrep -af "$work" | tr '\n' ';')"; rc=1; fi
  if [ $rc != 0 ]; then
    for log in "$work"/*.log; do [ -f "$log" ] && { echo "--- $log"; tail -20 "$log"; }; done
  fi
  rm -rf "$work"
  exit $rc
}
trap stop_daemons EXIT
trap 'exit 130' INT TERM

# munge: a key of this test's own, its own socket.
mkdir -p "$work/munge"
chmod 700 "$work/munge"
mungekey --create --keyfile="$work/munge/munge.key" --force
chmod 400 "$work/munge/munge.key"
munged --force --socket="$work/munge/munge.socket" --key-file="$work/munge/munge.key" \
  --pid-file="$work/munged.pid" --log-file="$work/munged.log" --seed-file="$work/munge/munged.seed"

ctl_port=$((20000 + RANDOM % 20000))
mkdir -p "$work/state" "$work/spool"
cat > "$work/slurm.conf" << CONF
ClusterName=uvs-test
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$ctl_port
SlurmdPort=$((ctl_port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$work/munge/munge.socket
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
MinJobAge=600
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$work/slurm.conf
slurmctld -i
slurmd -N localhost
for _ in $(seq 100); do
  state=$(sinfo -h -N -o %t 2> /dev/null || true)
  [ "$state" = idle ] && break
  sleep 0.2
done
[ "$state" = idle ] || { say "the node did not come up (state '${state:-none}')"; exit 1; }
say "slurm up: $(sinfo -h -o '%P %D %c %t')"

# The array (4 shards, one CPU each so that two run at once) and the merge.
scenario=${UVS_SLURM_SCENARIO:+$(realpath "$UVS_SLURM_SCENARIO")}
export UVS=$uvs STUDY=plan TRIALS=$trials OUT=$work/runs/plan STUDY_OPTIONS="--seed 3" SCENARIO=$scenario
start=$(date +%s%N)
read -r array merge < <(cd "$work" && SBATCH_OPTIONS="--cpus-per-task=1" "$root/examples/slurm/submit-study.sh" 4)
say "submitted array $array and merge $merge"
job_state() { scontrol -o show job "$1" 2> /dev/null | grep -o 'JobState=[A-Z_]*' | sort -u | cut -d= -f2 | tr '\n' ' '; }
for _ in $(seq $((7200 * 2))); do
  m=$(job_state "$merge")
  case $m in *COMPLETED*) break ;; *FAILED* | *CANCELLED* | *TIMEOUT* | *DEPENDENCY_NEVER* ) break ;; esac
  a=$(job_state "$array")
  case $a in *FAILED* | *CANCELLED* | *TIMEOUT*) break ;; esac
  sleep 0.5
done
wall=$(( ($(date +%s%N) - start) / 1000000 ))
say "array: $(job_state "$array"); merge: $(job_state "$merge") after ${wall} ms"
[ "$(job_state "$merge")" = "COMPLETED " ] || { for l in "$OUT"/logs/*.log; do echo "--- $l"; cat "$l"; done; exit 1; }
for i in 0 1 2 3; do grep -q "run folder" "$OUT/logs/shard-$i.log" || { say "shard $i's log has no summary"; exit 1; }; done

tail -n 12 "$OUT/logs/merge.log" | sed 's/^/  /'
if [ -n "${UVS_SLURM_KEEP:-}" ]; then
  mkdir -p "$UVS_SLURM_KEEP"
  cp -r "$OUT/merged" "$OUT/logs" "$UVS_SLURM_KEEP/"
  echo "array of 4 shards and merge: ${wall} ms" > "$UVS_SLURM_KEEP/wall_time.txt"
  say "kept the merged study in $UVS_SLURM_KEEP"
fi
[ "${UVS_SLURM_COMPARE:-1}" = 0 ] && exit 0
# One run of the whole study on this machine.
# shellcheck disable=SC2086
"$uvs" plan study $scenario --trials "$trials" --seed 3 --jobs 2 --quiet --out "$work/runs/single"
for f in summary.json trials.csv failures.csv study.json; do
  cmp "$OUT/merged/$f" "$work/runs/single/$f" || { say "$f of the merged shards differs from one run"; exit 1; }
done
say "merged outputs of 4 array tasks equal one --jobs 2 run ($trials trials): summary.json trials.csv failures.csv study.json"
