#!/usr/bin/env bash
# Merges the shards of a map into OUT/NAME (the folder one machine would write). submit.sh
# queues it with --dependency=afterok on the array job, so it starts once every shard is in.
#SBATCH --job-name=suspviz-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=slurm-%x-%j.out
set -euo pipefail
: "${RECORDING:?set RECORDING to OUT/NAME, the folder holding shards/}"
SUSPVIZ="${SUSPVIZ:-suspviz}"
exec "$SUSPVIZ" merge "$RECORDING" --jobs "${SLURM_CPUS_PER_TASK:-1}"
