//! The passes over one block of steps: the kernel, the ISO 2631 Wk filter and the running
//! statistics, each keeping its state in registers, compiled for several instruction sets
//! and picked at run time ([`Isa`]). Each pass steps the batch in slices of the lane width
//! that the instruction set's registers hold ([`Isa::lanes`]); only the slices that hold
//! runs are stepped.

use super::comfort::WkFilter;
use super::isa::Isa;
use super::kernel::{
    CornerSignals, Params, SIG_ACC, SIG_BUMP, SIG_REBOUND, SIG_TIRE, SIG_TIRE_FORCE, SIG_W,
    Signals, State, advance_corner_impl, advance_impl,
};
use super::lanes::V;
use super::{L, LANES};
use crate::road::RoadStep;

#[derive(Default)]
pub(super) struct Acc {
    pub(super) acc2: L,
    pub(super) ws2: L,
    pub(super) tire2: L,
    pub(super) ws_max: L,
    pub(super) ws_min: L,
    pub(super) acc_peak: L,
    pub(super) tire_peak: L,
    pub(super) off: L,
    pub(super) aw2: L,
    pub(super) aw4: L,
    pub(super) aw_peak: L,
    /// Corner kernel only: steps in bump-stop and rebound-stop contact, their peak forces, the
    /// peak tire force, steps with the tire off the ground (tire force 0, with lift-off).
    pub(super) bump_n: L,
    pub(super) bump_peak: L,
    pub(super) rebound_n: L,
    pub(super) rebound_peak: L,
    pub(super) tire_force_peak: L,
    pub(super) airborne_n: L,
}

/// The corner's statistics over one block: contact steps and peak forces of the stops, the
/// peak tire force, steps with the tire off the ground.
#[inline(always)]
pub(super) fn accumulate_corner_impl<const N: usize>(
    a: &mut Acc,
    signals: &[CornerSignals],
    lo: usize,
) {
    let (mut bn, mut bp, mut rn, mut rp) = (
        V::<N>::of(&a.bump_n, lo),
        V::of(&a.bump_peak, lo),
        V::of(&a.rebound_n, lo),
        V::of(&a.rebound_peak, lo),
    );
    let (mut tp, mut air) = (V::of(&a.tire_force_peak, lo), V::of(&a.airborne_n, lo));
    for step in signals {
        let (fb, fr, ft) = (
            V::signal(step, SIG_BUMP, lo),
            V::signal(step, SIG_REBOUND, lo),
            V::signal(step, SIG_TIRE_FORCE, lo),
        );
        bn = bn + fb.above(0.0);
        bp = fb.max(bp);
        rn = rn + fr.above(0.0);
        rp = fr.max(rp);
        tp = ft.max(tp);
        air = air + ft.not_above(0.0);
    }
    for (v, l) in [
        (bn, &mut a.bump_n),
        (bp, &mut a.bump_peak),
        (rn, &mut a.rebound_n),
        (rp, &mut a.rebound_peak),
        (tp, &mut a.tire_force_peak),
        (air, &mut a.airborne_n),
    ] {
        v.put(l, lo);
    }
}

/// ISO 2631 Wk over one block of the signal `J` (the sprung acceleration, or on a two-axle
/// vehicle the body's above each axle and the seat's), four biquads in transposed direct form
/// II, with the statistics of the weighted acceleration when `STATS`; with `KEEP`, step `k`'s
/// weighted value goes to row `k` of `kept` too (as many rows as steps: the two-axle floor's
/// weighting reads them). A pass of its own so that its eight filter states stay in registers.
#[inline(always)]
pub(super) fn weigh_impl<const N: usize, const STATS: bool, const J: usize, const KEEP: bool>(
    state: &mut [[L; 2]; 4],
    a: &mut Acc,
    wk: &WkFilter,
    signals: &[Signals],
    kept: &mut [L],
    lo: usize,
) {
    let sp = V::<N>::splat;
    let mut c = [[sp(0.0); 5]; 4];
    let mut st = [[sp(0.0); 2]; 4];
    for ((c, st), (b, s)) in c
        .iter_mut()
        .zip(st.iter_mut())
        .zip(wk.sections.iter().zip(state.iter()))
    {
        *c = [sp(b.b0), sp(b.b1), sp(b.b2), sp(-b.a1), sp(-b.a2)];
        *st = [V::of(&s[0], lo), V::of(&s[1], lo)];
    }
    let (mut aw2, mut aw4, mut aw_peak) =
        (V::of(&a.aw2, lo), V::of(&a.aw4, lo), V::of(&a.aw_peak, lo));
    let mut kept = kept.iter_mut();
    for step in signals {
        let mut x = V::signal(step, J, lo);
        for (st, [b0, b1, b2, na1, na2]) in st.iter_mut().zip(c) {
            let y = b0.madd(x, st[0]);
            st[0] = b1.madd(x, na1.madd(y, st[1]));
            st[1] = b2.madd(x, na2 * y);
            x = y;
        }
        if KEEP && let Some(row) = kept.next() {
            x.put(row, lo);
        }
        if STATS {
            let a2 = x * x;
            aw2 = aw2 + a2;
            aw4 = a2.madd(a2, aw4);
            aw_peak = x.abs().max(aw_peak);
        }
    }
    for (s, st) in state.iter_mut().zip(&st) {
        st[0].put(&mut s[0], lo);
        st[1].put(&mut s[1], lo);
    }
    aw2.put(&mut a.aw2, lo);
    aw4.put(&mut a.aw4, lo);
    aw_peak.put(&mut a.aw_peak, lo);
}

/// Running statistics over one block of signals, every accumulator a register.
#[inline(always)]
pub(super) fn accumulate_impl<const N: usize>(a: &mut Acc, signals: &[Signals], lo: usize) {
    let (mut acc2, mut ws2, mut tire2) = (
        V::<N>::of(&a.acc2, lo),
        V::of(&a.ws2, lo),
        V::of(&a.tire2, lo),
    );
    let (mut ws_max, mut ws_min, mut acc_peak, mut tire_peak) = (
        V::of(&a.ws_max, lo),
        V::of(&a.ws_min, lo),
        V::of(&a.acc_peak, lo),
        V::of(&a.tire_peak, lo),
    );
    let mut off = V::of(&a.off, lo);
    for step in signals {
        let (w, acc, tire) = (
            V::signal(step, SIG_W, lo),
            V::signal(step, SIG_ACC, lo),
            V::signal(step, SIG_TIRE, lo),
        );
        acc2 = acc.madd(acc, acc2);
        ws2 = w.madd(w, ws2);
        tire2 = tire.madd(tire, tire2);
        ws_max = w.max(ws_max);
        ws_min = w.min(ws_min);
        acc_peak = acc.abs().max(acc_peak);
        tire_peak = tire.abs().max(tire_peak);
        off = off + tire.above(1.0);
    }
    for (v, l) in [
        (acc2, &mut a.acc2),
        (ws2, &mut a.ws2),
        (tire2, &mut a.tire2),
        (ws_max, &mut a.ws_max),
        (ws_min, &mut a.ws_min),
        (acc_peak, &mut a.acc_peak),
        (tire_peak, &mut a.tire_peak),
        (off, &mut a.off),
    ] {
        v.put(l, lo);
    }
}

/// One block of steps: its road, the buffers the kernel writes, the step, whether the
/// statistics count it (after the warm-up), and how many lanes hold runs.
pub(super) struct Block<'a> {
    pub(super) road: &'a [RoadStep],
    pub(super) out: &'a mut [Signals],
    pub(super) out2: &'a mut [CornerSignals],
    pub(super) dt: f64,
    pub(super) stats: bool,
    pub(super) runs: usize,
}

/// The three passes over one block, slice by slice of `N` lanes: RK4, the Wk filter, the
/// statistics (after the warm-up). A slice goes through all three before the next, so its
/// signals are still in the first-level cache.
#[inline(always)]
fn block_impl<const N: usize, const MODE: u8>(
    p: &Params,
    s: &mut State,
    a: &mut Acc,
    wk: &WkFilter,
    mut b: Block,
) {
    // Each slice's offset a constant where there are up to four: every load and store is then
    // at a known place, and the compiler keeps the slice in registers (with the offset a
    // variable, the corner kernel ran at half the speed on AVX-512).
    let n = b.runs.min(LANES);
    macro_rules! slice {
        ($lo:expr) => {
            if $lo < n {
                slice_impl::<N, MODE>(p, s, a, wk, &mut b, $lo);
            }
        };
    }
    if N == LANES {
        slice!(0);
    } else if 2 * N == LANES {
        slice!(0);
        slice!(N);
    } else if 4 * N == LANES {
        slice!(0);
        slice!(N);
        slice!(2 * N);
        slice!(3 * N);
    } else {
        for lo in (0..n).step_by(N) {
            slice!(lo);
        }
    }
}

/// The kernels [`block_impl`] runs: the paper's, the paper's writing the forces too
/// (`[damage]` without elements), the corner's.
const PAPER: u8 = 0;
const FORCES: u8 = 1;
const CORNER: u8 = 2;
/// The paper's kernel with the corner's measured spring and damper, its only elements.
const PARTS: u8 = 3;
/// The corner's with measured parts beside other elements.
const CORNER_PARTS: u8 = 4;

/// The three passes over lanes `lo..lo + N` of one block.
#[inline(always)]
fn slice_impl<const N: usize, const MODE: u8>(
    p: &Params,
    s: &mut State,
    a: &mut Acc,
    wk: &WkFilter,
    b: &mut Block,
    lo: usize,
) {
    let (road, dt) = (b.road, b.dt);
    match MODE {
        CORNER => advance_corner_impl::<N, false>(p, s, road, dt, b.out, b.out2, lo),
        CORNER_PARTS => advance_corner_impl::<N, true>(p, s, road, dt, b.out, b.out2, lo),
        PARTS => advance_impl::<N, true, true>(p, s, road, dt, b.out, b.out2, lo),
        FORCES => advance_impl::<N, true, false>(p, s, road, dt, b.out, b.out2, lo),
        _ => advance_impl::<N, false, false>(p, s, road, dt, b.out, &mut [], lo),
    }
    if b.stats {
        weigh_impl::<N, true, SIG_ACC, false>(&mut s.wk, a, wk, b.out, &mut [], lo);
        accumulate_impl::<N>(a, b.out, lo);
        if MODE != PAPER {
            accumulate_corner_impl::<N>(a, b.out2, lo);
        }
    } else {
        weigh_impl::<N, false, SIG_ACC, false>(&mut s.wk, a, wk, b.out, &mut [], lo);
    }
}

/// [`block_impl`] for the batch's element set (the paper's model never runs the corner's
/// code), `N` lanes at a time for the paper's kernel and `C` for the corner's, which holds
/// more values in its registers.
#[inline(always)]
fn blocks<const N: usize, const C: usize>(
    p: &Params,
    s: &mut State,
    a: &mut Acc,
    wk: &WkFilter,
    b: Block,
) {
    match &p.corner {
        Some(c) if c.parts_only => block_impl::<N, PARTS>(p, s, a, wk, b),
        Some(c) if c.elements && c.has_parts() => block_impl::<C, CORNER_PARTS>(p, s, a, wk, b),
        Some(c) if c.elements => block_impl::<C, CORNER>(p, s, a, wk, b),
        Some(_) => block_impl::<N, FORCES>(p, s, a, wk, b),
        None => block_impl::<N, PAPER>(p, s, a, wk, b),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,avx512dq,avx2,avx,fma,sse4.2")]
fn blocks_avx512(p: &Params, s: &mut State, a: &mut Acc, wk: &WkFilter, b: Block) {
    blocks::<{ Isa::Avx512.lanes() }, { Isa::Avx512.corner_lanes() }>(p, s, a, wk, b)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,avx,fma,sse4.2")]
fn blocks_avx2(p: &Params, s: &mut State, a: &mut Acc, wk: &WkFilter, b: Block) {
    blocks::<{ Isa::Avx2.lanes() }, { Isa::Avx2.corner_lanes() }>(p, s, a, wk, b)
}

#[cfg(target_arch = "aarch64")]
fn blocks_neon(p: &Params, s: &mut State, a: &mut Acc, wk: &WkFilter, b: Block) {
    blocks::<{ Isa::Neon.lanes() }, { Isa::Neon.corner_lanes() }>(p, s, a, wk, b)
}

fn blocks_scalar(p: &Params, s: &mut State, a: &mut Acc, wk: &WkFilter, b: Block) {
    blocks::<{ Isa::Scalar.lanes() }, { Isa::Scalar.corner_lanes() }>(p, s, a, wk, b)
}

/// One block on the instruction set `isa`, which this CPU has ([`Isa::supported`]).
pub(super) fn run_block(isa: Isa, p: &Params, s: &mut State, a: &mut Acc, wk: &WkFilter, b: Block) {
    debug_assert!(isa.supported());
    match isa {
        // SAFETY: `isa` is one this CPU supports (Isa::selected never returns another).
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 => unsafe { blocks_avx512(p, s, a, wk, b) },
        // SAFETY: as above.
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 => unsafe { blocks_avx2(p, s, a, wk, b) },
        #[cfg(target_arch = "aarch64")]
        Isa::Neon => blocks_neon(p, s, a, wk, b),
        _ => blocks_scalar(p, s, a, wk, b),
    }
}
