#!/usr/bin/env bash
# Times the real command on the paper's case and reports run-steps per second:
#   benches/run_hybrid_ad.sh [RUNS]
# Three stages, 49 points x 4 speeds x 2 loads x 120 s at 1 ms = 47 million run-steps.
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/suspviz/target}"
cargo build --release --locked -q
bin="$CARGO_TARGET_DIR/release/suspviz"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
steps=47040000
for mode in none selected; do
  best=
  for _ in $(seq "${1:-5}"); do
    s=$(date +%s.%N)
    "$bin" run scenarios/hybrid_ad.toml --out "$out" --force --quiet --timeseries "$mode"
    e=$(date +%s.%N)
    best=$(awk -v s="$s" -v e="$e" -v b="$best" 'BEGIN { t = e - s; if (b == "" || t < b) b = t; print b }')
  done
  printf 'hybrid_ad, --timeseries %-8s best of %s: %.3f s wall, %.0f M run-steps/s (outputs included)\n' \
    "$mode" "${1:-5}" "$best" "$(awk -v n="$steps" -v t="$best" 'BEGIN { print n / t / 1e6 }')"
done
du -sh "$out/hybrid_ad" | awk '{print "output folder with --timeseries selected: " $1}'
