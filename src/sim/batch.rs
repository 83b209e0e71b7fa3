//! One batch of runs stepped in lockstep: its lane parameters from the vehicle and the runs,
//! its state, statistics and buffers, and the statistics of each run at the end.

use super::comfort::WkFilter;
use super::isa::Isa;
use super::kernel::{
    CORNER_SIGNALS, CornerParams, CornerSignals, DamperRamps, MAX_PART_RAMPS, Params, Ramps,
    SIG_SUSPENSION_FORCE, SIG_TIRE_FORCE, SIGNALS, Signals, SpringRamps, State,
};
use super::passes::{Acc, Block, run_block};
use super::tape::Feed;
use super::{
    BLOCK, DamageCount, ForceSpectrum, InitialState, L, LANES, MAX_ACCELERATION_M_S2,
    MAX_WORKSPACE_M, RunSpec, RunStats,
};
use crate::damage::rainflow::LANE_BLOCK;
use crate::damage::{
    Both, Cycles, PseudoDamage, REFERENCE_RANGE_N, Rainflow, SPECTRUM_BIN_N, Signal, Spectrum,
};
use crate::road::RoadStep;
use crate::vehicle::{G, Vehicle};

/// A block just stepped: the index of its first step, its road, the kernel's signals and the
/// corner kernel's further signals.
pub(super) type Stepped<'a> = (u64, &'a [RoadStep], &'a [Signals], &'a [CornerSignals]);

/// One batch being stepped: its parameters, state and statistics, its road, and the buffers
/// of one block.
pub(super) struct Batch {
    /// The instruction-set path that steps it.
    pub(super) isa: Isa,
    pub(super) p: Params,
    pub(super) static_defl: L,
    pub(super) n_runs: usize,
    pub(super) s: State,
    pub(super) a: Acc,
    pub(super) wk: WkFilter,
    pub(super) road: Feed,
    pub(super) dt: f64,
    pub(super) steps: u64,
    pub(super) warm: u64,
    /// Steps done.
    pub(super) k: u64,
    pub(super) b: Buffers,
    /// The load cycles counted, if any.
    pub(super) damage: Option<Box<LaneDamage>>,
}

/// One block's road and signals, on cache lines of their own: each step's row of signals
/// starts at a multiple of 64 bytes, so a slice's lane vector never straddles two lines. As a
/// plain field the buffers' place in the batch (and so their alignment) depended on where the
/// compiler laid out the batch; the paper's kernel then ran at 6 or at 8 ns per run-step
/// depending on the build, the code unchanged.
#[repr(align(64))]
pub(super) struct Buffers {
    pub(super) road: [RoadStep; BLOCK],
    pub(super) sig: [Signals; BLOCK],
    pub(super) sig2: [CornerSignals; BLOCK],
}

/// The rainflow counters of a batch's runs (docs/model.md §11): per force counted, each lane's
/// counter and its pseudo-damage, fed every step after the warm-up.
pub(in crate::sim) struct LaneDamage {
    count: DamageCount,
    /// Per counted force: its signal in [`CornerSignals`], its counters and their damage.
    forces: Vec<(usize, Vec<Rainflow>, Vec<PseudoDamage>)>,
    /// Per counted force and lane: the range histogram, for the lanes that keep one (the
    /// traced runs; see [`LaneDamage::keep_spectra`]).
    spectra: Vec<Vec<Option<Spectrum>>>,
}

impl LaneDamage {
    pub(in crate::sim) fn new(count: DamageCount, n_runs: usize) -> Self {
        let d = PseudoDamage::new(count.exponent, REFERENCE_RANGE_N);
        let forces = [
            (count.suspension_force, SIG_SUSPENSION_FORCE),
            (count.tire_force, SIG_TIRE_FORCE),
        ]
        .into_iter()
        .filter(|(on, _)| *on)
        .map(|(_, j)| (j, vec![Rainflow::new(); n_runs], vec![d; n_runs]))
        .collect::<Vec<_>>();
        let spectra = vec![vec![None; n_runs]; forces.len()];
        LaneDamage {
            count,
            forces,
            spectra,
        }
    }

    /// Keeps the range histogram of the runs at `lanes` too (the others count their damage
    /// only, at no extra cost).
    pub(in crate::sim) fn keep_spectra(&mut self, lanes: &[usize]) {
        for per_lane in &mut self.spectra {
            for &i in lanes {
                per_lane[i] = Some(Spectrum::new(SPECTRUM_BIN_N));
            }
        }
    }

    /// Lane `i`'s spectra so far, with the residue of its counters as if the run ended here
    /// (the run's own spectra when it has ended), over `km` counted.
    pub(in crate::sim) fn spectra_of(&self, i: usize, km: f64) -> Vec<ForceSpectrum> {
        self.forces
            .iter()
            .zip(&self.spectra)
            .filter_map(|((j, counters, _), spectra)| {
                let mut spectrum = spectra[i].clone()?;
                counters[i].clone().finish(&mut spectrum);
                Some(ForceSpectrum {
                    signal: if *j == SIG_SUSPENSION_FORCE {
                        Signal::SuspensionForce
                    } else {
                        Signal::TireForce
                    },
                    spectrum,
                    km,
                })
            })
            .collect()
    }

    /// The distance counted over `steps` steps of `dt`, km.
    pub(in crate::sim) fn km(&self, steps: u64, dt: f64) -> f64 {
        self.count.speed_m_s * steps as f64 * dt / 1000.0
    }

    /// Counts one block's forces, lane by lane (each lane's counter stays in cache).
    /// `isa`: the batch's instruction-set path, which finds the turning points.
    pub(in crate::sim) fn count(&mut self, isa: Isa, sig2: &[CornerSignals]) {
        let avx2 = matches!(isa, Isa::Avx2 | Isa::Avx512);
        for ((j, counters, damage), spectra) in self.forces.iter_mut().zip(&mut self.spectra) {
            // Every lane at once where it can (a block after each counter's first two
            // samples): the rows are read whole.
            if sig2.len() <= LANE_BLOCK && counters.iter().all(|c| c.samples() >= 2) {
                Rainflow::push_lanes(counters, sig2, *j * LANES, avx2, |i, range, mean, count| {
                    damage[i].cycle(range, mean, count);
                    if let Some(sp) = spectra[i].as_mut() {
                        sp.cycle(range, mean, count);
                    }
                });
                continue;
            }
            for (i, ((rf, d), sp)) in counters
                .iter_mut()
                .zip(damage.iter_mut())
                .zip(spectra.iter_mut())
                .enumerate()
            {
                let col = *j * LANES + i;
                assert!(col < CORNER_SIGNALS * LANES, "a force signal's lane");
                let samples = sig2.iter().map(|step| step[col]);
                match sp {
                    Some(sp) => rf.push_all(samples, &mut Both(d, sp)),
                    None => rf.push_all(samples, d),
                }
            }
        }
    }

    /// Sets each run's damage per km in `stats` (the runs that did not diverge) after `n`
    /// steps of `dt` counted.
    pub(in crate::sim) fn fill(&mut self, stats: &mut [RunStats], n: u64, dt: f64) {
        let km = self.km(n, dt);
        for (s, (sus, tire)) in stats.iter_mut().zip(self.finish(km)) {
            if !s.diverged {
                (s.suspension_damage_per_km, s.tire_damage_per_km) = (sus, tire);
            }
        }
    }

    /// Each run's damage per km over `km` counted: (suspension, tire), `None` where not counted.
    fn finish(&mut self, km: f64) -> Vec<(Option<f64>, Option<f64>)> {
        let n = self.forces.first().map_or(0, |f| f.1.len());
        let mut out = vec![(None, None); n];
        for (j, counters, damage) in &mut self.forces {
            for (i, (rf, d)) in counters.iter_mut().zip(damage.iter_mut()).enumerate() {
                rf.finish(d);
                let per_km = Some(d.sum / km);
                if *j == SIG_SUSPENSION_FORCE {
                    out[i].0 = per_km;
                } else {
                    out[i].1 = per_km;
                }
            }
        }
        out
    }
}

impl Batch {
    pub(super) fn new(
        vehicle: &Vehicle,
        runs: &[RunSpec],
        road: impl Into<Feed>,
        steps: u64,
        warm: u64,
        damage: Option<DamageCount>,
    ) -> Self {
        let road = road.into();
        let (p, static_defl, n_runs) = params(vehicle, runs, damage.is_some());
        let dt = road.dt();
        Batch {
            isa: Isa::selected(),
            p,
            static_defl,
            n_runs,
            s: State::default(),
            a: Acc {
                ws_max: [f64::NEG_INFINITY; LANES],
                ws_min: [f64::INFINITY; LANES],
                tire_force_peak: [f64::NEG_INFINITY; LANES],
                ..Default::default()
            },
            wk: WkFilter::new(dt),
            road,
            dt,
            steps,
            warm,
            k: 0,
            b: Buffers {
                road: [RoadStep::default(); BLOCK],
                sig: [[0.0; SIGNALS * LANES]; BLOCK],
                sig2: [[0.0; CORNER_SIGNALS * LANES]; BLOCK],
            },
            damage: damage.map(|d| Box::new(LaneDamage::new(d, n_runs))),
        }
    }

    /// Steps the next block (road, RK4, Wk, statistics after the warm-up), ending at step `end`
    /// at the latest and never straddling the end of the warm-up. Returns the index of the
    /// block's first step with its road and signals, or `None` at `end`.
    pub(super) fn next_block(&mut self, end: u64) -> Option<Stepped<'_>> {
        let (start, n) = self.span(end)?;
        self.road.fill(&mut self.b.road[..n]);
        self.step_block(None, start, n);
        let b = &self.b;
        Some((start, &b.road[..n], &b.sig[..n], &b.sig2[..n]))
    }

    /// The next block's first step and length, `None` at `end`.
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

    /// Steps the block of `n` steps from `start` on `road`, or with `None` on the road already
    /// in the batch's buffers.
    fn step_block(&mut self, road: Option<&[RoadStep]>, start: u64, n: usize) {
        let b = &mut self.b;
        let road = road.unwrap_or(&b.road[..n]);
        let (sig, sig2) = (&mut b.sig[..n], &mut b.sig2[..n]);
        let block = Block {
            road,
            out: sig,
            out2: sig2,
            dt: self.dt,
            stats: start >= self.warm,
            runs: self.n_runs,
        };
        let stats = block.stats;
        run_block(self.isa, &self.p, &mut self.s, &mut self.a, &self.wk, block);
        if stats && let Some(d) = self.damage.as_mut() {
            d.count(self.isa, &self.b.sig2[..n]);
        }
        self.k += n as u64;
    }

    /// Every run starts from `x` instead of static equilibrium.
    pub(super) fn start_from(&mut self, x: InitialState) {
        self.s.w = [x.sprung_m - x.unsprung_m; LANES];
        self.s.vw = [x.sprung_m_s - x.unsprung_m_s; LANES];
        self.s.zu = [x.unsprung_m; LANES];
        self.s.vu = [x.unsprung_m_s; LANES];
    }

    /// The statistics of each run, after the last step.
    pub(super) fn finish(&mut self) -> Vec<RunStats> {
        let n = self.steps - self.warm;
        let mut st = finish(
            &self.a,
            &self.static_defl,
            self.p.corner.as_ref(),
            self.n_runs,
            n,
            self.dt,
        );
        if let Some(d) = self.damage.as_mut() {
            d.fill(&mut st, n, self.dt);
        }
        st
    }
}

/// Steps every batch of `batches` (runs on one road, in the same steps and warm-up) through
/// its next block, ending at `end` at the latest; `false` at `end`. The road is made once per
/// block, by the first batch's feed, and the others step on the first one's buffer (their
/// feed is [`Feed::Led`]): each lane sees the same road steps as in a batch of its own, so
/// the same bits, for one road's work instead of one per batch.
pub(super) fn next_blocks(batches: &mut [Batch], end: u64) -> bool {
    let Some((lead, rest)) = batches.split_first_mut() else {
        return false;
    };
    let Some((start, n)) = lead.span(end) else {
        return false;
    };
    lead.road.fill(&mut lead.b.road[..n]);
    lead.step_block(None, start, n);
    let road = &lead.b.road[..n];
    for b in rest {
        debug_assert_eq!(
            b.span(end),
            Some((start, n)),
            "batches on one road step together"
        );
        b.step_block(Some(road), start, n);
    }
    true
}

/// The batch's parameters; the corner kernel's too where the corner has elements or `forces`
/// are wanted (the suspension and tire force signals).
pub(super) fn params(vehicle: &Vehicle, runs: &[RunSpec], forces: bool) -> (Params, L, usize) {
    assert!(
        !runs.is_empty() && runs.len() <= LANES,
        "a batch holds 1..={LANES} runs"
    );
    // Unused lanes repeat the last run; their results are dropped.
    let lane = |i: usize| runs[i.min(runs.len() - 1)];
    let f = |g: &dyn Fn(&RunSpec) -> f64| std::array::from_fn::<f64, LANES, _>(|i| g(&lane(i)));
    let mu = vehicle.unsprung_mass_kg;
    let ms = |r: &RunSpec| vehicle.sprung_mass_kg(r.load);
    let corner = &vehicle.corner;
    // The kernel's spring rate: the stiffness acting at the load (a measured spring's tangent
    // rate at rest, its breakpoints adding the rest).
    let ks = |r: &RunSpec| vehicle.stiffness_at(r.suspension.stiffness_n_per_m, r.load);
    let static_defl = f(&|r| vehicle.static_deflection_m(r.suspension.stiffness_n_per_m, r.load));
    let corner_params = (corner.nonlinear() || forces).then(|| {
        let inf = f64::INFINITY;
        let knee = corner.damper.map_or((inf, inf, 0.0), |d| {
            (
                d.tension_knee_m_s,
                d.compression_knee_m_s,
                d.slope_after_knee,
            )
        });
        let big_w = f(&|r| vehicle.static_tire_load_n(r.load));
        let damper = corner.damper_table.map(|t| {
            let (ct0, cc0) = (t.tension_coefficient(), t.compression_coefficient());
            let r = t.curve.ramps();
            let mut d = DamperRamps {
                n_up: r.up.len(),
                up: [(0.0, 0.0); MAX_PART_RAMPS],
                n_down: r.down.len(),
                down: [(0.0, 0.0); MAX_PART_RAMPS],
                slope_t: f(&|x| x.suspension.tension_damping_ns_per_m * (r.slope_right / ct0)),
                slope_c: f(&|x| x.suspension.compression_damping_ns_per_m * (r.slope_left / cc0)),
            };
            for (slot, &(p, b)) in d.up.iter_mut().zip(&r.up) {
                *slot = (p, b / ct0);
            }
            for (slot, &(p, b)) in d.down.iter_mut().zip(&r.down) {
                *slot = (p, -b / cc0);
            }
            Box::new(d)
        });
        let spring = corner.spring_table.map(|t| {
            let mut s = SpringRamps {
                n_down: 0,
                r: [[inf; LANES]; MAX_PART_RAMPS],
                b: [[0.0; LANES]; MAX_PART_RAMPS],
                n_up: 0,
                q: [[inf; LANES]; MAX_PART_RAMPS],
                e: [[0.0; LANES]; MAX_PART_RAMPS],
            };
            for (l, &rest) in static_defl.iter().enumerate() {
                let a = t.scale(lane(l).suspension.stiffness_n_per_m);
                let (up, down) = t.curve.breakpoints_about(rest);
                for (j, &(r, d)) in down.iter().enumerate() {
                    (s.r[j][l], s.b[j][l]) = (r, a * d);
                }
                for (i, &(q, d)) in up.iter().enumerate() {
                    (s.q[i][l], s.e[i][l]) = (q, -a * d);
                }
                s.n_down = s.n_down.max(down.len());
                s.n_up = s.n_up.max(up.len());
            }
            Box::new(s)
        });
        CornerParams {
            damper,
            spring,
            off_b: std::array::from_fn(|i| {
                corner
                    .bump_stop
                    .map_or(-inf, |b| static_defl[i] - b.clearance_m)
            }),
            off_r: std::array::from_fn(|i| {
                corner
                    .rebound_stop
                    .map_or(inf, |b| static_defl[i] + b.clearance_m)
            }),
            bump: Ramps::of(corner.bump_stop.as_ref()),
            rebound: Ramps::of(corner.rebound_stop.as_ref()),
            knee_t: knee.0,
            knee_c: knee.1,
            slope: knee.2,
            cap_mu: std::array::from_fn(|i| if corner.lift_off { big_w[i] / mu } else { inf }),
            w: big_w,
            inv_w: big_w.map(|x| 1.0 / x),
            lift_off: corner.lift_off,
            bump_on: corner.bump_stop.is_some(),
            rebound_on: corner.rebound_stop.is_some(),
            elements: corner.nonlinear(),
            parts_only: corner.measured_parts_only(),
        }
    });
    let p = Params {
        ks: f(&ks),
        ct: f(&|r| r.suspension.tension_damping_ns_per_m),
        cc: f(&|r| r.suspension.compression_damping_ns_per_m),
        inv_ms: f(&|r| 1.0 / ms(r)),
        inv_mu: 1.0 / mu,
        kt: vehicle.tire_stiffness_n_per_m,
        ctire: vehicle.tire_damping_ns_per_m,
        inv_static_tire: f(&|r| vehicle.tire_stiffness_n_per_m / ((ms(r) + mu) * G)),
        corner: corner_params,
    };
    (p, static_defl, runs.len())
}

pub(super) fn finish(
    a: &Acc,
    static_defl: &L,
    corner: Option<&CornerParams>,
    n_runs: usize,
    n: u64,
    dt: f64,
) -> Vec<RunStats> {
    let nf = n as f64;
    (0..n_runs)
        .map(|i| {
            let aw_rms = (a.aw2[i] / nf).sqrt();
            let st = RunStats {
                rms_sprung_acceleration_m_s2: (a.acc2[i] / nf).sqrt(),
                rms_workspace_m: (a.ws2[i] / nf).sqrt(),
                rms_tire_load_coefficient: (a.tire2[i] / nf).sqrt(),
                max_workspace_m: a.ws_max[i],
                min_workspace_m: a.ws_min[i],
                static_deflection_m: static_defl[i],
                peak_sprung_acceleration_m_s2: a.acc_peak[i],
                peak_tire_load_coefficient: a.tire_peak[i],
                time_off_ground_s: match corner {
                    Some(c) if c.lift_off => a.airborne_n[i] * dt,
                    _ => a.off[i] * dt,
                },
                weighted_rms_m_s2: aw_rms,
                vdv_m_s175: (a.aw4[i] * dt).powf(0.25),
                crest_factor: if aw_rms > 0.0 {
                    a.aw_peak[i] / aw_rms
                } else {
                    0.0
                },
                bump_stop_contact_s: corner.filter(|c| c.bump_on).map(|_| a.bump_n[i] * dt),
                peak_bump_stop_force_n: corner.filter(|c| c.bump_on).map(|_| a.bump_peak[i]),
                rebound_stop_contact_s: corner
                    .filter(|c| c.rebound_on)
                    .map(|_| a.rebound_n[i] * dt),
                peak_rebound_stop_force_n: corner
                    .filter(|c| c.rebound_on)
                    .map(|_| a.rebound_peak[i]),
                peak_tire_force_n: corner.map(|_| a.tire_force_peak[i]),
                suspension_damage_per_km: None,
                tire_damage_per_km: None,
                diverged: false,
            };
            let finite = [
                st.rms_sprung_acceleration_m_s2,
                st.rms_workspace_m,
                st.rms_tire_load_coefficient,
                st.max_workspace_m,
                st.min_workspace_m,
                st.peak_sprung_acceleration_m_s2,
                st.weighted_rms_m_s2,
                st.vdv_m_s175,
                st.crest_factor,
            ]
            .iter()
            .chain(st.peak_bump_stop_force_n.iter())
            .chain(st.peak_rebound_stop_force_n.iter())
            .chain(st.peak_tire_force_n.iter())
            .all(|v| v.is_finite());
            // An unstable integration can stay finite for a while: suspension travel beyond
            // 100 m or a body acceleration beyond 10 000 g is no physical answer either.
            let physical = st.max_workspace_m.abs() < MAX_WORKSPACE_M
                && st.min_workspace_m.abs() < MAX_WORKSPACE_M
                && st.peak_sprung_acceleration_m_s2 < MAX_ACCELERATION_M_S2;
            if finite && physical {
                st
            } else {
                RunStats {
                    diverged: true,
                    static_deflection_m: static_defl[i],
                    ..Default::default()
                }
            }
        })
        .collect()
}
