"""A tight numba loop for the paper's case, as a baseline for `suspviz run`'s speed.

The same quarter car as suspviz's default model (docs/model.md §1), its damper switching
between tension and compression on the sign of the relative velocity, integrated with RK4 at
1 ms; the road precomputed as an array per speed (a hybrid A–D road of 4 × 30 s, first-order
filtered white noise, at 10, 20, 30 and 40 km/h); scalars only, RK4 unrolled by hand, reciprocals instead of
divisions, nothing allocated inside the loop, `@njit(parallel=True)` with `prange` over the runs, timed after its
compilation. It does less per run-step than suspviz: no ISO 2631 Wk filter, three statistics
(RMS body acceleration, suspension travel and dynamic tire load) instead of a dozen.

Runs: the paper's case has 49 designs (21 stiffness, 21 damping, 7 ratio points), each empty
and full, at 4 speeds: 392 runs of 120 000 steps, 47.04 million run-steps, as in suspviz.

    python benches/numba_baseline.py [--threads N] [--repeat R]

prints one line: `numba: <seconds> s, <M> M run-steps/s on <N> threads (median of R)`.
"""

import argparse
import math
import statistics
import time

import numpy as np
from numba import njit, prange, set_num_threads

DT = 0.001
SEGMENTS = [(16e-6, 30.0), (64e-6, 30.0), (256e-6, 30.0), (1024e-6, 30.0)]  # Gq(n0) m^3, s
N0 = 0.1
F0 = 0.011  # the filter's lower cut-off, cycles/m (as suspviz's F0)
SPEEDS_KMH = [10.0, 20.0, 30.0, 40.0]
MS = (1500.0, 4200.0)
MU, KT, CT = 450.0, 1.8e6, 2.0e3


def road(speed_m_s: float, seed: int = 1) -> np.ndarray:
    """zr at every half step (2n + 1 samples) and zr' at every half step: white noise through
    the first-order filter zr' = -2π f0 v zr + 2π n0 sqrt(Gq v) w, exact in each half step."""
    n = int(round(sum(d for _, d in SEGMENTS) / DT))
    rng = np.random.default_rng(seed)
    h = DT / 2
    a = 2 * math.pi * F0 * speed_m_s
    decay = math.exp(-a * h)
    z = np.empty(2 * n + 1)
    zd = np.empty(2 * n + 1)
    z[0] = 0.0
    w = rng.standard_normal(2 * n + 1) / math.sqrt(h)
    gains = np.concatenate([np.full(int(round(d / DT)) * 2, 2 * math.pi * N0 * math.sqrt(g * speed_m_s)) for g, d in SEGMENTS] + [np.zeros(1)])
    for i in range(2 * n):
        u = gains[i] * w[i]
        zd[i] = -a * z[i] + u
        z[i + 1] = decay * z[i] + (1 - decay) / a * u
    zd[2 * n] = -a * z[2 * n]
    return np.stack([z, zd])


INV_MU = 1.0 / MU


@njit(fastmath=False, inline="always")
def deriv(zs, vs, zu, vu, zr, zrd, ks, ct, cc, inv_ms):
    rv = vs - vu
    c = ct if rv > 0.0 else cc
    fs = ks * (zs - zu) + c * rv
    ft = KT * (zu - zr) + CT * (vu - zrd)
    return vs, -fs * inv_ms, vu, (fs - ft) * INV_MU


@njit(parallel=True, fastmath=False)
def simulate(roads, speed_of_run, ks, ct, cc, ms, out):
    n_runs = ks.shape[0]
    for r in prange(n_runs):
        rd = roads[speed_of_run[r]]
        steps = (rd.shape[1] - 1) // 2
        zs = vs = zu = vu = 0.0
        acc2 = ws2 = tire2 = 0.0
        k, c1, c2, m = ks[r], ct[r], cc[r], 1.0 / ms[r]
        inv_w = 1.0 / ((ms[r] + MU) * 9.81)
        h = 0.5 * DT
        for i in range(steps):
            z0, zd0 = rd[0, 2 * i], rd[1, 2 * i]
            z1, zd1 = rd[0, 2 * i + 1], rd[1, 2 * i + 1]
            z2, zd2 = rd[0, 2 * i + 2], rd[1, 2 * i + 2]
            a1, b1, c1_, d1 = deriv(zs, vs, zu, vu, z0, zd0, k, c1, c2, m)
            a2, b2, c2_, d2 = deriv(zs + h * a1, vs + h * b1, zu + h * c1_, vu + h * d1, z1, zd1, k, c1, c2, m)
            a3, b3, c3_, d3 = deriv(zs + h * a2, vs + h * b2, zu + h * c2_, vu + h * d2, z1, zd1, k, c1, c2, m)
            a4, b4, c4_, d4 = deriv(zs + DT * a3, vs + DT * b3, zu + DT * c3_, vu + DT * d3, z2, zd2, k, c1, c2, m)
            zs += DT / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4)
            vs += DT / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4)
            zu += DT / 6.0 * (c1_ + 2.0 * c2_ + 2.0 * c3_ + c4_)
            vu += DT / 6.0 * (d1 + 2.0 * d2 + 2.0 * d3 + d4)
            rv = vs - vu
            acc = -(k * (zs - zu) + (c1 if rv > 0.0 else c2) * rv) * m
            acc2 += acc * acc
            ws2 += (zs - zu) * (zs - zu)
            tl = KT * (zu - z2) * inv_w
            tire2 += tl * tl
        out[r, 0] = math.sqrt(acc2 / steps)
        out[r, 1] = math.sqrt(ws2 / steps)
        out[r, 2] = math.sqrt(tire2 / steps)


def runs():
    """The paper's 49 designs around k0, c0 (1.8 Hz, ζ = 0.4136 at full load), each empty and
    full, at every speed."""
    ms_full = MS[1]
    k0 = ms_full * (2 * math.pi * 1.8) ** 2
    c0 = 2 * 0.4136 * math.sqrt(k0 * ms_full)
    designs = [(k0 * a, c0, c0) for a in np.arange(0.5, 1.5001, 0.05)]
    designs += [(k0, c0 * b, c0 * b) for b in np.arange(0.5, 1.5001, 0.05)]
    for r in [1.0, 1.25, 1.5, 1.75, 2.0, 2.5, 3.0]:
        c = c0  # the geometric mean kept
        designs.append((k0, c * math.sqrt(r), c / math.sqrt(r)))
    rows = [(s, k, t, c, m) for s in range(len(SPEEDS_KMH)) for (k, t, c) in designs for m in MS]
    a = np.array(rows)
    return a[:, 0].astype(np.int64), a[:, 1].copy(), a[:, 2].copy(), a[:, 3].copy(), a[:, 4].copy()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--threads", type=int, default=0, help="numba threads (default: every core)")
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    if args.threads:
        set_num_threads(args.threads)
    from numba import get_num_threads

    roads = np.stack([road(v / 3.6) for v in SPEEDS_KMH])
    speed_of_run, ks, ct, cc, ms = runs()
    out = np.empty((len(ks), 3))
    simulate(roads[:, :, :201], speed_of_run[:2], ks[:2], ct[:2], cc[:2], ms[:2], out[:2])  # compile
    steps = (roads.shape[2] - 1) // 2
    run_steps = len(ks) * steps
    times = []
    for _ in range(args.repeat):
        t = time.perf_counter()
        simulate(roads, speed_of_run, ks, ct, cc, ms, out)
        times.append(time.perf_counter() - t)
    assert np.isfinite(out).all() and (out > 0).all(), "the baseline's statistics are finite and positive"
    med = statistics.median(times)
    print(f"numba: {med:.3f} s, {run_steps / med / 1e6:.1f} M run-steps/s on {get_num_threads()} threads (median of {args.repeat}; {run_steps} run-steps)")


if __name__ == "__main__":
    main()
