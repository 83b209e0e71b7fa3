//! The two-axle vehicle's RK4 step (docs/model.md §10.2), every lane of a slice at a time: the
//! pitching body on both axles' suspensions and wheels with the corner's elements, and the
//! seat, in the axles' travels, the wheels and the seat's travel.

use super::super::kernel::{
    CornerModel, CornerParams, CornerSignals, LaneParams, Params, SIG_BUMP, SIG_REBOUND,
    SIG_SUSPENSION_FORCE, SIG_TIRE_FORCE, Signals,
};
use super::super::lanes::V;
use super::super::{L, LANES};
use crate::road::RoadStep;

/// The state's coordinates, positions then velocities: each axle's suspension travel
/// `w = z_body − z_u` (the body point above the axle less its wheel, as the quarter car's
/// state has it), each wheel's `z_u`, the seat's travel `s = z_s − z_floor`. The body's heave
/// and pitch follow from the travels and the wheels ([`to_coordinates`]); in these
/// coordinates each axle's force reads its own state, and the body's acceleration above an
/// axle is a sum of the forces, with no lever arm to apply on every stage.
pub(super) const STATES: usize = 10;
const W: [usize; 2] = [0, 1];
const ZU: [usize; 2] = [2, 3];
const S: usize = 4;
const VEL: usize = 5;

/// The vehicle's further signals per step and lane: pitch acceleration, seat acceleration,
/// the floor's acceleration at the seat's mount, seat travel (seat − floor).
pub(super) const SIG_PITCH: usize = 0;
pub(super) const SIG_SEAT: usize = 1;
pub(super) const SIG_FLOOR: usize = 2;
pub(super) const SIG_SEAT_TRAVEL: usize = 3;

/// One step of one road as the kernel reads it, per axle (front, rear): each RK4 stage's
/// road term of the wheel's tire force, `−(k_t·z + c_t·ż)/m_u` (the quarter car's), and the
/// end of the step's height and rate, for the outputs. Formed once per road and step
/// ([`road_terms`]) for every batch and lane on that road.
#[derive(Clone, Copy, Default)]
pub(super) struct RoadTerms {
    pub(super) neg_mu: [[f64; 4]; 2],
    pub(super) z_end: [f64; 2],
    pub(super) zd_end: [f64; 2],
}

/// The kernel's terms of the front wheel's road steps `front` and the rear's `rear`, for the
/// tires of `p`'s vehicle (the same in every lane), into `out`.
pub(super) fn road_terms(
    p: &VehicleParams,
    front: &[RoadStep],
    rear: &[RoadStep],
    out: &mut [RoadTerms],
) {
    let tire = [0, 1].map(|i| {
        let a = &p.axles[i];
        (a.kt * a.inv_mu, a.ctire * a.inv_mu)
    });
    for ((f, r), t) in front.iter().zip(rear).zip(out) {
        for (i, step) in [f, r].into_iter().enumerate() {
            let (kt_mu, ctire_mu) = tire[i];
            t.neg_mu[i] = std::array::from_fn(|j| -(kt_mu * step.z[j] + ctire_mu * step.zd[j]));
            t.z_end[i] = step.z_end;
            t.zd_end[i] = step.zd[3];
        }
    }
}

/// A slice's lanes on at most two roads: lanes below `at` (of the slice) on the first, the
/// others on the second.
#[derive(Clone, Copy)]
struct OnRoads<'a> {
    first: &'a RoadTerms,
    second: &'a RoadTerms,
    at: usize,
}

impl OnRoads<'_> {
    /// Each lane's value `f` of its road's terms.
    #[inline(always)]
    fn lanes<const N: usize>(self, f: impl Fn(&RoadTerms) -> f64) -> V<N> {
        V::split_at(self.at, f(self.first), f(self.second))
    }
}

/// Per-lane parameters of the body and the seat, and each axle's corner parameters.
pub(super) struct VehicleParams {
    /// Each axle's corner (front, rear), as the quarter car's kernel takes it: its spring,
    /// damper, tire and wheel; its static tire load and elements in `corner`.
    pub(super) axles: [Params; 2],
    /// Each axle's elements, neutral where it has none.
    pub(super) corners: [CornerParams; 2],
    /// The body's vertical acceleration above axle `i` per unit force of one corner's
    /// suspension on axle `j` (both corners, positive in extension):
    /// `−2·(1/m_b + l_i·l_j/I_b)` with the levers `l = x_b − x` of docs/model.md §10.2;
    /// `own[i]` for `j = i`, `cross` for the other axle (the same either way round).
    pub(super) own: [L; 2],
    pub(super) cross: L,
    /// The body's vertical acceleration above axle `i` per unit seat force (positive in
    /// extension): `1/m_b + l_i·l_s/I_b` (`1/m_b` without a seat).
    pub(super) from_seat: [L; 2],
    /// The floor under the seat from the body above the axles:
    /// `z_floor = floor[0]·z_f + floor[1]·z_r` (`1 − x_s/L`, `x_s/L`; zeros without a seat),
    /// the same in every lane.
    pub(super) floor: [f64; 2],
    /// `1/L`: the pitch acceleration is `(a_f − a_r)/L`.
    pub(super) inv_wheelbase: f64,
    /// Each axle's lever `x_b − x_axle` (a body point at `x` moves by `z + (x_b − x)·θ`), m:
    /// the state's conversion from and to heave and pitch.
    pub(super) arm: [L; 2],
    /// The seat's lever `x_b − x_s` (zeros without a seat), m, for the same conversion.
    pub(super) seat_arm: L,
    /// The seat's stiffness, damping and `−1/m_s` (zeros without a seat).
    pub(super) seat_k: f64,
    pub(super) seat_c: f64,
    pub(super) neg_inv_m_seat: f64,
}

/// Lane `i`'s state in the kernel's coordinates from `[z, θ, z_uf, z_ur, z_s]` and their
/// velocities (docs/model.md §10.2).
pub(super) fn to_coordinates(p: &VehicleParams, i: usize, q: &[f64; STATES]) -> [f64; STATES] {
    let mut x = [0.0; STATES];
    for o in [0, VEL] {
        let (z, th) = (q[o], q[o + 1]);
        for a in 0..2 {
            x[o + W[a]] = z + p.arm[a][i] * th - q[o + 2 + a];
            x[o + ZU[a]] = q[o + 2 + a];
        }
        x[o + S] = q[o + 4] - (z + p.seat_arm[i] * th);
    }
    x
}

/// [`to_coordinates`] undone: lane `i`'s `[z, θ, z_uf, z_ur, z_s]` and their velocities.
pub(super) fn from_coordinates(p: &VehicleParams, i: usize, x: &[f64; STATES]) -> [f64; STATES] {
    let mut q = [0.0; STATES];
    for o in [0, VEL] {
        let zf = x[o + W[0]] + x[o + ZU[0]];
        let zr = x[o + W[1]] + x[o + ZU[1]];
        let th = (zf - zr) / (p.arm[0][i] - p.arm[1][i]);
        let z = zf - p.arm[0][i] * th;
        q[o] = z;
        q[o + 1] = th;
        q[o + 2] = x[o + ZU[0]];
        q[o + 3] = x[o + ZU[1]];
        q[o + 4] = x[o + S] + z + p.seat_arm[i] * th;
    }
    q
}

/// One axle's slice of parameters as registers.
struct Axle<'a, const N: usize> {
    m: LaneParams<N>,
    e: CornerModel<'a, N>,
    /// [`VehicleParams::own`] and [`VehicleParams::from_seat`] of this axle (the other
    /// axle's force's is the model's `cross`).
    body: [V<N>; 2],
    itire: V<N>,
    w_n: V<N>,
    inv_w: V<N>,
    cap_n: V<N>,
    kt: V<N>,
    ctire: V<N>,
    lift_off: bool,
}

impl<'a, const N: usize> Axle<'a, N> {
    #[inline(always)]
    fn of(p: &Params, cp: &'a CornerParams, body: [&L; 2], lo: usize) -> Self {
        let sp = V::<N>::splat;
        Axle {
            m: LaneParams::of(p, lo),
            e: CornerModel::of(cp, lo),
            body: [V::of(body[0], lo), V::of(body[1], lo)],
            itire: V::of(&p.inv_static_tire, lo),
            w_n: V::of(&cp.w, lo),
            inv_w: V::of(&cp.inv_w, lo),
            cap_n: V::of(&cp.cap_mu, lo) * sp(1.0 / p.inv_mu),
            kt: sp(p.kt),
            ctire: sp(p.ctire),
            lift_off: cp.lift_off,
        }
    }
}

/// The slice's model: both axles, the body and the seat.
struct Model<'a, const N: usize, const SEAT: bool, const E: bool> {
    axles: [Axle<'a, N>; 2],
    /// The body's acceleration above one axle per unit force on the other.
    cross: V<N>,
    floor: [V<N>; 2],
    seat_k: V<N>,
    seat_c: V<N>,
    neg_inv_m_seat: V<N>,
}

/// What a state puts on the masses, whatever the road: each axle's suspension force (one
/// corner, positive in extension) with its stop forces, the body's acceleration above each
/// axle, and the seat's and the floor's accelerations (zeros without a seat).
struct Body<const N: usize> {
    fs: [V<N>; 2],
    fb: [V<N>; 2],
    fr: [V<N>; 2],
    a: [V<N>; 2],
    seat: V<N>,
    floor: V<N>,
}

/// The position coordinates RK4 steps: the seat's travel only with a seat (the last one).
const fn moving(seat: bool) -> usize {
    if seat { VEL } else { VEL - 1 }
}

impl<const N: usize, const SEAT: bool, const E: bool> Model<'_, N, SEAT, E> {
    /// One axle's suspension force with its stop forces (`i`: the axle). A function called
    /// once per axle, not a loop over the axles: a loop indexes the state by a variable,
    /// which keeps the state in memory instead of the registers.
    #[inline(always)]
    fn axle_forces(a: &Axle<N>, x: &[V<N>; STATES], i: usize) -> (V<N>, V<N>, V<N>) {
        let (w, vw) = (x[W[i]], x[VEL + W[i]]);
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
    fn body(&self, x: &[V<N>; STATES]) -> Body<N> {
        let (fs0, fb0, fr0) = Self::axle_forces(&self.axles[0], x, 0);
        let (fs1, fb1, fr1) = Self::axle_forces(&self.axles[1], x, 1);
        let [f, r] = &self.axles;
        let z = V::<N>::splat(0.0);
        let (a0, a1, seat, floor) = if SEAT {
            // The seat's force (positive in extension) does not wait for the dampers' blend.
            let fseat = self.seat_c.madd(x[VEL + S], self.seat_k * x[S]);
            let a0 = f.body[0].madd(fs0, self.cross.madd(fs1, f.body[1] * fseat));
            let a1 = r.body[0].madd(fs1, self.cross.madd(fs0, r.body[1] * fseat));
            let floor = self.floor[0].madd(a0, self.floor[1] * a1);
            (a0, a1, fseat * self.neg_inv_m_seat, floor)
        } else {
            let a0 = f.body[0].madd(fs0, self.cross * fs1);
            let a1 = r.body[0].madd(fs1, self.cross * fs0);
            (a0, a1, z, z)
        };
        Body {
            fs: [fs0, fs1],
            fb: [fb0, fb1],
            fr: [fr0, fr1],
            a: [a0, a1],
            seat,
            floor,
        }
    }

    /// The accelerations of the positions (travels, wheels, seat travel) of a state whose
    /// [`Body`] is `b`, on the road stage `j` of both wheels' roads: the second half of the
    /// state's rate (the first is its velocities).
    #[inline(always)]
    fn rate_of(&self, x: &[V<N>; STATES], b: &Body<N>, road: OnRoads, j: usize) -> Half<N> {
        let mut d = [V::<N>::splat(0.0); VEL];
        let u0 = Self::wheel(
            &self.axles[0],
            x,
            b.fs[0],
            road.lanes(|t| t.neg_mu[0][j]),
            0,
        );
        let u1 = Self::wheel(
            &self.axles[1],
            x,
            b.fs[1],
            road.lanes(|t| t.neg_mu[1][j]),
            1,
        );
        d[W[0]] = b.a[0] - u0;
        d[W[1]] = b.a[1] - u1;
        d[ZU[0]] = u0;
        d[ZU[1]] = u1;
        if SEAT {
            d[S] = b.seat - b.floor;
        }
        d
    }

    /// [`Model::rate_of`] of a state from scratch.
    #[inline(always)]
    fn rate(&self, x: &[V<N>; STATES], road: OnRoads, j: usize) -> Half<N> {
        let b = self.body(x);
        self.rate_of(x, &b, road, j)
    }

    /// Wheel `i`'s acceleration from its suspension force `fs` and its road's term `neg_mu`
    /// at the stage ([`RoadTerms::neg_mu`]).
    #[inline(always)]
    fn wheel(a: &Axle<N>, x: &[V<N>; STATES], fs: V<N>, neg_mu: V<N>, i: usize) -> V<N> {
        let zu = ZU[i];
        let mut ft_mu =
            a.m.ctire_mu
                .madd(x[VEL + zu], a.m.kt_mu.madd(x[zu], neg_mu));
        if E {
            ft_mu = ft_mu.min(a.e.cap_mu);
        }
        fs.madd(a.m.inv_mu, -ft_mu)
    }
}

/// Half a state: the positions' or the velocities' coordinates.
type Half<const N: usize> = [V<N>; VEL];

/// The next RK4 stage's state from the stage state `xs` and its accelerations `a`:
/// `x + step·(v, a)` with `xs`'s velocities `v`, in place; `a` enters the velocities' weighted
/// sum `acc` with the weight `w` and the positions' sum of accelerations `sum`. Over the first
/// `m` coordinates ([`moving`]).
#[inline(always)]
#[allow(clippy::too_many_arguments, clippy::needless_range_loop)]
fn next_stage<const N: usize>(
    x: &[V<N>; STATES],
    xs: &mut [V<N>; STATES],
    a: &Half<N>,
    step: V<N>,
    w: V<N>,
    acc: &mut Half<N>,
    sum: &mut Half<N>,
    m: usize,
) {
    for i in 0..m {
        let q = step.madd(xs[VEL + i], x[i]);
        xs[VEL + i] = step.madd(a[i], x[VEL + i]);
        xs[i] = q;
        acc[i] = w.madd(a[i], acc[i]);
        sum[i] = sum[i] + a[i];
    }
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
    b: &Body<N>,
    road: OnRoads,
    out: &mut Out,
    i: usize,
    k: usize,
    lo: usize,
) {
    let sp = V::<N>::splat;
    let zu = x[ZU[i]];
    let (z_end, zd_end) = (road.lanes(|t| t.z_end[i]), road.lanes(|t| t.zd_end[i]));
    let ft =
        a.kt.madd(zu - z_end, a.ctire * (x[VEL + ZU[i]] - zd_end))
            .min(a.cap_n);
    let tire = if a.lift_off {
        (ft * a.inv_w).min(sp(1.0))
    } else {
        (zu - z_end) * a.itire
    };
    for (j, sig) in [x[W[i]], zu, b.a[i], tire].into_iter().enumerate() {
        sig.store(&mut out.axles[i][k], j * LANES + lo);
    }
    if FORCES {
        for (j, sig) in [
            (SIG_BUMP, b.fb[i]),
            (SIG_REBOUND, b.fr[i]),
            (SIG_TIRE_FORCE, a.w_n - ft),
            (SIG_SUSPENSION_FORCE, b.fs[i]),
        ] {
            sig.store(&mut out.corners[i][k], j * LANES + lo);
        }
    }
}

/// Steps lanes `lo..lo + N` through the block: RK4 on the vehicle's ten states, the batch's
/// lanes below `split` on the road `roads[0]`, the others on `roads[1]`. `E`: the
/// axles' elements are evaluated (else the paper's spring and damper, the same bits where an
/// axle has none); `FORCES` (always with `E`): each corner's forces are written, for
/// `[damage]` and the corner's statistics.
#[inline(always)]
#[allow(clippy::needless_range_loop)]
pub(super) fn advance_vehicle_impl<
    const N: usize,
    const SEAT: bool,
    const E: bool,
    const FORCES: bool,
>(
    p: &VehicleParams,
    state: &mut [L; STATES],
    roads: [&[RoadTerms]; 2],
    split: usize,
    dt: f64,
    out: &mut Out,
    lo: usize,
) {
    let sp = V::<N>::splat;
    let (h, dt_, dt6, dt3) = (sp(0.5 * dt), sp(dt), sp(dt / 6.0), sp(dt / 3.0));
    let dt2_6 = sp(dt * dt / 6.0);
    let model = Model::<N, SEAT, E> {
        axles: [
            Axle::of(&p.axles[0], &p.corners[0], [&p.own[0], &p.from_seat[0]], lo),
            Axle::of(&p.axles[1], &p.corners[1], [&p.own[1], &p.from_seat[1]], lo),
        ],
        cross: V::of(&p.cross, lo),
        floor: p.floor.map(sp),
        seat_k: sp(p.seat_k),
        seat_c: sp(p.seat_c),
        neg_inv_m_seat: sp(p.neg_inv_m_seat),
    };
    let inv_l = sp(p.inv_wheelbase);
    let m = moving(SEAT);
    // Loops, not closures: a closure is compiled without the caller's target features, and
    // its multiply-adds would become library calls.
    let mut x = [V::<N>::splat(0.0); STATES];
    for (v, s) in x.iter_mut().zip(state.iter()) {
        *v = V::of(s, lo);
    }
    // The forces and accelerations of the state at the step's start: the first stage's, and
    // at the end of a step its outputs' and the next step's first stage's.
    let mut b = model.body(&x);
    let at = split.saturating_sub(lo).min(N);
    for (k, (first, second)) in roads[0].iter().zip(roads[1]).enumerate() {
        let road = OnRoads { first, second, at };
        // RK4 on `(q, v)` with `q' = v`, in the form that needs no weighted sum of the
        // stages' positions (the same method: `v₂ = v + h·k₁`, `v₃ = v + h·k₂`,
        // `v₄ = v + dt·k₃`, so `dt/6·(v + 2v₂ + 2v₃ + v₄) = dt·v + dt²/6·(k₁ + k₂ + k₃)`):
        // `q ← q + dt·v + dt²/6·(k₁ + k₂ + k₃)`, `v ← v + dt/6·(k₁ + 2k₂ + 2k₃ + k₄)`.
        // Only one stage's accelerations are live at a time, with the two sums.
        let mut xs = x;
        let mut sum = [V::<N>::splat(0.0); VEL];
        let mut acc = [V::<N>::splat(0.0); VEL];
        let a = model.rate_of(&x, &b, road, 0);
        for i in 0..m {
            xs[i] = h.madd(x[VEL + i], x[i]);
            xs[VEL + i] = h.madd(a[i], x[VEL + i]);
            acc[i] = dt6.madd(a[i], x[VEL + i]);
            sum[i] = a[i];
        }
        let a = model.rate(&xs, road, 1);
        next_stage(&x, &mut xs, &a, h, dt3, &mut acc, &mut sum, m);
        let a = model.rate(&xs, road, 2);
        next_stage(&x, &mut xs, &a, dt_, dt3, &mut acc, &mut sum, m);
        for i in 0..m {
            // The new position does not wait for the last stage.
            x[i] = dt2_6.madd(sum[i], dt_.madd(x[VEL + i], x[i]));
        }
        let a = model.rate(&xs, road, 3);
        for i in 0..m {
            x[VEL + i] = dt6.madd(a[i], acc[i]);
        }

        // Outputs at the end of the step (as the corner kernel's).
        b = model.body(&x);
        axle_outputs::<N, FORCES>(&model.axles[0], &x, &b, road, out, 0, k, lo);
        axle_outputs::<N, FORCES>(&model.axles[1], &x, &b, road, out, 1, k, lo);
        let pitch = (b.a[0] - b.a[1]) * inv_l;
        for (j, sig) in [pitch, b.seat, b.floor, x[S]].into_iter().enumerate() {
            sig.store(&mut out.vehicle[k], j * LANES + lo);
        }
    }
    for (i, v) in x.iter().enumerate() {
        v.put(&mut state[i], lo);
    }
}
