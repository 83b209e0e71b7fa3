#!/usr/bin/env bash
# Times a sharded map against the same map on one machine: the 41 x 41 map of
# scenarios/hybrid_ad_map.toml as a map alone (its [matching] removed, the ratio fixed at 1.5):
# 41 x 41 points x 4 speeds x 3 seeds x 2 loads = 40,344 runs of 120 s at 1 ms.
#   benches/shard_map.sh [SHARDS] [TIMESERIES]     (defaults: 4, selected)
# Prints the CPU time (user + system) of the unsharded run, of the shards run one after
# another, and the merge's wall and CPU time.
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/suspviz/target}"
cargo build --release --locked -q
bin="$CARGO_TARGET_DIR/release/suspviz"
shards="${1:-4}"
ts="${2:-selected}"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
# The map alone: drop the [matching] table, fix the ratio the stages chose.
awk '/^\[matching\]/ { skip = 1; next } /^\[/ { skip = 0 } !skip' scenarios/hybrid_ad_map.toml |
  sed 's/^name = "hybrid_ad_map"/name = "map40k"/; s/^# ratio: .*/ratio = 1.5/' > "$dir/map40k.toml"
"$bin" check "$dir/map40k.toml" | grep -E 'stage|total'

# CPU seconds (user + system) and wall seconds of one command.
cpu() {
  /usr/bin/time -f '%U %S %e' -o "$dir/time" "$@" > /dev/null
  awk '{ printf "%.2f %.2f\n", $1 + $2, $3 }' "$dir/time"
}
read -r whole_cpu whole_wall < <(cpu "$bin" run "$dir/map40k.toml" --out "$dir/whole" --quiet --timeseries "$ts")
total=0
for i in $(seq 0 $((shards - 1))); do
  read -r c _ < <(cpu "$bin" run "$dir/map40k.toml" --out "$dir/sharded" --quiet --timeseries "$ts" --shard "$i/$shards")
  total=$(awk -v a="$total" -v b="$c" 'BEGIN { print a + b }')
done
read -r merge_cpu merge_wall < <(cpu "$bin" merge "$dir/sharded/map40k" --quiet)
cmp "$dir/whole/map40k/indexes.parquet" "$dir/sharded/map40k/indexes.parquet"
echo "unsharded:          ${whole_cpu} s CPU (${whole_wall} s wall), --timeseries $ts"
echo "$shards shards in a row: ${total} s CPU: $(awk -v a="$total" -v b="$whole_cpu" 'BEGIN { printf "%.3f", a / b }') x the unsharded run"
echo "merge:              ${merge_wall} s wall, ${merge_cpu} s CPU; with the shards $(awk -v a="$total" -v m="$merge_cpu" -v b="$whole_cpu" 'BEGIN { printf "%.3f", (a + m) / b }') x"
echo "indexes.parquet of the merge and of the unsharded run: identical bytes"
