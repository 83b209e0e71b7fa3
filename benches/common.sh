# Sourced by the benchmark scripts: builds the release binary into the shared target folder
# and sets `bin`, a temporary output folder `out` (removed on exit) and `median`.
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/suspviz/target}"
cargo build --release --locked -q
bin="$CARGO_TARGET_DIR/release/suspviz"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

# The median of numbers, one per line on stdin.
median() {
  sort -g | awk '{ t[NR] = $1 } END { if (NR % 2) print t[(NR + 1) / 2]; else print (t[NR / 2] + t[NR / 2 + 1]) / 2 }'
}
