//! The passes over one block of steps: the kernel, the ISO 2631 Wk filter and the running
//! statistics, each keeping its state in registers, compiled for several instruction sets
//! and picked at run time.

use multiversion::multiversion;

use super::L;
use super::comfort::WkFilter;
use super::kernel::{
    CornerSignals, Params, SIG_ACC, SIG_BUMP, SIG_REBOUND, SIG_TIRE, SIG_TIRE_FORCE, SIG_W,
    Signals, State, advance_corner_impl, advance_impl,
};
use super::lanes::V;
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
fn accumulate_corner_impl(a: &mut Acc, signals: &[CornerSignals]) {
    let (mut bn, mut bp, mut rn, mut rp) = (
        V(a.bump_n),
        V(a.bump_peak),
        V(a.rebound_n),
        V(a.rebound_peak),
    );
    let (mut tp, mut air) = (V(a.tire_force_peak), V(a.airborne_n));
    for step in signals {
        let (fb, fr, ft) = (
            V::corner_signal(step, SIG_BUMP),
            V::corner_signal(step, SIG_REBOUND),
            V::corner_signal(step, SIG_TIRE_FORCE),
        );
        bn = bn + fb.above(0.0);
        bp = fb.max(bp);
        rn = rn + fr.above(0.0);
        rp = fr.max(rp);
        tp = ft.max(tp);
        air = air + ft.not_above(0.0);
    }
    (a.bump_n, a.bump_peak, a.rebound_n, a.rebound_peak) = (bn.0, bp.0, rn.0, rp.0);
    (a.tire_force_peak, a.airborne_n) = (tp.0, air.0);
}

/// ISO 2631 Wk over one block of sprung accelerations (four biquads in transposed direct
/// form II), with the statistics of the weighted acceleration when `STATS`. A pass of its
/// own so that its eight filter states stay in registers.
#[inline(always)]
fn weigh_impl<const FMA: bool, const STATS: bool>(
    state: &mut [[L; 2]; 4],
    a: &mut Acc,
    wk: &WkFilter,
    signals: &[Signals],
) {
    let sp = V::splat;
    let mut c = [[sp(0.0); 5]; 4];
    let mut st = [[sp(0.0); 2]; 4];
    for ((c, st), (b, s)) in c
        .iter_mut()
        .zip(st.iter_mut())
        .zip(wk.sections.iter().zip(state.iter()))
    {
        *c = [sp(b.b0), sp(b.b1), sp(b.b2), sp(-b.a1), sp(-b.a2)];
        *st = [V(s[0]), V(s[1])];
    }
    let (mut aw2, mut aw4, mut aw_peak) = (V(a.aw2), V(a.aw4), V(a.aw_peak));
    for step in signals {
        let mut x = V::signal(step, SIG_ACC);
        for (st, [b0, b1, b2, na1, na2]) in st.iter_mut().zip(c) {
            let y = b0.madd::<FMA>(x, st[0]);
            st[0] = b1.madd::<FMA>(x, na1.madd::<FMA>(y, st[1]));
            st[1] = b2.madd::<FMA>(x, na2 * y);
            x = y;
        }
        if STATS {
            let a2 = x * x;
            aw2 = aw2 + a2;
            aw4 = a2.madd::<FMA>(a2, aw4);
            aw_peak = x.abs().max(aw_peak);
        }
    }
    for (s, st) in state.iter_mut().zip(&st) {
        *s = [st[0].0, st[1].0];
    }
    (a.aw2, a.aw4, a.aw_peak) = (aw2.0, aw4.0, aw_peak.0);
}

/// Running statistics over one block of signals, every accumulator a register.
#[inline(always)]
fn accumulate_impl<const FMA: bool>(a: &mut Acc, signals: &[Signals]) {
    let (mut acc2, mut ws2, mut tire2) = (V(a.acc2), V(a.ws2), V(a.tire2));
    let (mut ws_max, mut ws_min, mut acc_peak, mut tire_peak) =
        (V(a.ws_max), V(a.ws_min), V(a.acc_peak), V(a.tire_peak));
    let mut off = V(a.off);
    for step in signals {
        let (w, acc, tire) = (
            V::signal(step, SIG_W),
            V::signal(step, SIG_ACC),
            V::signal(step, SIG_TIRE),
        );
        acc2 = acc.madd::<FMA>(acc, acc2);
        ws2 = w.madd::<FMA>(w, ws2);
        tire2 = tire.madd::<FMA>(tire, tire2);
        ws_max = w.max(ws_max);
        ws_min = w.min(ws_min);
        acc_peak = acc.abs().max(acc_peak);
        tire_peak = tire.abs().max(tire_peak);
        off = off + tire.above(1.0);
    }
    (a.acc2, a.ws2, a.tire2) = (acc2.0, ws2.0, tire2.0);
    (a.ws_max, a.ws_min, a.acc_peak, a.tire_peak) = (ws_max.0, ws_min.0, acc_peak.0, tire_peak.0);
    a.off = off.0;
}

/// One block of steps: its road, the buffers the kernel writes, the step, and whether the
/// statistics count it (after the warm-up).
pub(super) struct Block<'a> {
    pub(super) road: &'a [RoadStep],
    pub(super) out: &'a mut [Signals],
    pub(super) out2: &'a mut [CornerSignals],
    pub(super) dt: f64,
    pub(super) stats: bool,
}

/// The three passes over one block: RK4, the Wk filter, the statistics (after the warm-up).
#[inline(always)]
fn block_impl<const FMA: bool, const CORNER: bool>(
    p: &Params,
    s: &mut State,
    a: &mut Acc,
    wk: &WkFilter,
    b: Block,
) {
    let Block {
        road,
        out,
        out2,
        dt,
        stats,
    } = b;
    if CORNER {
        advance_corner_impl::<FMA>(p, s, road, dt, out, out2);
    } else {
        advance_impl::<FMA>(p, s, road, dt, out);
    }
    if stats {
        weigh_impl::<FMA, true>(&mut s.wk, a, wk, out);
        accumulate_impl::<FMA>(a, out);
        if CORNER {
            accumulate_corner_impl(a, out2);
        }
    } else {
        weigh_impl::<FMA, false>(&mut s.wk, a, wk, out);
    }
}

#[multiversion(targets(
    "x86_64+avx512f+avx512vl+avx512dq+avx2+avx+fma+sse4.2",
    "x86_64+avx2+avx+fma+sse4.2",
    "aarch64+neon"
))]
pub(super) fn run_block(p: &Params, s: &mut State, a: &mut Acc, wk: &WkFilter, b: Block) {
    // The element set is chosen per batch: the paper's model never runs the corner's code.
    // Known when this instruction-set version is compiled: no lookup per block.
    let fma = const { multiversion::target::selected_target!().supports_feature_str("fma") };
    match (fma, p.corner.is_some()) {
        (true, false) => block_impl::<true, false>(p, s, a, wk, b),
        (false, false) => block_impl::<false, false>(p, s, a, wk, b),
        (true, true) => block_impl::<true, true>(p, s, a, wk, b),
        (false, true) => block_impl::<false, true>(p, s, a, wk, b),
    }
}
