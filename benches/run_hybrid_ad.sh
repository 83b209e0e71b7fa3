#!/usr/bin/env bash
# Times the real command on the paper's case, as a user runs it (default outputs:
# `--timeseries selected`, `--decimate 10`), and prints the median wall time:
#   benches/run_hybrid_ad.sh [RUNS]        (RUNS defaults to 7)
# For reference it also times the simulation alone (`--timeseries none`).
# Three stages, 49 points x 4 speeds x 2 loads x 120 s at 1 ms = 47 million run-steps.
source "$(dirname "$0")/common.sh"
runs="${1:-7}"
steps=47040000

# Median wall time, s, of `runs` runs of the command with the extra arguments given.
timed() {
  local times=()
  for _ in $(seq "$runs"); do
    local s e
    s=$(date +%s.%N)
    "$bin" run scenarios/hybrid_ad.toml --out "$out" --force --quiet "$@"
    e=$(date +%s.%N)
    times+=("$(awk -v s="$s" -v e="$e" 'BEGIN { printf "%.4f", e - s }')")
  done
  printf '%s\n' "${times[@]}" | median
}

sim=$(timed --timeseries none)
full=$(timed)
printf 'hybrid_ad, simulation only (--timeseries none), median of %s: %.3f s wall\n' "$runs" "$sim"
printf 'hybrid_ad, default outputs, median of %s: %.3f s wall, %.0f M run-steps/s (outputs included)\n' \
  "$runs" "$full" "$(awk -v n="$steps" -v t="$full" 'BEGIN { print n / t / 1e6 }')"
du -sh "$out/hybrid_ad" | awk '{print "output folder with the default outputs: " $1}'
