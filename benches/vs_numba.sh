#!/usr/bin/env bash
# suspviz against a tight numba-parallel loop (benches/numba_baseline.py) on the paper's case,
# one after the other in the same minutes, on every instruction-set path this CPU has:
#   benches/vs_numba.sh [RUNS]        (RUNS defaults to 7)
# Prints each one's run-steps per second and the ratio. The numba loop needs numba in the
# tests' virtual environment (tests/python/requirements.txt), which scripts/test installs.
source "$(dirname "$0")/common.sh"
runs="${1:-7}"
steps=47040000
venv="${SUSPVIZ_VENV:-$HOME/.cache/suspviz/venv}"
if ! "$venv/bin/python" -c "import numba" 2>/dev/null; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q -r tests/python/requirements.txt
fi
grep -m1 'model name' /proc/cpuinfo | sed 's/.*: /CPU: /'
numba_line=$("$venv/bin/python" benches/numba_baseline.py --repeat "$runs")
echo "$numba_line"
numba_rate=$(echo "$numba_line" | sed -E 's/.* ([0-9.]+) M run-steps.*/\1/')
# The scalar path (software FMA) is a fallback, not a speed: not timed.
for isa in avx512 avx2 neon; do
  SUSPVIZ_ISA=$isa "$bin" schema >/dev/null 2>&1 || continue
  times=()
  for _ in $(seq "$runs"); do
    s=$(date +%s.%N)
    SUSPVIZ_ISA=$isa "$bin" run scenarios/hybrid_ad.toml --out "$out" --force --quiet --timeseries none
    e=$(date +%s.%N)
    times+=("$(awk -v s="$s" -v e="$e" 'BEGIN { printf "%.4f", e - s }')")
  done
  t=$(printf '%s\n' "${times[@]}" | median)
  awk -v isa="$isa" -v t="$t" -v n="$steps" -v nb="$numba_rate" -v r="$runs" 'BEGIN {
    rate = n / t / 1e6
    printf "suspviz run scenarios/hybrid_ad.toml --timeseries none, %s: %.3f s wall (median of %d), %.0f M run-steps/s: %.1fx the numba loop\n", isa, t, r, rate, rate / nb
  }'
done
