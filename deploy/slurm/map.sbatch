#!/usr/bin/env bash
# One shard of a map per task of a Slurm job array. Submit it with submit.sh (which also
# queues the merge after every task succeeded), or by hand:
#   sbatch --array=0-3 --export=ALL,SCENARIO=scenarios/map_study.toml,OUT=recordings deploy/slurm/map.sbatch
# suspviz reads its shard from SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_MIN and
# SLURM_ARRAY_TASK_COUNT, so the array must have no gaps (--array=0-3, not --array=0,2).
# Each task writes OUT/NAME/shards/I-of-N/ atomically; --force lets a requeued task replace
# its own earlier attempt.
#SBATCH --job-name=suspviz-map
#SBATCH --array=0-3
#SBATCH --cpus-per-task=1
#SBATCH --output=slurm-%x-%A_%a.out
set -euo pipefail
: "${SCENARIO:?set SCENARIO to the scenario file (a [map] alone)}"
OUT="${OUT:-recordings}"
SUSPVIZ="${SUSPVIZ:-suspviz}"
exec "$SUSPVIZ" run "$SCENARIO" --out "$OUT" --jobs "${SLURM_CPUS_PER_TASK:-1}" --force
