#!/usr/bin/env bash
# Runs a map on a Slurm cluster: an array job of SHARDS tasks (deploy/slurm/map.sbatch),
# then the merge (deploy/slurm/merge.sbatch) once every task has succeeded.
#   deploy/slurm/submit.sh SCENARIO [SHARDS] [OUT]      (defaults: 4 shards, recordings)
# Extra sbatch options (partition, account, time) go in SBATCH_ARGS, e.g.
#   SBATCH_ARGS="--partition=short --time=01:00:00" deploy/slurm/submit.sh scenarios/map_study.toml 16
# Prints the two job ids (array, merge). The result is OUT/NAME, NAME the scenario's name.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
scenario="${1:?usage: submit.sh SCENARIO [SHARDS] [OUT]}"
shards="${2:-4}"
out="${3:-recordings}"
name="$(sed -n 's/^[[:space:]]*name[[:space:]]*=[[:space:]]*"\([^"]*\)".*/\1/p' "$scenario" | head -1)"
[ -n "$name" ] || { echo "submit.sh: no name = \"...\" line in $scenario" >&2; exit 2; }
# Check the scenario here, before anything is queued.
"${SUSPVIZ:-suspviz}" check "$scenario" >/dev/null
# shellcheck disable=SC2086 # SBATCH_ARGS is a list of options
array=$(sbatch --parsable ${SBATCH_ARGS:-} --array="0-$((shards - 1))" \
  --export="ALL,SCENARIO=$scenario,OUT=$out" "$here/map.sbatch")
array="${array%%;*}"
# shellcheck disable=SC2086
merge=$(sbatch --parsable ${SBATCH_ARGS:-} --dependency="afterok:$array" --kill-on-invalid-dep=yes \
  --export="ALL,RECORDING=$out/$name" "$here/merge.sbatch")
echo "$array ${merge%%;*}"
