//! The two-axle vehicle's RK4 step (docs/model.md §10.2), every lane of a slice at a time: the
//! body's heave and pitch, both axles' wheels with the corner's elements, and the seat.

use super::super::kernel::{
    CornerModel, CornerParams, CornerSignals, LaneParams, Params, SIG_BUMP, SIG_REBOUND,
    SIG_SUSPENSION_FORCE, SIG_TIRE_FORCE, Signals,
};
use super::super::lanes::V;
use super::super::{L, LANES};
use crate::road::RoadStep;

/// The state's coordinates, positions then velocities: `z, θ, zu_f, zu_r, z_s`.
pub(super) const STATES: usize = 10;
const Z: usize = 0;
const TH: usize = 1;
const ZU: [usize; 2] = [2, 3];
const ZS: usize = 4;
const VEL: usize = 5;

/// The vehicle's further signals per step and lane: pitch acceleration, seat acceleration,
/// the floor's acceleration at the seat's mount, seat travel (seat − floor).
pub(super) const SIG_PITCH: usize = 0;
pub(super) const SIG_SEAT: usize = 1;
pub(super) const SIG_FLOOR: usize = 2;
pub(super) const SIG_SEAT_TRAVEL: usize = 3;

/// Per-lane parameters of the body and the seat, and each axle's corner parameters.
pub(super) struct VehicleParams {
    /// Each axle's corner (front, rear), as the quarter car's kernel takes it: its spring,
    /// damper, tire and wheel; its static tire load and elements in `corner`.
    pub(super) axles: [Params; 2],
    /// Each axle's elements, neutral where it has none.
    pub(super) corners: [CornerParams; 2],
    /// `1/m_b`, `1/I_b` of the body alone.
    pub(super) inv_mb: L,
    pub(super) inv_ib: L,
    /// Each axle's lever `x_b − x_axle` (a body point at `x` moves by `z + (x_b − x)·θ`), m.
    pub(super) arm: [L; 2],
    /// The seat's lever `x_b − x_s`, stiffness, damping and `1/m_s` (zeros without a seat).
    pub(super) seat_arm: L,
    pub(super) seat_k: f64,
    pub(super) seat_c: f64,
    pub(super) inv_m_seat: f64,
}

/// One axle's slice of parameters as registers.
struct Axle<'a, const N: usize> {
    m: LaneParams<N>,
    e: CornerModel<'a, N>,
    arm: V<N>,
    itire: V<N>,
    w_n: V<N>,
    inv_w: V<N>,
    cap_n: V<N>,
    kt: V<N>,
    ctire: V<N>,
    /// `kt/mu`, `ct/mu` as the quarter car's kernel forms the road's term.
    kt_mu: f64,
    ctire_mu: f64,
    lift_off: bool,
}

impl<'a, const N: usize> Axle<'a, N> {
    #[inline(always)]
    fn of(p: &Params, cp: &'a CornerParams, arm: &L, lo: usize) -> Self {
        let sp = V::<N>::splat;
        Axle {
            m: LaneParams::of(p, lo),
            e: CornerModel::of(cp, lo),
            arm: V::of(arm, lo),
            itire: V::of(&p.inv_static_tire, lo),
            w_n: V::of(&cp.w, lo),
            inv_w: V::of(&cp.inv_w, lo),
            cap_n: V::of(&cp.cap_mu, lo) * sp(1.0 / p.inv_mu),
            kt: sp(p.kt),
            ctire: sp(p.ctire),
            kt_mu: p.kt * p.inv_mu,
            ctire_mu: p.ctire * p.inv_mu,
            lift_off: cp.lift_off,
        }
    }
}

/// The slice's model: both axles, the body and the seat.
struct Model<'a, const N: usize, const SEAT: bool, const E: bool> {
    axles: [Axle<'a, N>; 2],
    inv_mb: V<N>,
    inv_ib: V<N>,
    seat_arm: V<N>,
    seat_k: V<N>,
    seat_c: V<N>,
    inv_m_seat: V<N>,
}

/// The forces a state puts on the masses: each axle's suspension (positive in extension, one
/// corner) with its stop forces, and the seat's spring and damper (positive in extension).
struct Forces<const N: usize> {
    fs: [V<N>; 2],
    fb: [V<N>; 2],
    fr: [V<N>; 2],
    seat: V<N>,
}

impl<const N: usize, const SEAT: bool, const E: bool> Model<'_, N, SEAT, E> {
    /// One axle's suspension force with its stop forces (`zu`: its wheel's coordinate). A
    /// function called once per axle, not a loop over the axles: a loop indexes the state by
    /// a variable, which keeps the state in memory instead of the registers.
    #[inline(always)]
    fn axle_forces(a: &Axle<N>, x: &[V<N>; STATES], zu: usize) -> (V<N>, V<N>, V<N>) {
        let w = a.arm.madd(x[TH], x[Z]) - x[zu];
        let vw = a.arm.madd(x[VEL + TH], x[VEL + Z]) - x[VEL + zu];
        if E {
            a.e.suspension::<true>(&a.m, w, vw)
        } else {
            // The paper's spring and damper: what the corner model gives with neutral
            // elements, without evaluating them.
            let z = V::<N>::splat(0.0);
            (vw.positive_then(a.m.ct, a.m.cc).madd(vw, a.m.ks * w), z, z)
        }
    }

    #[inline(always)]
    fn forces(&self, x: &[V<N>; STATES]) -> Forces<N> {
        let (fs0, fb0, fr0) = Self::axle_forces(&self.axles[0], x, ZU[0]);
        let (fs1, fb1, fr1) = Self::axle_forces(&self.axles[1], x, ZU[1]);
        let seat = if SEAT {
            let travel = x[ZS] - self.seat_arm.madd(x[TH], x[Z]);
            let rate = x[VEL + ZS] - self.seat_arm.madd(x[VEL + TH], x[VEL + Z]);
            self.seat_c.madd(rate, self.seat_k * travel)
        } else {
            V::splat(0.0)
        };
        Forces {
            fs: [fs0, fs1],
            fb: [fb0, fb1],
            fr: [fr0, fr1],
            seat,
        }
    }

    /// The body's and the seat's accelerations `(z'', θ'', z_s'')` from the forces.
    #[inline(always)]
    fn body(&self, f: &Forces<N>) -> (V<N>, V<N>, V<N>) {
        let two = V::<N>::splat(2.0);
        let mut fz = -(two * (f.fs[0] + f.fs[1]));
        let mut mth = -(two * self.axles[1].arm.madd(f.fs[1], self.axles[0].arm * f.fs[0]));
        let mut seat = V::splat(0.0);
        if SEAT {
            fz = fz + f.seat;
            mth = self.seat_arm.madd(f.seat, mth);
            seat = -(f.seat * self.inv_m_seat);
        }
        (fz * self.inv_mb, mth * self.inv_ib, seat)
    }

    /// The accelerations `(z'', θ'', zu_f'', zu_r'', z_s'')` of a state on the road stage `j`
    /// of both wheels' roads: the second half of the state's rate (the first is its velocities).
    #[inline(always)]
    fn rate(&self, x: &[V<N>; STATES], front: &RoadStep, rear: &RoadStep, j: usize) -> Half<N> {
        let f = self.forces(x);
        let body = self.body(&f);
        self.rate_of(x, &f, body, front, rear, j)
    }

    /// [`Model::rate`] from the state's forces and body accelerations, already computed.
    #[inline(always)]
    fn rate_of(
        &self,
        x: &[V<N>; STATES],
        f: &Forces<N>,
        (az, ath, aseat): (V<N>, V<N>, V<N>),
        front: &RoadStep,
        rear: &RoadStep,
        j: usize,
    ) -> Half<N> {
        let mut d = [V::<N>::splat(0.0); VEL];
        d[Z] = az;
        d[TH] = ath;
        d[ZS] = aseat;
        d[ZU[0]] = Self::wheel(&self.axles[0], x, f.fs[0], front, j, ZU[0]);
        d[ZU[1]] = Self::wheel(&self.axles[1], x, f.fs[1], rear, j, ZU[1]);
        d
    }

    /// One wheel's acceleration from its suspension force `fs` and its road's stage `j`.
    #[inline(always)]
    fn wheel(a: &Axle<N>, x: &[V<N>; STATES], fs: V<N>, r: &RoadStep, j: usize, zu: usize) -> V<N> {
        let road_mu = a.kt_mu * r.z[j] + a.ctire_mu * r.zd[j];
        let mut ft_mu =
            a.m.ctire_mu
                .madd(x[VEL + zu], a.m.kt_mu.madd(x[zu], V::splat(-road_mu)));
        if E {
            ft_mu = ft_mu.min(a.e.cap_mu);
        }
        fs.madd(a.m.inv_mu, -ft_mu)
    }
}

/// Half a state: the positions' or the velocities' coordinates.
type Half<const N: usize> = [V<N>; VEL];

/// One RK4 stage's bookkeeping with the rate `(v, a)` of the stage state `xs` (its
/// velocities `v`, accelerations `a`): adds `w·rate` to `acc` and returns the next stage's
/// state `x + h·rate`. Elementwise, so nothing is copied that is not computed.
#[inline(always)]
fn stage<const N: usize>(
    x: &[V<N>; STATES],
    xs: &[V<N>; STATES],
    a: &Half<N>,
    w: V<N>,
    acc: &mut [V<N>; STATES],
    h: V<N>,
) -> [V<N>; STATES] {
    let mut next = [V::<N>::splat(0.0); STATES];
    for i in 0..VEL {
        acc[i] = w.madd(xs[VEL + i], acc[i]);
        acc[VEL + i] = w.madd(a[i], acc[VEL + i]);
        next[i] = h.madd(xs[VEL + i], x[i]);
        next[VEL + i] = h.madd(a[i], x[VEL + i]);
    }
    next
}

/// Where one slice's step writes its signals.
pub(super) struct Out<'a> {
    pub(super) axles: [&'a mut [Signals]; 2],
    pub(super) corners: [&'a mut [CornerSignals]; 2],
    pub(super) vehicle: &'a mut [Signals],
}

/// Axle `i`'s signals at the end of step `k` (called once per axle, as [`Model::axle_forces`]);
/// with `FORCES` its corner's too: the stop forces, the tire's and the suspension's.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn axle_outputs<const N: usize, const FORCES: bool>(
    a: &Axle<N>,
    x: &[V<N>; STATES],
    f: &Forces<N>,
    az: V<N>,
    ath: V<N>,
    r: &RoadStep,
    out: &mut Out,
    i: usize,
    k: usize,
    lo: usize,
) {
    let sp = V::<N>::splat;
    let zu = x[ZU[i]];
    let acc = a.arm.madd(ath, az);
    let w = a.arm.madd(x[TH], x[Z]) - zu;
    let ft =
        a.kt.madd(zu - sp(r.z_end), a.ctire * (x[VEL + ZU[i]] - sp(r.zd[3])))
            .min(a.cap_n);
    let tire = if a.lift_off {
        (ft * a.inv_w).min(sp(1.0))
    } else {
        (zu - sp(r.z_end)) * a.itire
    };
    for (j, sig) in [w, zu, acc, tire].into_iter().enumerate() {
        sig.store(&mut out.axles[i][k], j * LANES + lo);
    }
    if FORCES {
        for (j, sig) in [
            (SIG_BUMP, f.fb[i]),
            (SIG_REBOUND, f.fr[i]),
            (SIG_TIRE_FORCE, a.w_n - ft),
            (SIG_SUSPENSION_FORCE, f.fs[i]),
        ] {
            sig.store(&mut out.corners[i][k], j * LANES + lo);
        }
    }
}

/// Steps lanes `lo..lo + N` through the block: RK4 on the vehicle's ten states. `E`: the
/// axles' elements are evaluated (else the paper's spring and damper, the same bits where an
/// axle has none); `FORCES` (always with `E`): each corner's forces are written, for
/// `[damage]` and the corner's statistics.
#[inline(always)]
pub(super) fn advance_vehicle_impl<
    const N: usize,
    const SEAT: bool,
    const E: bool,
    const FORCES: bool,
>(
    p: &VehicleParams,
    state: &mut [L; STATES],
    front: &[RoadStep],
    rear: &[RoadStep],
    dt: f64,
    out: &mut Out,
    lo: usize,
) {
    let sp = V::<N>::splat;
    let (h, dt_, dt6, dt3) = (sp(0.5 * dt), sp(dt), sp(dt / 6.0), sp(dt / 3.0));
    let model = Model::<N, SEAT, E> {
        axles: [
            Axle::of(&p.axles[0], &p.corners[0], &p.arm[0], lo),
            Axle::of(&p.axles[1], &p.corners[1], &p.arm[1], lo),
        ],
        inv_mb: V::of(&p.inv_mb, lo),
        inv_ib: V::of(&p.inv_ib, lo),
        seat_arm: V::of(&p.seat_arm, lo),
        seat_k: sp(p.seat_k),
        seat_c: sp(p.seat_c),
        inv_m_seat: sp(p.inv_m_seat),
    };
    // Loops, not closures: a closure is compiled without the caller's target features, and
    // its multiply-adds would become library calls.
    let mut x = [V::<N>::splat(0.0); STATES];
    for (v, s) in x.iter_mut().zip(state.iter()) {
        *v = V::of(s, lo);
    }
    // The forces and body accelerations of the state at the step's start: the first stage's,
    // and at the end of a step its outputs' and the next step's first stage's.
    let mut f = model.forces(&x);
    let mut body = model.body(&f);
    for (k, (rf, rr)) in front.iter().zip(rear).enumerate() {
        // The weighted sum of the stages' rates is accumulated as they come, so that no more
        // than one stage's rates are live at a time (ten states do not fit the registers
        // four times over): `x + dt/6·k1 + dt/3·k2 + dt/3·k3 + dt/6·k4`.
        let mut acc = x;
        let a = model.rate_of(&x, &f, body, rf, rr, 0);
        let xs = stage(&x, &x, &a, dt6, &mut acc, h);
        let a = model.rate(&xs, rf, rr, 1);
        let xs = stage(&x, &xs, &a, dt3, &mut acc, h);
        let a = model.rate(&xs, rf, rr, 2);
        let xs = stage(&x, &xs, &a, dt3, &mut acc, dt_);
        let a = model.rate(&xs, rf, rr, 3);
        for i in 0..VEL {
            acc[i] = dt6.madd(xs[VEL + i], acc[i]);
            acc[VEL + i] = dt6.madd(a[i], acc[VEL + i]);
        }
        x = acc;

        // Outputs at the end of the step (as the corner kernel's).
        f = model.forces(&x);
        body = model.body(&f);
        let (az, ath, aseat) = body;
        axle_outputs::<N, FORCES>(&model.axles[0], &x, &f, az, ath, rf, out, 0, k, lo);
        axle_outputs::<N, FORCES>(&model.axles[1], &x, &f, az, ath, rr, out, 1, k, lo);
        let floor = model.seat_arm.madd(ath, az);
        let travel = x[ZS] - model.seat_arm.madd(x[TH], x[Z]);
        for (j, sig) in [ath, aseat, floor, travel].into_iter().enumerate() {
            sig.store(&mut out.vehicle[k], j * LANES + lo);
        }
    }
    for (i, v) in x.iter().enumerate() {
        v.put(&mut state[i], lo);
    }
}
