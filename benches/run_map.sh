#!/usr/bin/env bash
# Times the real command on the design study of the paper's case (scenarios/hybrid_ad_map.toml:
# the three stages, then a 41 x 41 stiffness x damping map over 3 seeds at 4 speeds, both
# loads: 40,344 map runs + 1,176 stage runs, 120 s at 1 ms each, 4.98 G run-steps), with
# `--timeseries none`, and prints the median wall time, the peak resident memory and the
# size of sweeps.rrd:
#   benches/run_map.sh [RUNS]        (RUNS defaults to 3)
source "$(dirname "$0")/common.sh"
runs="${1:-3}"
steps=4982400000
times=()
rss=0
for _ in $(seq "$runs"); do
  /usr/bin/time -f '%e %M' -o "$out/time" "$bin" run scenarios/hybrid_ad_map.toml --out "$out" --force --quiet --timeseries none
  read -r t m < "$out/time"
  times+=("$t")
  rss=$(( m > rss ? m : rss ))
done
median=$(printf '%s\n' "${times[@]}" | median)
printf 'hybrid_ad_map --timeseries none, median of %s: %.2f s wall (%.0f M run-steps/s), peak RSS %.0f MB\n' \
  "$runs" "$median" "$(awk -v n="$steps" -v t="$median" 'BEGIN { print n / t / 1e6 }')" "$(awk -v k="$rss" 'BEGIN { print k / 1024 }')"
du -h "$out/hybrid_ad_map/sweeps.rrd" | awk '{print "sweeps.rrd: " $1}'
