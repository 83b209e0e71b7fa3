//! The RK4 kernels: the paper's linear quarter car and the corner with its elements
//! (docs/model.md §1, §8.6), one step of every lane of a batch at a time.

use super::lanes::V;
use super::{L, LANES};
use crate::road::RoadStep;

/// Per-lane parameters, precomputed reciprocals.
pub(super) struct Params {
    pub(super) ks: L,
    pub(super) ct: L,
    pub(super) cc: L,
    pub(super) inv_ms: L,
    pub(super) inv_static_tire: L,
    pub(super) inv_mu: f64,
    pub(super) kt: f64,
    pub(super) ctire: f64,
    /// The corner's elements, when it has any (docs/model.md §8): the corner kernel runs.
    pub(super) corner: Option<CornerParams>,
}

/// Most ramps of one stop (one per segment of its table).
pub(super) const MAX_RAMPS: usize = crate::vehicle::corner::MAX_STOP_POINTS - 1;

/// A stop as the kernel evaluates it: `F = Σ b_i·max(0, x − p_i)` with `x` the penetration.
#[derive(Clone, Copy, Default)]
pub(super) struct Ramps {
    pub(super) n: usize,
    /// `(p_i, b_i)`: segment start, m, and slope increment, N/m.
    pub(super) r: [(f64, f64); MAX_RAMPS],
}

impl Ramps {
    pub(super) fn of(stop: Option<&crate::vehicle::corner::Stop>) -> Self {
        let mut out = Ramps::default();
        if let Some(s) = stop {
            for (slot, r) in out.r.iter_mut().zip(s.ramps()) {
                *slot = r;
            }
            out.n = s.len - 1;
        }
        out
    }
}

/// Per-lane and per-batch parameters of the corner kernel. An absent element is neutral:
/// a stop without ramps gives 0, infinite knees leave the damper linear, an infinite tire
/// cap leaves the tire linear.
pub(super) struct CornerParams {
    /// Bump-stop penetration `x_b = off_b − w`, `off_b = Δ − clearance`.
    pub(super) off_b: L,
    /// Rebound-stop penetration `x_r = w − off_r`, `off_r = Δ + clearance`.
    pub(super) off_r: L,
    pub(super) bump: Ramps,
    pub(super) rebound: Ramps,
    pub(super) knee_t: f64,
    pub(super) knee_c: f64,
    pub(super) slope: f64,
    /// `W/mu` with lift-off, else +inf: `ft/mu = min(ft_lin/mu, W/mu)`.
    pub(super) cap_mu: L,
    /// `W = (ms + mu)·g`, N, and its reciprocal.
    pub(super) w: L,
    pub(super) inv_w: L,
    pub(super) lift_off: bool,
    pub(super) bump_on: bool,
    pub(super) rebound_on: bool,
}

#[derive(Default)]
pub(super) struct State {
    /// Suspension travel `zs − zu` and its rate (see [`LaneParams`]).
    pub(super) w: L,
    pub(super) vw: L,
    pub(super) zu: L,
    pub(super) vu: L,
    pub(super) wk: [[L; 2]; 4],
}

/// Signals the kernel writes per step and lane, signal-major within a step (so the stores
/// stay whole registers): suspension travel `zs − zu`, `zu`, sprung acceleration, tire load
/// coefficient. Statistics and traces are made from them.
pub(super) const SIGNALS: usize = 4;
pub(super) const SIG_W: usize = 0;
pub(super) const SIG_ZU: usize = 1;
pub(super) const SIG_ACC: usize = 2;
pub(super) const SIG_TIRE: usize = 3;
/// One step of signals.
pub(super) type Signals = [f64; SIGNALS * LANES];
/// The corner kernel's further signals per step and lane: bump-stop, rebound-stop and tire
/// force, N. A buffer of their own, so that the paper's kernel does not carry them.
pub(super) const CORNER_SIGNALS: usize = 3;
pub(super) const SIG_BUMP: usize = 0;
pub(super) const SIG_REBOUND: usize = 1;
pub(super) const SIG_TIRE_FORCE: usize = 2;
pub(super) type CornerSignals = [f64; CORNER_SIGNALS * LANES];

/// The lane parameters of [`Params`] as registers, in the form the kernel needs them.
///
/// The kernel integrates the state `(w, vw, zu, vu)` with `w = zs − zu`, `vw = vs − vu`:
/// RK4 commutes with a linear change of variables, so this is the same integration as in
/// `(zs, vs, zu, vu)` (up to rounding), but the damper's switch and the spring read `w, vw`
/// directly, the sprung acceleration is never needed inside a step, and the road's part of
/// the tire force is one broadcast value per stage. About a quarter fewer operations.
pub(super) struct LaneParams {
    pub(super) ks: V,
    pub(super) ct: V,
    pub(super) cc: V,
    /// `−1/ms`.
    pub(super) neg_inv_ms: V,
    /// `−(1/ms + 1/mu)`: `d(vw)/dt = fs·kw + ft/mu`.
    pub(super) kw: V,
    pub(super) inv_mu: V,
    /// `kt/mu`, `ct/mu`.
    pub(super) kt_mu: V,
    pub(super) ctire_mu: V,
}

impl LaneParams {
    /// Suspension force on the unsprung mass (spring plus damper, positive in extension).
    #[inline(always)]
    fn spring<const FMA: bool>(&self, w: V, vw: V) -> V {
        // `ks·w` does not wait for `vw`, the last value of a stage to be ready.
        vw.positive_then(self.ct, self.cc)
            .madd::<FMA>(vw, self.ks * w)
    }
    /// `(d(vw)/dt, d(vu)/dt)` from the suspension force and the road term
    /// `road_mu = (kt·zr + ct·żr)/mu` (gravity balanced by the static deflections).
    #[inline(always)]
    fn accel<const FMA: bool>(&self, fs: V, zu: V, vu: V, road_mu: f64) -> (V, V) {
        let ft_mu = self
            .ctire_mu
            .madd::<FMA>(vu, self.kt_mu.madd::<FMA>(zu, V::splat(-road_mu)));
        (
            fs.madd::<FMA>(self.kw, ft_mu),
            fs.madd::<FMA>(self.inv_mu, -ft_mu),
        )
    }
}

impl LaneParams {
    /// The batch's parameters as lane vectors, for both kernels.
    #[inline(always)]
    fn of(p: &Params) -> LaneParams {
        let sp = V::splat;
        LaneParams {
            ks: V(p.ks),
            ct: V(p.ct),
            cc: V(p.cc),
            neg_inv_ms: -V(p.inv_ms),
            kw: -(V(p.inv_ms) + sp(p.inv_mu)),
            inv_mu: sp(p.inv_mu),
            kt_mu: sp(p.kt * p.inv_mu),
            ctire_mu: sp(p.ctire * p.inv_mu),
        }
    }
}

/// `x + dt/6·(k1 + 2·k2 + 2·k3) + dt/6·k4`, the last stage's rate entering last (it is the
/// last to be ready). A function, not a closure: closures are not always inlined.
#[inline(always)]
pub(super) fn rk4_sum<const FMA: bool>(dt6: V, x: V, [k1, k2, k3, k4]: [V; 4]) -> V {
    dt6.madd::<FMA>(
        k4,
        dt6.madd::<FMA>(V::splat(2.0).madd::<FMA>(k2 + k3, k1), x),
    )
}

#[inline(always)]
pub(super) fn advance_impl<const FMA: bool>(
    p: &Params,
    s: &mut State,
    road: &[RoadStep],
    dt: f64,
    out: &mut [Signals],
) {
    let sp = V::splat;
    let (h, dt_, dt6) = (sp(0.5 * dt), sp(dt), sp(dt / 6.0));
    let (kt_mu, ctire_mu) = (p.kt * p.inv_mu, p.ctire * p.inv_mu);
    let m = LaneParams::of(p);
    let itire = V(p.inv_static_tire);
    let (mut w, mut vw, mut zu, mut vu) = (V(s.w), V(s.vw), V(s.zu), V(s.vu));
    // The suspension force at the step start: the end of the previous step's.
    let mut fs = m.spring::<FMA>(w, vw);
    for (r, o) in road.iter().zip(out.iter_mut()) {
        let rm = [0, 1, 2, 3].map(|j| kt_mu * r.z[j] + ctire_mu * r.zd[j]);
        let (dvw1, au1) = m.accel::<FMA>(fs, zu, vu, rm[0]);
        let (w2, vw2, zu2, vu2) = (
            h.madd::<FMA>(vw, w),
            h.madd::<FMA>(dvw1, vw),
            h.madd::<FMA>(vu, zu),
            h.madd::<FMA>(au1, vu),
        );
        let (dvw2, au2) = m.accel::<FMA>(m.spring::<FMA>(w2, vw2), zu2, vu2, rm[1]);
        let (w3, vw3, zu3, vu3) = (
            h.madd::<FMA>(vw2, w),
            h.madd::<FMA>(dvw2, vw),
            h.madd::<FMA>(vu2, zu),
            h.madd::<FMA>(au2, vu),
        );
        let (dvw3, au3) = m.accel::<FMA>(m.spring::<FMA>(w3, vw3), zu3, vu3, rm[2]);
        let (w4, vw4, zu4, vu4) = (
            dt_.madd::<FMA>(vw3, w),
            dt_.madd::<FMA>(dvw3, vw),
            dt_.madd::<FMA>(vu3, zu),
            dt_.madd::<FMA>(au3, vu),
        );
        let (dvw4, au4) = m.accel::<FMA>(m.spring::<FMA>(w4, vw4), zu4, vu4, rm[3]);
        (w, vw, zu, vu) = (
            rk4_sum::<FMA>(dt6, w, [vw, vw2, vw3, vw4]),
            rk4_sum::<FMA>(dt6, vw, [dvw1, dvw2, dvw3, dvw4]),
            rk4_sum::<FMA>(dt6, zu, [vu, vu2, vu3, vu4]),
            rk4_sum::<FMA>(dt6, vu, [au1, au2, au3, au4]),
        );

        // Outputs at the end of the step.
        fs = m.spring::<FMA>(w, vw);
        let acc = fs * m.neg_inv_ms;
        let tire = (zu - sp(r.z_end)) * itire;

        for (j, sig) in [w, zu, acc, tire].iter().enumerate() {
            o[j * LANES..(j + 1) * LANES].copy_from_slice(&sig.0);
        }
    }
    (s.w, s.vw, s.zu, s.vu) = (w.0, vw.0, zu.0, vu.0);
}

/// The corner's elements as registers (docs/model.md §8.6).
pub(super) struct CornerModel<'a> {
    pub(super) off_b: V,
    pub(super) off_r: V,
    pub(super) neg_knee_c: V,
    pub(super) knee_t: V,
    pub(super) slope: V,
    pub(super) cap_mu: V,
    pub(super) bump: &'a Ramps,
    pub(super) rebound: &'a Ramps,
}

/// `Σ b_i·max(0, x − p_i)`: a stop's force at penetration `x` (0 for `x ≤ 0`).
#[inline(always)]
pub(super) fn stop_force<const FMA: bool>(x: V, r: &Ramps) -> V {
    let z = V::splat(0.0);
    let mut f = z;
    // Most of the time no lane touches the stop: one test of the batch instead of the table.
    if !x.any_positive() {
        return f;
    }
    for &(p, b) in &r.r[..r.n] {
        f = (x - V::splat(p)).max(z).madd::<FMA>(V::splat(b), f);
    }
    f
}

impl CornerModel<'_> {
    /// Suspension force (spring, blow-off damper, rebound stop minus bump stop; positive in
    /// extension), with the bump-stop and rebound-stop forces.
    #[inline(always)]
    fn suspension<const FMA: bool>(&self, m: &LaneParams, w: V, vw: V) -> (V, V, V) {
        let c = vw.positive_then(m.ct, m.cc);
        let vc = vw.max(self.neg_knee_c).min(self.knee_t);
        let vd = self.slope.madd::<FMA>(vw - vc, vc);
        let fb = stop_force::<FMA>(self.off_b - w, self.bump);
        let fr = stop_force::<FMA>(w - self.off_r, self.rebound);
        (c.madd::<FMA>(vd, m.ks * w) + (fr - fb), fb, fr)
    }
    /// [`LaneParams::accel`] with the tire force capped at `W` (lift-off; the cap is +inf without).
    #[inline(always)]
    fn accel<const FMA: bool>(&self, m: &LaneParams, fs: V, zu: V, vu: V, road_mu: f64) -> (V, V) {
        let ft_mu = m
            .ctire_mu
            .madd::<FMA>(vu, m.kt_mu.madd::<FMA>(zu, V::splat(-road_mu)))
            .min(self.cap_mu);
        (
            fs.madd::<FMA>(m.kw, ft_mu),
            fs.madd::<FMA>(m.inv_mu, -ft_mu),
        )
    }
}

/// The RK4 step of [`advance_impl`] with the corner's elements (docs/model.md §8.6), the same
/// stages in the same coordinates; it also writes the stop and tire forces.
#[inline(always)]
pub(super) fn advance_corner_impl<const FMA: bool>(
    p: &Params,
    s: &mut State,
    road: &[RoadStep],
    dt: f64,
    out: &mut [Signals],
    out2: &mut [CornerSignals],
) {
    let cp = p
        .corner
        .as_ref()
        .expect("the corner kernel runs on a corner");
    let sp = V::splat;
    let (h, dt_, dt6) = (sp(0.5 * dt), sp(dt), sp(dt / 6.0));
    let (kt_mu, ctire_mu) = (p.kt * p.inv_mu, p.ctire * p.inv_mu);
    let m = LaneParams::of(p);
    let e = CornerModel {
        off_b: V(cp.off_b),
        off_r: V(cp.off_r),
        neg_knee_c: sp(-cp.knee_c),
        knee_t: sp(cp.knee_t),
        slope: sp(cp.slope),
        cap_mu: V(cp.cap_mu),
        bump: &cp.bump,
        rebound: &cp.rebound,
    };
    let (itire, w_n, inv_w, cap_n) = (
        V(p.inv_static_tire),
        V(cp.w),
        V(cp.inv_w),
        V(cp.cap_mu) * sp(1.0 / p.inv_mu),
    );
    let (kt, ctire) = (sp(p.kt), sp(p.ctire));
    let (mut w, mut vw, mut zu, mut vu) = (V(s.w), V(s.vw), V(s.zu), V(s.vu));
    let mut fs = e.suspension::<FMA>(&m, w, vw).0;
    for ((r, o), o2) in road.iter().zip(out.iter_mut()).zip(out2.iter_mut()) {
        let rm = [0, 1, 2, 3].map(|j| kt_mu * r.z[j] + ctire_mu * r.zd[j]);
        let (dvw1, au1) = e.accel::<FMA>(&m, fs, zu, vu, rm[0]);
        let (w2, vw2, zu2, vu2) = (
            h.madd::<FMA>(vw, w),
            h.madd::<FMA>(dvw1, vw),
            h.madd::<FMA>(vu, zu),
            h.madd::<FMA>(au1, vu),
        );
        let (dvw2, au2) = e.accel::<FMA>(&m, e.suspension::<FMA>(&m, w2, vw2).0, zu2, vu2, rm[1]);
        let (w3, vw3, zu3, vu3) = (
            h.madd::<FMA>(vw2, w),
            h.madd::<FMA>(dvw2, vw),
            h.madd::<FMA>(vu2, zu),
            h.madd::<FMA>(au2, vu),
        );
        let (dvw3, au3) = e.accel::<FMA>(&m, e.suspension::<FMA>(&m, w3, vw3).0, zu3, vu3, rm[2]);
        let (w4, vw4, zu4, vu4) = (
            dt_.madd::<FMA>(vw3, w),
            dt_.madd::<FMA>(dvw3, vw),
            dt_.madd::<FMA>(vu3, zu),
            dt_.madd::<FMA>(au3, vu),
        );
        let (dvw4, au4) = e.accel::<FMA>(&m, e.suspension::<FMA>(&m, w4, vw4).0, zu4, vu4, rm[3]);
        (w, vw, zu, vu) = (
            rk4_sum::<FMA>(dt6, w, [vw, vw2, vw3, vw4]),
            rk4_sum::<FMA>(dt6, vw, [dvw1, dvw2, dvw3, dvw4]),
            rk4_sum::<FMA>(dt6, zu, [vu, vu2, vu3, vu4]),
            rk4_sum::<FMA>(dt6, vu, [au1, au2, au3, au4]),
        );

        // Outputs at the end of the step; the tire from zr at the step's end and zr' of the
        // last stage.
        let (f, fb, fr) = e.suspension::<FMA>(&m, w, vw);
        fs = f;
        let acc = fs * m.neg_inv_ms;
        let ft = kt
            .madd::<FMA>(zu - sp(r.z_end), ctire * (vu - sp(r.zd[3])))
            .min(cap_n);
        let tire_force = w_n - ft;
        let tire = if cp.lift_off {
            (ft * inv_w).min(sp(1.0))
        } else {
            (zu - sp(r.z_end)) * itire
        };
        for (j, sig) in [w, zu, acc, tire].iter().enumerate() {
            o[j * LANES..(j + 1) * LANES].copy_from_slice(&sig.0);
        }
        for (j, sig) in [fb, fr, tire_force].iter().enumerate() {
            o2[j * LANES..(j + 1) * LANES].copy_from_slice(&sig.0);
        }
    }
    (s.w, s.vw, s.zu, s.vu) = (w.0, vw.0, zu.0, vu.0);
}
