#!/usr/bin/env bash
# Times `suspviz road` on a 10 km profile at 1 cm (1,000,001 samples of two sines, CSV, as
# the test tests/roads.rs reads it): read, detrended, its PSD, ISO 8608 class and IRI.
#   benches/road_profile.sh [RUNS]        (RUNS defaults to 5)
source "$(dirname "$0")/common.sh"
runs="${1:-5}"
csv="$out/long.csv"
awk 'BEGIN { print "distance_m,elevation_mm";
  for (i = 0; i <= 1000000; i++) { x = i * 0.01; printf "%.2f,%.4f\n", x, 5 * sin(0.7 * x) + 2 * sin(3.1 * x) } }' >"$csv"
times=()
for _ in $(seq "$runs"); do
  s=$(date +%s.%N)
  "$bin" road "$csv" --format json >/dev/null
  e=$(date +%s.%N)
  times+=("$(awk -v s="$s" -v e="$e" 'BEGIN { printf "%.4f", e - s }')")
done
printf '10 km profile at 1 cm (1 M samples, CSV), suspviz road, median of %s: %.3f s wall\n' \
  "$runs" "$(printf '%s\n' "${times[@]}" | median)"
