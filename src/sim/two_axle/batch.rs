//! One batch of two-axle runs stepped in lockstep: the passes over a block (the vehicle's
//! kernel, then each axle's and the seat's Wk filter and statistics), compiled per
//! instruction set as the quarter car's are, and the statistics of each run at the end.

use super::super::batch::{LaneDamage, finish, params};
use super::super::comfort::WkFilter;
use super::super::isa::Isa;
use super::super::kernel::{
    CORNER_SIGNALS, CornerParams, CornerSignals, Ramps, SIG_ACC, SIGNALS, Signals,
};
use super::super::lanes::V;
use super::super::passes::{Acc, accumulate_corner_impl, accumulate_impl, weigh_impl};
use super::super::tape::Feed;
use super::super::{BLOCK, DamageCount, L, LANES, RunSpec};
use super::delay::DelayLine;
use super::kernel::{
    Out, RoadTerms, SIG_PITCH, SIG_SEAT, SIG_SEAT_TRAVEL, STATES, VehicleParams,
    advance_vehicle_impl, road_terms,
};
use super::{SeatStats, VehicleRun, VehicleStats};
use crate::road::RoadStep;
use crate::vehicle::Axle;
use crate::vehicle::two_axle::TwoAxle;

/// The vehicle's own running sums: pitch acceleration, the body's vertical acceleration at
/// the whole sprung mass's centre of gravity, seat travel.
#[derive(Default)]
pub(super) struct VehicleAcc {
    /// The centre of gravity of the whole sprung mass from the front axle, per lane, m.
    cg_x: L,
    heave2: L,
    pitch2: L,
    pitch_peak: L,
    seat2: L,
    travel2: L,
    travel_peak: L,
}

/// A batch's state between blocks.
pub(super) struct Stepper {
    pub(super) p: VehicleParams,
    pub(super) seat: bool,
    /// Whether either axle has elements: the kernel evaluates them, else the paper's forces.
    pub(super) elements: bool,
    /// Whether the kernel writes each corner's forces: either axle has elements, or its
    /// forces are counted (`[damage]`), which needs no element evaluated.
    pub(super) forces: bool,
    pub(super) runs: usize,
    pub(super) x: [L; STATES],
    wk_axle: [[[L; 2]; 4]; 2],
    wk_seat: [[L; 2]; 4],
    acc: [Acc; 2],
    seat_acc: Acc,
    floor_acc: Acc,
    vacc: VehicleAcc,
    wk: WkFilter,
}

/// One road under a batch's lanes: the front wheel's feed and the rear wheel's delay line,
/// and one block of both wheels' road steps with the kernel's terms of them.
pub(super) struct RoadBlock {
    feed: Feed,
    delay: DelayLine,
    pub(super) front: [RoadStep; BLOCK],
    pub(super) rear: [RoadStep; BLOCK],
    terms: [RoadTerms; BLOCK],
}

impl RoadBlock {
    /// The road `feed` under the front wheel, and `delay_s` later under the rear one.
    pub(super) fn new(feed: Feed, delay_s: f64) -> Box<Self> {
        let delay = DelayLine::new(delay_s, feed.dt());
        Box::new(RoadBlock {
            feed,
            delay,
            front: [RoadStep::default(); BLOCK],
            rear: [RoadStep::default(); BLOCK],
            terms: [RoadTerms::default(); BLOCK],
        })
    }

    /// The road's next `n` steps, and their terms for the tires of `p`'s vehicle.
    fn next(&mut self, p: &VehicleParams, n: usize) {
        self.feed.fill(&mut self.front[..n]);
        self.delay.fill(&self.front[..n], &mut self.rear[..n]);
        road_terms(p, &self.front[..n], &self.rear[..n], &mut self.terms[..n]);
    }
}

/// One block's buffers: every signal, on cache lines of their own (each signal's row of
/// lanes starts at a multiple of 64 bytes).
#[repr(align(64))]
pub(super) struct Buffers {
    pub(super) sig: [[Signals; BLOCK]; 2],
    pub(super) sig2: [[CornerSignals; BLOCK]; 2],
    pub(super) sigv: [Signals; BLOCK],
    /// Each axle's Wk-weighted body acceleration, for the floor's (with a seat).
    pub(super) weighted: [[[f64; LANES]; BLOCK]; 2],
}

impl Buffers {
    fn boxed() -> Box<Self> {
        Box::new(Buffers {
            sig: [[[0.0; SIGNALS * LANES]; BLOCK]; 2],
            sig2: [[[0.0; CORNER_SIGNALS * LANES]; BLOCK]; 2],
            sigv: [[0.0; SIGNALS * LANES]; BLOCK],
            weighted: [[[0.0; LANES]; BLOCK]; 2],
        })
    }
}

pub(super) struct VehicleBatch {
    isa: Isa,
    pub(super) st: Stepper,
    pub(super) static_defl: [L; 2],
    /// Whether each axle's corner writes its forces: it has elements, or its forces are
    /// counted (`[damage]`). Its statistics then report the corner's.
    pub(super) corner_forces: [bool; 2],
    /// The batch's own road, where its lanes have one: else they step on the roads
    /// [`next_blocks_on`] is given, the lanes below `split` on road `on[0]`, the others on
    /// `on[1]`.
    road: Option<Box<RoadBlock>>,
    pub(super) on: [usize; 2],
    pub(super) split: usize,
    pub(super) dt: f64,
    steps: u64,
    pub(super) warm: u64,
    pub(super) k: u64,
    /// Made for the first block, and taken while a block steps on them; none in a batch
    /// that only ever steps on another's ([`next_blocks_on`]).
    buf: Option<Box<Buffers>>,
    /// Each axle's load cycles counted (front, rear), with `[damage]`.
    pub(super) damage: [Option<Box<LaneDamage>>; 2],
}

/// Steps every batch of `batches` (without roads of their own, in the same steps and
/// warm-up) through its next block on the roads `roads`, ending at `end` at the latest;
/// `false` at `end`. Each road runs once per block, and each batch's lanes step on their
/// own roads' terms ([`VehicleBatch::on`]), on the first batch's buffers: each lane sees the
/// same road steps as in a batch of its own, the same bits.
pub(super) fn next_blocks_on(
    roads: &mut [Box<RoadBlock>],
    batches: &mut [VehicleBatch],
    end: u64,
) -> bool {
    let Some((start, n)) = batches.first().and_then(|b| b.span(end)) else {
        return false;
    };
    // The terms need only the tires, the same in every batch of the vehicle.
    let p = &batches[0].st.p;
    for r in roads.iter_mut() {
        r.next(p, n);
    }
    let mut buf = batches[0].buf.take().unwrap_or_else(Buffers::boxed);
    for b in batches.iter_mut() {
        debug_assert!(b.road.is_none(), "a batch on roads of its own");
        debug_assert_eq!(b.span(end), Some((start, n)), "batches step together");
        let [i, j] = b.on;
        let on = ([&roads[i].terms[..n], &roads[j].terms[..n]], b.split);
        b.step_on(&mut buf, on, start, n);
    }
    batches[0].buf = Some(buf);
    true
}

fn fresh_acc() -> Acc {
    Acc {
        ws_max: [f64::NEG_INFINITY; LANES],
        ws_min: [f64::INFINITY; LANES],
        tire_force_peak: [f64::NEG_INFINITY; LANES],
        ..Default::default()
    }
}

/// An axle without elements as the corner model takes it: stops never touched, no knee, no
/// cap on the tire; the neutral values give the linear forces bit for bit.
fn neutral(w: L) -> CornerParams {
    let inf = f64::INFINITY;
    CornerParams {
        off_b: [-inf; LANES],
        off_r: [inf; LANES],
        bump: Ramps::default(),
        rebound: Ramps::default(),
        knee_t: inf,
        knee_c: inf,
        slope: 0.0,
        damper: None,
        spring: None,
        cap_mu: [inf; LANES],
        w,
        inv_w: w.map(|x| 1.0 / x),
        lift_off: false,
        bump_on: false,
        rebound_on: false,
        elements: false,
        parts_only: false,
    }
}

impl VehicleBatch {
    /// A batch of `runs` of `vehicle` at the step `dt`, on its own `road` (see
    /// [`RoadBlock::new`]) or, without, on the roads [`next_blocks_on`] steps it on.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn new(
        vehicle: &TwoAxle,
        runs: &[VehicleRun],
        road: Option<Box<RoadBlock>>,
        dt: f64,
        steps: u64,
        warm: u64,
        damage: Option<DamageCount>,
    ) -> Self {
        assert!(
            !runs.is_empty() && runs.len() <= LANES,
            "a batch holds 1..={LANES} runs"
        );
        let lane = |i: usize| runs[i.min(runs.len() - 1)];
        let per_lane =
            |g: &dyn Fn(&VehicleRun) -> f64| -> L { std::array::from_fn(|i| g(&lane(i))) };
        let mut corner_forces = [false; 2];
        let mut nonlinear = false;
        let mut static_defl = [[0.0; LANES]; 2];
        let axle_params = Axle::ALL.map(|axle| {
            let cv = vehicle.corner_vehicle(axle);
            let specs: Vec<RunSpec> = runs
                .iter()
                .map(|r| RunSpec {
                    suspension: *r.designs.get(axle),
                    load: r.load,
                })
                .collect();
            // Counting an axle's forces takes the corner kernel, which writes them.
            let (mut p, defl, _) = params(&cv, &specs, damage.is_some());
            let w = per_lane(&|r| cv.static_tire_load_n(r.load));
            let i = axle as usize;
            corner_forces[i] = p.corner.is_some();
            nonlinear |= p.corner.as_ref().is_some_and(|c| c.elements);
            static_defl[i] = defl;
            let corner = p.corner.take().unwrap_or_else(|| neutral(w));
            (p, corner)
        });
        let [(pf, cf), (pr, cr)] = axle_params;
        let body = |r: &VehicleRun| vehicle.body(r.load);
        let seat = vehicle.seat;
        let l = vehicle.wheelbase_m;
        let arm = [
            per_lane(&|r| body(r).body_cg_from_front_axle_m),
            per_lane(&|r| body(r).body_cg_from_front_axle_m - l),
        ];
        let seat_arm = per_lane(&|r| {
            seat.map_or(0.0, |s| {
                body(r).body_cg_from_front_axle_m - s.x_from_front_axle_m
            })
        });
        let inv_mb = per_lane(&|r| 1.0 / body(r).body_mass_kg);
        let ib = per_lane(&|r| body(r).body_pitch_inertia_kg_m2);
        // The body's acceleration above a point with lever `li` (`a = z'' + l·θ''` of
        // docs/model.md §10.2's heave and pitch) per unit force at the lever `lj`.
        let per_force =
            |li: &L, lj: &L| -> L { std::array::from_fn(|k| inv_mb[k] + li[k] * lj[k] / ib[k]) };
        // One corner's force: both corners push, against extension.
        let per_corner = |li: &L, lj: &L| per_force(li, lj).map(|c| -2.0 * c);
        let p = VehicleParams {
            axles: [pf, pr],
            corners: [cf, cr],
            own: [0, 1].map(|i| per_corner(&arm[i], &arm[i])),
            cross: per_corner(&arm[0], &arm[1]),
            from_seat: [0, 1].map(|i| per_force(&arm[i], &seat_arm)),
            floor: seat.map_or([0.0; 2], |s| {
                [1.0 - s.x_from_front_axle_m / l, s.x_from_front_axle_m / l]
            }),
            inv_wheelbase: 1.0 / l,
            arm,
            seat_arm,
            seat_k: seat.map_or(0.0, |s| s.stiffness_n_per_m),
            seat_c: seat.map_or(0.0, |s| s.damping_ns_per_m),
            neg_inv_m_seat: seat.map_or(0.0, |s| -1.0 / s.mass_kg),
        };
        debug_assert!(road.as_ref().is_none_or(|r| r.feed.dt() == dt));
        VehicleBatch {
            isa: Isa::selected(),
            st: Stepper {
                p,
                seat: seat.is_some(),
                elements: nonlinear,
                forces: corner_forces.iter().any(|&e| e),
                runs: runs.len(),
                x: [[0.0; LANES]; STATES],
                wk_axle: Default::default(),
                wk_seat: Default::default(),
                acc: [fresh_acc(), fresh_acc()],
                seat_acc: fresh_acc(),
                floor_acc: fresh_acc(),
                vacc: VehicleAcc {
                    cg_x: per_lane(&|r| body(r).cg_from_front_axle_m),
                    travel_peak: [0.0; LANES],
                    pitch_peak: [0.0; LANES],
                    ..Default::default()
                },
                wk: WkFilter::new(dt),
            },
            static_defl,
            corner_forces,
            road,
            on: [0; 2],
            split: LANES,
            dt,
            steps,
            warm,
            k: 0,
            buf: None,
            damage: [(); 2].map(|_| damage.map(|d| Box::new(LaneDamage::new(d, runs.len())))),
        }
    }

    /// The next block's first step and length, ending at `end` at the latest and never
    /// straddling the end of the warm-up; `None` at `end`.
    fn span(&self, end: u64) -> Option<(u64, usize)> {
        let start = self.k;
        if start >= end {
            return None;
        }
        let limit = if start < self.warm {
            self.warm.min(end)
        } else {
            end
        };
        Some((start, ((limit - start) as usize).min(BLOCK)))
    }

    /// Steps the next block, ending at `end` at the latest and never straddling the end of
    /// the warm-up. Returns the index of its first step and its length, or `None` at `end`.
    pub(super) fn next_block(&mut self, end: u64) -> Option<(u64, usize)> {
        let (start, n) = self.span(end)?;
        let mut b = self.buf.take().unwrap_or_else(Buffers::boxed);
        let mut road = self.road.take().expect("a batch on a road of its own");
        road.next(&self.st.p, n);
        self.step_on(&mut b, ([&road.terms[..n]; 2], LANES), start, n);
        self.road = Some(road);
        self.buf = Some(b);
        Some((start, n))
    }

    /// This batch's signals of the last block (after [`VehicleBatch::next_block`]:
    /// [`next_blocks_on`] leaves the last batch's signals in the first one's buffers).
    pub(super) fn buffers(&self) -> &Buffers {
        self.buf
            .as_deref()
            .expect("a batch's buffers between blocks")
    }

    /// The last block of the batch's own road (after [`VehicleBatch::next_block`]).
    pub(super) fn road(&self) -> &RoadBlock {
        self.road.as_deref().expect("a batch on a road of its own")
    }

    /// Steps the block `start..start + n` on the road terms `r`, counting its cycles.
    fn step_on(&mut self, b: &mut Buffers, r: LaneRoads, start: u64, n: usize) {
        let stats = start >= self.warm;
        run_vehicle_block(self.isa, &mut self.st, b, r, n, self.dt, stats);
        if stats {
            for (d, sig2) in self.damage.iter_mut().zip(&b.sig2) {
                if let Some(d) = d {
                    d.count(self.isa, &sig2[..n]);
                }
            }
        }
        self.k += n as u64;
    }

    /// The statistics of each run, after the last step.
    pub(super) fn finish(&mut self) -> Vec<VehicleStats> {
        let n = self.steps - self.warm;
        let nf = n as f64;
        let dt = self.dt;
        let st = &self.st;
        let mut axle = |i: usize| {
            let corner = self.corner_forces[i].then_some(&st.p.corners[i]);
            let mut out = finish(&st.acc[i], &self.static_defl[i], corner, st.runs, n, dt);
            if let Some(d) = self.damage[i].as_mut() {
                d.fill(&mut out, n, dt);
            }
            out
        };
        let (front, rear) = (axle(0), axle(1));
        (0..st.runs)
            .map(|i| {
                let v = &st.vacc;
                let seat = st.seat.then(|| {
                    let aw = (st.seat_acc.aw2[i] / nf).sqrt();
                    let floor = (st.floor_acc.aw2[i] / nf).sqrt();
                    SeatStats {
                        weighted_rms_m_s2: aw,
                        vdv_m_s175: (st.seat_acc.aw4[i] * dt).powf(0.25),
                        crest_factor: if aw > 0.0 {
                            st.seat_acc.aw_peak[i] / aw
                        } else {
                            0.0
                        },
                        rms_acceleration_m_s2: (v.seat2[i] / nf).sqrt(),
                        floor_weighted_rms_m_s2: floor,
                        seat_effective_amplitude_pct: if floor > 0.0 {
                            100.0 * aw / floor
                        } else {
                            0.0
                        },
                        travel_rms_m: (v.travel2[i] / nf).sqrt(),
                        travel_peak_m: v.travel_peak[i],
                    }
                });
                let mut out = VehicleStats {
                    front: front[i],
                    rear: rear[i],
                    rms_pitch_acceleration_rad_s2: (v.pitch2[i] / nf).sqrt(),
                    peak_pitch_acceleration_rad_s2: v.pitch_peak[i],
                    rms_cg_acceleration_m_s2: (v.heave2[i] / nf).sqrt(),
                    seat,
                    diverged: false,
                };
                let finite = [
                    out.rms_pitch_acceleration_rad_s2,
                    out.peak_pitch_acceleration_rad_s2,
                    out.rms_cg_acceleration_m_s2,
                ]
                .into_iter()
                .chain(seat.iter().flat_map(|s| {
                    [
                        s.weighted_rms_m_s2,
                        s.vdv_m_s175,
                        s.crest_factor,
                        s.rms_acceleration_m_s2,
                        s.floor_weighted_rms_m_s2,
                        s.seat_effective_amplitude_pct,
                        s.travel_rms_m,
                        s.travel_peak_m,
                    ]
                }))
                .all(f64::is_finite);
                if out.front.diverged || out.rear.diverged || !finite {
                    out = VehicleStats::diverged(out.front, out.rear);
                }
                out
            })
            .collect()
    }
}

/// The vehicle's statistics over one block: pitch and seat acceleration, seat travel, and
/// the body's acceleration at the centre of gravity (from the front axle's body point,
/// `a_cg = a_front − x_cg·θ''`).
#[inline(always)]
fn accumulate_vehicle_impl<const N: usize>(
    a: &mut VehicleAcc,
    signals: &[Signals],
    front: &[Signals],
    lo: usize,
) {
    let cg_x = V::<N>::of(&a.cg_x, lo);
    let mut h2 = V::<N>::of(&a.heave2, lo);
    for (step, f) in signals.iter().zip(front) {
        let a_cg = (-cg_x).madd(V::signal(step, SIG_PITCH, lo), V::signal(f, SIG_ACC, lo));
        h2 = a_cg.madd(a_cg, h2);
    }
    h2.put(&mut a.heave2, lo);
    let (mut p2, mut pp, mut s2, mut t2, mut tp) = (
        V::<N>::of(&a.pitch2, lo),
        V::of(&a.pitch_peak, lo),
        V::of(&a.seat2, lo),
        V::of(&a.travel2, lo),
        V::of(&a.travel_peak, lo),
    );
    for step in signals {
        let (p, s, t) = (
            V::signal(step, SIG_PITCH, lo),
            V::signal(step, SIG_SEAT, lo),
            V::signal(step, SIG_SEAT_TRAVEL, lo),
        );
        p2 = p.madd(p, p2);
        pp = p.abs().max(pp);
        s2 = s.madd(s, s2);
        t2 = t.madd(t, t2);
        tp = t.abs().max(tp);
    }
    for (v, l) in [
        (p2, &mut a.pitch2),
        (pp, &mut a.pitch_peak),
        (s2, &mut a.seat2),
        (t2, &mut a.travel2),
        (tp, &mut a.travel_peak),
    ] {
        v.put(l, lo);
    }
}

/// The passes over lanes `lo..lo + N` of one block of `n` steps on the road terms `r`.
#[inline(always)]
fn slice_impl<const N: usize, const SEAT: bool, const E: bool, const FORCES: bool>(
    st: &mut Stepper,
    b: &mut Buffers,
    (roads, split): LaneRoads,
    n: usize,
    dt: f64,
    stats: bool,
    lo: usize,
) {
    {
        let [s0, s1] = &mut b.sig;
        let [c0, c1] = &mut b.sig2;
        let mut out = Out {
            axles: [&mut s0[..n], &mut s1[..n]],
            corners: [&mut c0[..n], &mut c1[..n]],
            vehicle: &mut b.sigv[..n],
        };
        advance_vehicle_impl::<N, SEAT, E, FORCES>(
            &st.p, &mut st.x, roads, split, dt, &mut out, lo,
        );
    }
    let wk = &st.wk;
    for i in 0..2 {
        let (sig, sig2) = (&b.sig[i][..n], &b.sig2[i][..n]);
        if stats {
            // With a seat, the weighted signals are kept for the floor's.
            let kept = &mut b.weighted[i][..n];
            let (state, acc) = (&mut st.wk_axle[i], &mut st.acc[i]);
            weigh_impl::<N, true, SIG_ACC, SEAT>(state, acc, wk, sig, kept, lo);
            accumulate_impl::<N>(&mut st.acc[i], sig, lo);
            if FORCES {
                accumulate_corner_impl::<N>(&mut st.acc[i], sig2, lo);
            }
        } else {
            weigh::<N, SIG_ACC>(&mut st.wk_axle[i], &mut st.acc[i], wk, sig, false, lo);
        }
    }
    let sigv = &b.sigv[..n];
    if SEAT {
        weigh::<N, SIG_SEAT>(&mut st.wk_seat, &mut st.seat_acc, wk, sigv, stats, lo);
        if stats {
            weigh_floor_impl::<N>(&mut st.floor_acc, st.p.floor, &b.weighted, n, lo);
        }
    }
    if stats {
        accumulate_vehicle_impl::<N>(&mut st.vacc, sigv, &b.sig[0][..n], lo);
    }
}

/// [`weigh_impl`] of the signal `J`, its statistics counted after the warm-up (`stats`).
#[inline(always)]
fn weigh<const N: usize, const J: usize>(
    state: &mut [[L; 2]; 4],
    a: &mut Acc,
    wk: &WkFilter,
    signals: &[Signals],
    stats: bool,
    lo: usize,
) {
    if stats {
        weigh_impl::<N, true, J, false>(state, a, wk, signals, &mut [], lo);
    } else {
        weigh_impl::<N, false, J, false>(state, a, wk, signals, &mut [], lo);
    }
}

/// The floor's weighted mean square over one block. The floor moves as
/// `β_f·z_f + β_r·z_r` of the body above the axles, and the Wk filter is linear, so the
/// floor's weighted acceleration is the same sum of the axles' weighted ones: no filter of
/// its own.
#[inline(always)]
fn weigh_floor_impl<const N: usize>(
    a: &mut Acc,
    beta: [f64; 2],
    weighted: &[[[f64; LANES]; BLOCK]; 2],
    n: usize,
    lo: usize,
) {
    let (bf, br) = (V::<N>::splat(beta[0]), V::splat(beta[1]));
    let mut aw2 = V::<N>::of(&a.aw2, lo);
    for (f, r) in weighted[0][..n].iter().zip(&weighted[1][..n]) {
        let y = bf.madd(V::of(f, lo), br * V::of(r, lo));
        aw2 = y.madd(y, aw2);
    }
    aw2.put(&mut a.aw2, lo);
}

/// One block's road terms under a batch: the lanes below `split` on `roads[0]`, the others
/// on `roads[1]`.
type LaneRoads<'a> = ([&'a [RoadTerms]; 2], usize);

#[inline(always)]
fn vehicle_block<const N: usize>(
    st: &mut Stepper,
    b: &mut Buffers,
    r: LaneRoads,
    n: usize,
    dt: f64,
    stats: bool,
) {
    let runs = st.runs.min(LANES);
    for lo in (0..runs).step_by(N) {
        match (st.seat, st.elements, st.forces) {
            (true, true, _) => slice_impl::<N, true, true, true>(st, b, r, n, dt, stats, lo),
            (true, false, true) => slice_impl::<N, true, false, true>(st, b, r, n, dt, stats, lo),
            (true, false, false) => slice_impl::<N, true, false, false>(st, b, r, n, dt, stats, lo),
            (false, true, _) => slice_impl::<N, false, true, true>(st, b, r, n, dt, stats, lo),
            (false, false, true) => slice_impl::<N, false, false, true>(st, b, r, n, dt, stats, lo),
            (false, false, false) => {
                slice_impl::<N, false, false, false>(st, b, r, n, dt, stats, lo)
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,avx512dq,avx2,avx,fma,sse4.2")]
fn vehicle_block_avx512(
    st: &mut Stepper,
    b: &mut Buffers,
    r: LaneRoads,
    n: usize,
    dt: f64,
    stats: bool,
) {
    vehicle_block::<{ Isa::Avx512.corner_lanes() }>(st, b, r, n, dt, stats)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,avx,fma,sse4.2")]
fn vehicle_block_avx2(
    st: &mut Stepper,
    b: &mut Buffers,
    r: LaneRoads,
    n: usize,
    dt: f64,
    stats: bool,
) {
    vehicle_block::<{ Isa::Avx2.corner_lanes() }>(st, b, r, n, dt, stats)
}

#[cfg(target_arch = "aarch64")]
fn vehicle_block_neon(
    st: &mut Stepper,
    b: &mut Buffers,
    r: LaneRoads,
    n: usize,
    dt: f64,
    stats: bool,
) {
    vehicle_block::<{ Isa::Neon.corner_lanes() }>(st, b, r, n, dt, stats)
}

fn vehicle_block_scalar(
    st: &mut Stepper,
    b: &mut Buffers,
    r: LaneRoads,
    n: usize,
    dt: f64,
    stats: bool,
) {
    vehicle_block::<{ Isa::Scalar.corner_lanes() }>(st, b, r, n, dt, stats)
}

/// One block on the instruction set `isa`, which this CPU has.
fn run_vehicle_block(
    isa: Isa,
    st: &mut Stepper,
    b: &mut Buffers,
    r: LaneRoads,
    n: usize,
    dt: f64,
    stats: bool,
) {
    debug_assert!(isa.supported());
    match isa {
        // SAFETY: `isa` is one this CPU supports (Isa::selected never returns another).
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 => unsafe { vehicle_block_avx512(st, b, r, n, dt, stats) },
        // SAFETY: as above.
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 => unsafe { vehicle_block_avx2(st, b, r, n, dt, stats) },
        #[cfg(target_arch = "aarch64")]
        Isa::Neon => vehicle_block_neon(st, b, r, n, dt, stats),
        _ => vehicle_block_scalar(st, b, r, n, dt, stats),
    }
}
