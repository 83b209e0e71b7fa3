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
            let ramps = s.ramps();
            out.n = ramps.len();
            for (slot, r) in out.r.iter_mut().zip(ramps) {
                *slot = r;
            }
        }
        out
    }
}

/// Most ramps of a measured part's curve on one side of 0 (one per interior point).
pub(super) const MAX_PART_RAMPS: usize = crate::vehicle::corner::MAX_PART_POINTS - 2;

/// A measured damper as the kernel evaluates it (docs/model.md §8.10): the force is
/// `s·vw + c·(Σ_up b_i·max(0, vw − p_i) + Σ_down b_j·max(0, p_j − vw))`, `c` the lane's
/// coefficient of the direction, the ramps those of the curve divided by its equivalent
/// coefficient of their side (the down ramps' slope changes negated), and `s` the lane's
/// slope at 0 of its direction.
#[derive(Clone, Copy)]
pub(super) struct DamperRamps {
    pub(super) n_up: usize,
    pub(super) up: [(f64, f64); MAX_PART_RAMPS],
    pub(super) n_down: usize,
    pub(super) down: [(f64, f64); MAX_PART_RAMPS],
    /// `c_t·s_right/c_t0` and `c_c·s_left/c_c0` per lane, N·s/m.
    pub(super) slope_t: L,
    pub(super) slope_c: L,
}

/// A measured spring as the kernel evaluates it, about each lane's static deflection `δs`
/// (docs/model.md §8.10): the spring's force beyond static is
/// `ks·w + Σ_j b_j·max(0, w − r_j) + Σ_i e_i·max(0, −w − q_i)`, `ks` the lane's tangent rate
/// at rest, `r_j` the distances down to the breakpoints at or below the segment it rests on
/// (extension passes them), `q_i` up to those above (compression passes them), `b_j`, `e_i`
/// the scaled changes of slope there, with signs. Each lane's distances ascend; a lane with
/// fewer breakpoints than the batch's most has the rest at +inf (never reached).
#[derive(Clone, Copy)]
pub(super) struct SpringRamps {
    pub(super) n_down: usize,
    pub(super) r: [L; MAX_PART_RAMPS],
    pub(super) b: [L; MAX_PART_RAMPS],
    pub(super) n_up: usize,
    pub(super) q: [L; MAX_PART_RAMPS],
    pub(super) e: [L; MAX_PART_RAMPS],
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
    /// A measured damper (no knee then) and spring, boxed: most corners have neither.
    pub(super) damper: Option<Box<DamperRamps>>,
    pub(super) spring: Option<Box<SpringRamps>>,
    /// `W/mu` with lift-off, else +inf: `ft/mu = min(ft_lin/mu, W/mu)`.
    pub(super) cap_mu: L,
    /// `W = (ms + mu)·g`, N, and its reciprocal.
    pub(super) w: L,
    pub(super) inv_w: L,
    pub(super) lift_off: bool,
    pub(super) bump_on: bool,
    pub(super) rebound_on: bool,
    /// The corner has elements (stops, lift-off, blow-off): the corner kernel runs. Without,
    /// the parameters are here for the forces alone (`[damage]`), which the paper's kernel
    /// writes with the same arithmetic.
    pub(super) elements: bool,
    /// [`Corner::measured_parts_only`](crate::vehicle::corner::Corner::measured_parts_only):
    /// the paper's kernel runs with the measured parts ([`advance_impl`] with `PARTS`).
    pub(super) parts_only: bool,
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
/// The corner kernel's further signals per step and lane: bump-stop, rebound-stop, tire and
/// suspension force, N. A buffer of their own, so that the paper's kernel does not carry them.
pub(super) const CORNER_SIGNALS: usize = 4;
pub(super) const SIG_BUMP: usize = 0;
pub(super) const SIG_REBOUND: usize = 1;
pub(super) const SIG_TIRE_FORCE: usize = 2;
/// What the spring, the damper and the stops put into the body's mount (positive in
/// extension), the force whose cycles `[damage]` counts.
pub(super) const SIG_SUSPENSION_FORCE: usize = 3;
pub(super) type CornerSignals = [f64; CORNER_SIGNALS * LANES];

/// The lane parameters of [`Params`] as registers, in the form the kernel needs them.
///
/// The kernel integrates the state `(w, vw, zu, vu)` with `w = zs − zu`, `vw = vs − vu`:
/// RK4 commutes with a linear change of variables, so this is the same integration as in
/// `(zs, vs, zu, vu)` (up to rounding), but the damper's switch and the spring read `w, vw`
/// directly, the sprung acceleration is never needed inside a step, and the road's part of
/// the tire force is one broadcast value per stage. About a quarter fewer operations.
pub(super) struct LaneParams<const N: usize> {
    pub(super) ks: V<N>,
    pub(super) ct: V<N>,
    pub(super) cc: V<N>,
    /// `−1/ms`.
    pub(super) neg_inv_ms: V<N>,
    /// `−(1/ms + 1/mu)`: `d(vw)/dt = fs·kw + ft/mu`.
    pub(super) kw: V<N>,
    pub(super) inv_mu: V<N>,
    /// `kt/mu`, `ct/mu`.
    pub(super) kt_mu: V<N>,
    pub(super) ctire_mu: V<N>,
}

impl<const N: usize> LaneParams<N> {
    /// Suspension force on the unsprung mass (spring plus damper, positive in extension).
    #[inline(always)]
    fn spring(&self, w: V<N>, vw: V<N>) -> V<N> {
        // `ks·w` does not wait for `vw`, the last value of a stage to be ready.
        vw.positive_then(self.ct, self.cc).madd(vw, self.ks * w)
    }
    /// `(d(vw)/dt, d(vu)/dt)` from the suspension force and the road term
    /// `road_mu = (kt·zr + ct·żr)/mu` (gravity balanced by the static deflections).
    #[inline(always)]
    fn accel(&self, fs: V<N>, zu: V<N>, vu: V<N>, road_mu: f64) -> (V<N>, V<N>) {
        let ft_mu = self
            .ctire_mu
            .madd(vu, self.kt_mu.madd(zu, V::splat(-road_mu)));
        (fs.madd(self.kw, ft_mu), fs.madd(self.inv_mu, -ft_mu))
    }
}

impl<const N: usize> LaneParams<N> {
    /// Lanes `lo..lo + N` of the batch's parameters as lane vectors, for both kernels.
    #[inline(always)]
    pub(super) fn of(p: &Params, lo: usize) -> Self {
        let sp = V::splat;
        LaneParams {
            ks: V::of(&p.ks, lo),
            ct: V::of(&p.ct, lo),
            cc: V::of(&p.cc, lo),
            neg_inv_ms: -V::of(&p.inv_ms, lo),
            kw: -(V::of(&p.inv_ms, lo) + sp(p.inv_mu)),
            inv_mu: sp(p.inv_mu),
            kt_mu: sp(p.kt * p.inv_mu),
            ctire_mu: sp(p.ctire * p.inv_mu),
        }
    }
}

/// `x + dt/6·(k1 + 2·k2 + 2·k3) + dt/6·k4`, the last stage's rate entering last (it is the
/// last to be ready). A function, not a closure: closures are not always inlined.
#[inline(always)]
pub(super) fn rk4_sum<const N: usize>(dt6: V<N>, x: V<N>, [k1, k2, k3, k4]: [V<N>; 4]) -> V<N> {
    dt6.madd(k4, dt6.madd(V::splat(2.0).madd(k2 + k3, k1), x))
}

/// The suspension force of [`advance_impl`]: the paper's linear spring and damper, or with
/// `PARTS` the corner's measured ones (its only elements), as the corner kernel has them.
#[inline(always)]
fn law<const N: usize, const PARTS: bool>(
    m: &LaneParams<N>,
    e: Option<&CornerModel<N>>,
    w: V<N>,
    vw: V<N>,
) -> V<N> {
    match e {
        Some(e) if PARTS => e.spring_damper::<true>(m, w, vw),
        _ => m.spring(w, vw),
    }
}

/// The paper's RK4 step. With `FORCES` it also writes the suspension and the tire force into
/// `out2` (`[damage]` on a corner without elements): the corner kernel's arithmetic there
/// without its elements (no stop force, no tire cap, a linear damper), at the cost of the
/// two forces only. With `PARTS` (and `FORCES`) the spring and the damper are the corner's
/// measured parts, its only elements: the corner kernel's arithmetic without what it does
/// for stops and lift-off, which the corner does not have.
#[inline(always)]
pub(super) fn advance_impl<const N: usize, const FORCES: bool, const PARTS: bool>(
    p: &Params,
    s: &mut State,
    road: &[RoadStep],
    dt: f64,
    out: &mut [Signals],
    out2: &mut [CornerSignals],
    lo: usize,
) {
    let sp = V::<N>::splat;
    let (h, dt_, dt6) = (sp(0.5 * dt), sp(dt), sp(dt / 6.0));
    let (kt_mu, ctire_mu) = (p.kt * p.inv_mu, p.ctire * p.inv_mu);
    let m = LaneParams::<N>::of(p, lo);
    let itire = V::of(&p.inv_static_tire, lo);
    let w_n = match (FORCES, p.corner.as_ref()) {
        (true, Some(cp)) => V::of(&cp.w, lo),
        _ => sp(0.0),
    };
    let (kt, ctire) = (sp(p.kt), sp(p.ctire));
    let (mut w, mut vw, mut zu, mut vu) = (
        V::of(&s.w, lo),
        V::of(&s.vw, lo),
        V::of(&s.zu, lo),
        V::of(&s.vu, lo),
    );
    // The suspension force at the step start: the end of the previous step's.
    let e = PARTS.then(|| CornerModel::of(p.corner.as_ref().expect("measured parts"), lo));
    let e = e.as_ref();
    let mut fs = law::<N, PARTS>(&m, e, w, vw);
    // Without FORCES `out2` may be empty: the zip then runs over `out` alone.
    let mut o2s = out2.iter_mut();
    let mut spare = [0.0; CORNER_SIGNALS * LANES];
    for (r, o) in road.iter().zip(out.iter_mut()) {
        let o2 = if FORCES {
            o2s.next().expect("a force row per step")
        } else {
            &mut spare
        };
        let rm = [0, 1, 2, 3].map(|j| kt_mu * r.z[j] + ctire_mu * r.zd[j]);
        let (dvw1, au1) = m.accel(fs, zu, vu, rm[0]);
        let (w2, vw2, zu2, vu2) = (
            h.madd(vw, w),
            h.madd(dvw1, vw),
            h.madd(vu, zu),
            h.madd(au1, vu),
        );
        let (dvw2, au2) = m.accel(law::<N, PARTS>(&m, e, w2, vw2), zu2, vu2, rm[1]);
        let (w3, vw3, zu3, vu3) = (
            h.madd(vw2, w),
            h.madd(dvw2, vw),
            h.madd(vu2, zu),
            h.madd(au2, vu),
        );
        let (dvw3, au3) = m.accel(law::<N, PARTS>(&m, e, w3, vw3), zu3, vu3, rm[2]);
        let (w4, vw4, zu4, vu4) = (
            dt_.madd(vw3, w),
            dt_.madd(dvw3, vw),
            dt_.madd(vu3, zu),
            dt_.madd(au3, vu),
        );
        let (dvw4, au4) = m.accel(law::<N, PARTS>(&m, e, w4, vw4), zu4, vu4, rm[3]);
        (w, vw, zu, vu) = (
            rk4_sum(dt6, w, [vw, vw2, vw3, vw4]),
            rk4_sum(dt6, vw, [dvw1, dvw2, dvw3, dvw4]),
            rk4_sum(dt6, zu, [vu, vu2, vu3, vu4]),
            rk4_sum(dt6, vu, [au1, au2, au3, au4]),
        );

        // Outputs at the end of the step.
        fs = law::<N, PARTS>(&m, e, w, vw);
        let acc = fs * m.neg_inv_ms;
        let tire = (zu - sp(r.z_end)) * itire;

        for (j, sig) in [w, zu, acc, tire].into_iter().enumerate() {
            sig.store(o, j * LANES + lo);
        }
        if FORCES {
            // As the corner kernel's: the tire from zr at the step's end and zr' of the last
            // stage (never capped: no lift-off here).
            let ft = kt.madd(zu - sp(r.z_end), ctire * (vu - sp(r.zd[3])));
            (w_n - ft).store(o2, SIG_TIRE_FORCE * LANES + lo);
            fs.store(o2, SIG_SUSPENSION_FORCE * LANES + lo);
        }
    }
    w.put(&mut s.w, lo);
    vw.put(&mut s.vw, lo);
    zu.put(&mut s.zu, lo);
    vu.put(&mut s.vu, lo);
}

/// The corner's elements as registers (docs/model.md §8.6).
pub(super) struct CornerModel<'a, const N: usize> {
    pub(super) off_b: V<N>,
    pub(super) off_r: V<N>,
    pub(super) neg_knee_c: V<N>,
    pub(super) knee_t: V<N>,
    pub(super) slope: V<N>,
    pub(super) cap_mu: V<N>,
    pub(super) bump: &'a Ramps,
    pub(super) rebound: &'a Ramps,
    pub(super) damper: Option<&'a DamperRamps>,
    pub(super) spring: Option<&'a SpringRamps>,
    pub(super) lo: usize,
}

impl CornerParams {
    /// A measured spring or damper is among the elements.
    pub(super) fn has_parts(&self) -> bool {
        self.damper.is_some() || self.spring.is_some()
    }
}

impl<'a, const N: usize> CornerModel<'a, N> {
    /// Lanes `lo..lo + N` of the corner's parameters.
    #[inline(always)]
    pub(super) fn of(cp: &'a CornerParams, lo: usize) -> Self {
        let sp = V::<N>::splat;
        CornerModel {
            off_b: V::of(&cp.off_b, lo),
            off_r: V::of(&cp.off_r, lo),
            neg_knee_c: sp(-cp.knee_c),
            knee_t: sp(cp.knee_t),
            slope: sp(cp.slope),
            cap_mu: V::of(&cp.cap_mu, lo),
            bump: &cp.bump,
            rebound: &cp.rebound,
            damper: cp.damper.as_deref(),
            spring: cp.spring.as_deref(),
            lo,
        }
    }
}

/// A measured damper's force (see [`DamperRamps`]) with the lanes' coefficient `c` of the
/// direction of `vw`. The ramps of a side are in order outwards from 0: where no lane has
/// reached one, none has reached the next.
#[inline(always)]
fn table_damper<const N: usize>(d: &DamperRamps, c: V<N>, vw: V<N>, lo: usize) -> V<N> {
    let z = V::<N>::splat(0.0);
    let s = vw.positive_then(V::of(&d.slope_t, lo), V::of(&d.slope_c, lo));
    let mut g = z;
    for &(p, b) in &d.up[..d.n_up] {
        let x = vw - V::splat(p);
        if !x.any_positive() {
            break;
        }
        g = x.max(z).madd(V::splat(b), g);
    }
    for &(p, b) in &d.down[..d.n_down] {
        let x = V::splat(p) - vw;
        if !x.any_positive() {
            break;
        }
        g = x.max(z).madd(V::splat(b), g);
    }
    c.madd(g, s * vw)
}

/// A measured spring's force beyond static but for its tangent rate (see [`SpringRamps`]):
/// 0 while the spring stays on the segment it rests on. Each lane's distances ascend, so
/// where no lane reaches one breakpoint, none reaches the next.
#[inline(always)]
fn table_spring<const N: usize>(s: &SpringRamps, w: V<N>, lo: usize) -> V<N> {
    let z = V::<N>::splat(0.0);
    let mut acc = z;
    for j in 0..s.n_down {
        let x = w - V::of(&s.r[j], lo);
        if !x.any_positive() {
            break;
        }
        acc = x.max(z).madd(V::of(&s.b[j], lo), acc);
    }
    for i in 0..s.n_up {
        let x = -w - V::of(&s.q[i], lo);
        if !x.any_positive() {
            break;
        }
        acc = x.max(z).madd(V::of(&s.e[i], lo), acc);
    }
    acc
}

/// `Σ b_i·max(0, x − p_i)`: a stop's force at penetration `x` (0 for `x ≤ 0`).
#[inline(always)]
pub(super) fn stop_force<const N: usize>(x: V<N>, r: &Ramps) -> V<N> {
    let z = V::<N>::splat(0.0);
    let mut f = z;
    // Most of the time no lane touches the stop: one test of the batch instead of the table.
    if !x.any_positive() {
        return f;
    }
    for &(p, b) in &r.r[..r.n] {
        f = (x - V::splat(p)).max(z).madd(V::splat(b), f);
    }
    f
}

impl<const N: usize> CornerModel<'_, N> {
    /// Suspension force (spring, blow-off damper, rebound stop minus bump stop; positive in
    /// extension), with the bump-stop and rebound-stop forces.
    #[inline(always)]
    pub(super) fn suspension<const TABLES: bool>(
        &self,
        m: &LaneParams<N>,
        w: V<N>,
        vw: V<N>,
    ) -> (V<N>, V<N>, V<N>) {
        let fb = stop_force(self.off_b - w, self.bump);
        let fr = stop_force(w - self.off_r, self.rebound);
        (self.spring_damper::<TABLES>(m, w, vw) + (fr - fb), fb, fr)
    }

    /// The spring's and the damper's force (positive in extension): linear, blow-off, or
    /// with `TABLES` measured (docs/model.md §8.4, §8.10). Without, the measured parts' code is
    /// not compiled in: the corner kernel keeps its registers for the stops.
    #[inline(always)]
    pub(super) fn spring_damper<const TABLES: bool>(
        &self,
        m: &LaneParams<N>,
        w: V<N>,
        vw: V<N>,
    ) -> V<N> {
        let c = vw.positive_then(m.ct, m.cc);
        if !TABLES || (self.damper.is_none() && self.spring.is_none()) {
            return c.madd(self.blow_off(vw), m.ks * w);
        }
        let fd = match self.damper {
            Some(d) => table_damper(d, c, vw, self.lo),
            None => c * self.blow_off(vw),
        };
        let fk = match self.spring {
            Some(s) => m.ks.madd(w, table_spring(s, w, self.lo)),
            None => m.ks * w,
        };
        fd + fk
    }
    /// The blow-off damper's velocity term: `vw` up to the knees, `slope` times the rest beyond.
    /// A method, not a closure: a closure was not inlined on AVX-512, and outside the
    /// caller's target features its multiply-add became a call to the C library's `fma`
    /// (the same bits, over four times the corner kernel's time).
    #[inline(always)]
    fn blow_off(&self, vw: V<N>) -> V<N> {
        let vc = vw.max(self.neg_knee_c).min(self.knee_t);
        self.slope.madd(vw - vc, vc)
    }
    /// [`LaneParams::accel`] with the tire force capped at `W` (lift-off; the cap is +inf without).
    #[inline(always)]
    fn accel(&self, m: &LaneParams<N>, fs: V<N>, zu: V<N>, vu: V<N>, road_mu: f64) -> (V<N>, V<N>) {
        let ft_mu = m
            .ctire_mu
            .madd(vu, m.kt_mu.madd(zu, V::splat(-road_mu)))
            .min(self.cap_mu);
        (fs.madd(m.kw, ft_mu), fs.madd(m.inv_mu, -ft_mu))
    }
}

/// The RK4 step of [`advance_impl`] with the corner's elements (docs/model.md §8.6), the same
/// stages in the same coordinates; it also writes the stop and tire forces.
#[inline(always)]
pub(super) fn advance_corner_impl<const N: usize, const TABLES: bool>(
    p: &Params,
    s: &mut State,
    road: &[RoadStep],
    dt: f64,
    out: &mut [Signals],
    out2: &mut [CornerSignals],
    lo: usize,
) {
    let cp = p
        .corner
        .as_ref()
        .expect("the corner kernel runs on a corner");
    let sp = V::<N>::splat;
    let (h, dt_, dt6) = (sp(0.5 * dt), sp(dt), sp(dt / 6.0));
    let (kt_mu, ctire_mu) = (p.kt * p.inv_mu, p.ctire * p.inv_mu);
    let m = LaneParams::<N>::of(p, lo);
    let e = CornerModel::of(cp, lo);
    let (itire, w_n, inv_w, cap_n) = (
        V::of(&p.inv_static_tire, lo),
        V::of(&cp.w, lo),
        V::of(&cp.inv_w, lo),
        V::of(&cp.cap_mu, lo) * sp(1.0 / p.inv_mu),
    );
    let (kt, ctire) = (sp(p.kt), sp(p.ctire));
    let (mut w, mut vw, mut zu, mut vu) = (
        V::of(&s.w, lo),
        V::of(&s.vw, lo),
        V::of(&s.zu, lo),
        V::of(&s.vu, lo),
    );
    let mut fs = e.suspension::<TABLES>(&m, w, vw).0;
    for ((r, o), o2) in road.iter().zip(out.iter_mut()).zip(out2.iter_mut()) {
        let rm = [0, 1, 2, 3].map(|j| kt_mu * r.z[j] + ctire_mu * r.zd[j]);
        let (dvw1, au1) = e.accel(&m, fs, zu, vu, rm[0]);
        let (w2, vw2, zu2, vu2) = (
            h.madd(vw, w),
            h.madd(dvw1, vw),
            h.madd(vu, zu),
            h.madd(au1, vu),
        );
        let (dvw2, au2) = e.accel(&m, e.suspension::<TABLES>(&m, w2, vw2).0, zu2, vu2, rm[1]);
        let (w3, vw3, zu3, vu3) = (
            h.madd(vw2, w),
            h.madd(dvw2, vw),
            h.madd(vu2, zu),
            h.madd(au2, vu),
        );
        let (dvw3, au3) = e.accel(&m, e.suspension::<TABLES>(&m, w3, vw3).0, zu3, vu3, rm[2]);
        let (w4, vw4, zu4, vu4) = (
            dt_.madd(vw3, w),
            dt_.madd(dvw3, vw),
            dt_.madd(vu3, zu),
            dt_.madd(au3, vu),
        );
        let (dvw4, au4) = e.accel(&m, e.suspension::<TABLES>(&m, w4, vw4).0, zu4, vu4, rm[3]);
        (w, vw, zu, vu) = (
            rk4_sum(dt6, w, [vw, vw2, vw3, vw4]),
            rk4_sum(dt6, vw, [dvw1, dvw2, dvw3, dvw4]),
            rk4_sum(dt6, zu, [vu, vu2, vu3, vu4]),
            rk4_sum(dt6, vu, [au1, au2, au3, au4]),
        );

        // Outputs at the end of the step; the tire from zr at the step's end and zr' of the
        // last stage.
        let (f, fb, fr) = e.suspension::<TABLES>(&m, w, vw);
        fs = f;
        let acc = fs * m.neg_inv_ms;
        let ft = kt
            .madd(zu - sp(r.z_end), ctire * (vu - sp(r.zd[3])))
            .min(cap_n);
        let tire_force = w_n - ft;
        let tire = if cp.lift_off {
            (ft * inv_w).min(sp(1.0))
        } else {
            (zu - sp(r.z_end)) * itire
        };
        for (j, sig) in [w, zu, acc, tire].into_iter().enumerate() {
            sig.store(o, j * LANES + lo);
        }
        for (j, sig) in [fb, fr, tire_force, fs].into_iter().enumerate() {
            sig.store(o2, j * LANES + lo);
        }
    }
    w.put(&mut s.w, lo);
    vw.put(&mut s.vw, lo);
    zu.put(&mut s.zu, lo);
    vu.put(&mut s.vu, lo);
}
