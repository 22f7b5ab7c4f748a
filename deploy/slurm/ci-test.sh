#!/usr/bin/env bash
# The shipped SLURM scripts on a real, single-node SLURM cluster, started on this machine:
#
#   1. installs Debian's slurm-wlm and munge when they are missing (apt-get; needs root);
#   2. generates a minimal slurm.conf and a munge key in a temporary folder and starts munged,
#      slurmctld and slurmd from it, in the foreground of background jobs, keeping their pids;
#   3. submits deploy/slurm/submit.sh's job array of four shards and its dependent merge, waits
#      for the merge, and checks that the merged results.csv is byte for byte the one an
#      unsharded `soar sweep` of the same ranges writes;
#   4. stops the three daemons by their pids and removes the folder, also when a step fails.
#
# .ci/run calls it after `cargo test --workspace` (whose soar binary it uses; SOAR=path to choose
# another; SOAR_SLURM_TIMEOUT_S bounds the wait for the merge, default 300 s). It is not a cargo test: `cargo test --workspace` must pass on a machine without
# services. Nothing is written outside the temporary folder but the packages.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
started=$SECONDS
say() { printf 'slurm-test: %s\n' "$*"; }

# --- 1. packages -------------------------------------------------------------------------------
if command -v slurmctld >/dev/null && command -v slurmd >/dev/null && command -v sbatch >/dev/null \
  && command -v munged >/dev/null; then
  say "slurm-wlm and munge already installed"
else
  if [[ $(id -u) -ne 0 ]]; then
    say "slurm-wlm and munge are missing and only root can install them" >&2
    exit 1
  fi
  say "installing slurm-wlm and munge (apt-get)"
  export DEBIAN_FRONTEND=noninteractive
  apt_log=$(mktemp)
  if ! { apt-get update -qq && apt-get install -y -qq --no-install-recommends slurm-wlm munge; } \
    >"$apt_log" 2>&1; then
    cat "$apt_log" >&2
    rm -f "$apt_log"
    say "apt-get could not install slurm-wlm and munge" >&2
    exit 1
  fi
  rm -f "$apt_log"
fi
say "packages ready after $((SECONDS - started)) s ($(slurmctld -V))"

# --- 2. the cluster ----------------------------------------------------------------------------
soar=${SOAR:-${CARGO_TARGET_DIR:-$root/target}/debug/soar}
if [[ ! -x $soar ]]; then
  (cd "$root" && cargo build --quiet -p soar)
fi
soar=$(cd "$(dirname "$soar")" && pwd)/$(basename "$soar")
work=$(mktemp -d "${TMPDIR:-/tmp}/soar-slurm-test.XXXXXX")
chmod 700 "$work"
pids=()
cleanup() {
  local status=$?
  # Jobs still running after a failure: cancelled through this cluster's controller first, so
  # that no job step outlives its slurmd.
  if [[ $status -ne 0 && ${#pids[@]} -eq 3 ]]; then
    timeout 10 scancel --full --user="$(id -un)" 2>/dev/null || true
    sleep 1
  fi
  for pid in "${pids[@]}"; do
    kill "$pid" 2>/dev/null || true
  done
  for pid in "${pids[@]}"; do
    wait "$pid" 2>/dev/null || true
  done
  if [[ $status -ne 0 ]]; then
    for log in "$work"/*.log "$work"/sweep/logs/*; do
      [[ -f $log ]] && { echo "--- $log"; tail -n 30 "$log"; }
    done
  fi
  rm -rf "$work"
  say "daemons stopped; $((SECONDS - started)) s in all"
  exit "$status"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# A port pair not in use: SLURM's defaults (6817, 6818) may belong to a real cluster here.
port_free() { ! (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }
port=${SOAR_SLURM_PORT:-16817}
until port_free "$port" && port_free "$((port + 1))"; do
  port=$((port + 2))
done
node=$(hostname -s)
memory_mb=$(awk '/^MemTotal:/ { print int($2 / 1024 * 0.9) }' /proc/meminfo)
mkdir -p "$work/state" "$work/spool" "$work/munge"
chmod 700 "$work/munge"
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge/munge.key"
socket=$work/munge/munge.socket
cat >"$work/slurm.conf" <<CONF
# A single-node cluster for soar's CI: no systemd, no cgroups, no accounting.
ClusterName=soarci
SlurmctldHost=$node(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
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
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
SlurmdParameters=config_overrides
ReturnToService=2
MpiDefault=none
NodeName=$node NodeAddr=127.0.0.1 CPUs=2 RealMemory=$memory_mb State=UNKNOWN
PartitionName=ci Nodes=$node Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$work/slurm.conf

munged --foreground --force --socket="$socket" --key-file="$work/munge/munge.key" \
  --pid-file="$work/munge/munged.pid" --log-file="$work/munged.log" \
  --seed-file="$work/munge/munged.seed" >>"$work/munged.log" 2>&1 &
pids+=($!)
for _ in $(seq 50); do [[ -S $socket ]] && break; sleep 0.1; done
[[ -S $socket ]] || { say "munged did not start" >&2; exit 1; }
slurmctld -D -i -f "$SLURM_CONF" >>"$work/slurmctld.log" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" -N "$node" >>"$work/slurmd.log" 2>&1 &
pids+=($!)
for _ in $(seq 100); do
  sinfo -h -N -o '%T' 2>/dev/null | grep -Eq '^(idle|mixed|allocated)' && break
  sleep 0.2
done
state=$(sinfo -h -N -o '%T' 2>/dev/null || true)
[[ $state =~ ^(idle|mixed|allocated) ]] || { say "the node is not up: '${state}'" >&2; exit 1; }
say "cluster up after $((SECONDS - started)) s: node $node $state, ports $port-$((port + 1))"

# --- 3. the shipped scripts --------------------------------------------------------------------
scenario=$root/scenarios/thesis-albatross-uav-log-shear.ron
params="wind.reference.speed_mps=8..11:1 initial.airspeed_mps=18..19:1"
args="--duration 10"
submitted=$(SOAR=$soar SOAR_SCENARIO=$scenario SOAR_PARAMS=$params SOAR_ARGS=$args \
  SOAR_OUT=$work/sweep SOAR_TASKS=4 SBATCH_ARGS="--chdir=$work" "$root/deploy/slurm/submit.sh")
echo "$submitted"
merge=$(sed -E 's/.*merge job ([0-9]+).*/\1/' <<<"$submitted")

# The unsharded sweep, here, while the cluster runs the shards.
# shellcheck disable=SC2086 # the lists are split on purpose
"$soar" sweep "$scenario" $(printf -- '--param %s ' $params) $args --quiet --out "$work/whole"

job_state() { scontrol show job "$1" -o 2>/dev/null | sed -nE 's/.*JobState=([A-Z_]+).*/\1/p'; }
timeout_s=${SOAR_SLURM_TIMEOUT_S:-300}
deadline=$((SECONDS + timeout_s))
while :; do
  state=$(job_state "$merge")
  case $state in
    COMPLETED) break ;;
    PENDING | RUNNING | CONFIGURING | COMPLETING | "") ;;
    *)
      scontrol show job "$merge" >&2
      say "the merge job $merge ended $state" >&2
      exit 1
      ;;
  esac
  if ((SECONDS > deadline)); then
    squeue >&2
    say "the merge job $merge did not end within $timeout_s s" >&2
    exit 1
  fi
  sleep 1
done
merged=$work/sweep/merged/results.csv
if [[ ! -f $merged ]]; then
  say "the merge job $merge ended without $merged" >&2
  exit 1
fi
for log in "$work"/sweep/logs/sweep-*; do
  grep -q 'from the SLURM job array' "$log" || { say "$log: no --shard auto line" >&2; exit 1; }
done
cmp "$work/whole/results.csv" "$merged"
cases=$(($(wc -l <"$merged") - 1))
say "ok: 4 array tasks and the dependent merge gave $cases cases, byte for byte the unsharded sweep"
