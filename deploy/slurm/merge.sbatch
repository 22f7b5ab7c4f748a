#!/usr/bin/env bash
# The merge of a soar sweep's shards into $SOAR_OUT/merged (results.csv there is byte for byte the
# unsharded sweep's). submit.sh submits it with --dependency=afterok:<array job>, so it starts
# once every task of the array has succeeded; `soar merge` exits 1, naming the first missing
# cases, if a shard folder is incomplete.
#
#   SOAR      the soar binary  [soar, from PATH]
#   SOAR_OUT  the sweep's folder (required)
#SBATCH --job-name=soar-merge
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=00:10:00
set -euo pipefail
: "${SOAR_OUT:?set SOAR_OUT to the sweep folder}"
exec "${SOAR:-soar}" merge "$SOAR_OUT"/shard-* --out "$SOAR_OUT/merged"
