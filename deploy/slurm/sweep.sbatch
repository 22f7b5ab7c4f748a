#!/usr/bin/env bash
# One shard of a soar sweep, as a task of a SLURM job array. submit.sh submits it with
# --array=0-(N-1) and the settings below in the environment (sbatch passes the submitter's
# environment on); each task reads its shard from SLURM_ARRAY_TASK_* (`--shard auto`) and writes
# its own folder, $SOAR_OUT/shard-<task id>. A task that is preempted and requeued resumes: the
# cases it finished are kept.
#
#   SOAR           the soar binary                          [soar, from PATH]
#   SOAR_SCENARIO  the scenario file (required)
#   SOAR_PARAMS    the swept ranges, space-separated PATH=START..END:STEP (required)
#   SOAR_OUT       the sweep's folder (required; the shards and the merge go below it)
#   SOAR_ARGS      more `soar sweep` options, e.g. "--duration 60"  [none]
#
# Change the #SBATCH lines to your cluster's (partition, account, time limit, CPUs per task).
#SBATCH --job-name=soar-sweep
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=01:00:00
set -euo pipefail
: "${SOAR_SCENARIO:?set SOAR_SCENARIO to the scenario file}"
: "${SOAR_PARAMS:?set SOAR_PARAMS to the swept ranges, PATH=START..END:STEP ...}"
: "${SOAR_OUT:?set SOAR_OUT to the sweep folder}"
params=()
for param in $SOAR_PARAMS; do
  params+=(--param "$param")
done
# shellcheck disable=SC2086 # SOAR_ARGS is a list of options, split on purpose.
exec "${SOAR:-soar}" sweep "$SOAR_SCENARIO" "${params[@]}" ${SOAR_ARGS:-} \
  --shard auto --jobs "${SLURM_CPUS_PER_TASK:-1}" \
  --out "$SOAR_OUT/shard-$SLURM_ARRAY_TASK_ID"
