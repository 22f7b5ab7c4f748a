#!/usr/bin/env bash
# Submits a soar sweep to SLURM as a job array of SOAR_TASKS shards (sweep.sbatch) and a merge
# (merge.sbatch) that runs after every shard has succeeded (--dependency=afterok), and prints the
# two job ids. The merged results are $SOAR_OUT/merged/results.csv, the logs $SOAR_OUT/logs/.
#
#   SOAR_SCENARIO=scenarios/thesis-albatross-uav-log-shear.ron \
#   SOAR_PARAMS="wind.reference.speed_mps=6..12:0.5 initial.airspeed_mps=16..24:1" \
#   SOAR_OUT=$HOME/sweeps/thesis SOAR_TASKS=16 deploy/slurm/submit.sh
#
#   SOAR_TASKS    number of array tasks (shards)  [4]
#   SBATCH_ARGS   more sbatch options for both jobs, e.g. "--partition=short --account=me"  [none]
# and SOAR, SOAR_SCENARIO, SOAR_PARAMS, SOAR_OUT, SOAR_ARGS as in sweep.sbatch.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
: "${SOAR_SCENARIO:?set SOAR_SCENARIO to the scenario file}"
: "${SOAR_PARAMS:?set SOAR_PARAMS to the swept ranges, PATH=START..END:STEP ...}"
: "${SOAR_OUT:?set SOAR_OUT to the sweep folder}"
tasks=${SOAR_TASKS:-4}
if ! [[ $tasks =~ ^[1-9][0-9]*$ ]]; then
  echo "submit.sh: SOAR_TASKS=$tasks: expected a whole number ≥ 1" >&2
  exit 3
fi
# The jobs may start in another directory: hand them absolute paths.
mkdir -p "$SOAR_OUT/logs"
SOAR_OUT=$(cd "$SOAR_OUT" && pwd)
SOAR_SCENARIO=$(cd "$(dirname "$SOAR_SCENARIO")" && pwd)/$(basename "$SOAR_SCENARIO")
export SOAR_SCENARIO SOAR_PARAMS SOAR_OUT SOAR_ARGS="${SOAR_ARGS:-}" SOAR="${SOAR:-soar}"
# shellcheck disable=SC2086 # SBATCH_ARGS is a list of options, split on purpose.
array=$(sbatch --parsable ${SBATCH_ARGS:-} --array="0-$((tasks - 1))" \
  --output="$SOAR_OUT/logs/sweep-%A_%a.out" "$here/sweep.sbatch")
array=${array%%;*} # --parsable prints "jobid" or "jobid;cluster"
# shellcheck disable=SC2086
merge=$(sbatch --parsable ${SBATCH_ARGS:-} --dependency="afterok:$array" --kill-on-invalid-dep=yes \
  --output="$SOAR_OUT/logs/merge-%j.out" "$here/merge.sbatch")
merge=${merge%%;*}
echo "array job $array ($tasks tasks), merge job $merge: $SOAR_OUT/merged/results.csv"
