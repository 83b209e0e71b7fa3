//! The two-axle vehicle's time loop (docs/model.md §10.2): the body heaving and pitching on
//! both axles, the rear wheel on the front wheel's road `L/v` later, the driver on the seat.
//!
//! Runs that share a road are stepped in lockstep as the quarter car's are: one road and its
//! delayed copy per block for all the batches on it, the vehicle's kernel, then each axle's
//! signals through the quarter car's own Wk filter and statistics passes (so each axle's
//! [`RunStats`] mean what the quarter car's do), and the seat's. A batch may also hold the
//! runs of two roads ([`VehicleSim::stats_packed`]), each lane reading its own road's terms.

mod batch;
mod delay;
mod kernel;
mod trace;

pub use delay::DelayLine;
pub use trace::{VehicleRunTrace, VehicleTraceBlock};

use batch::{RoadBlock, VehicleBatch};

use super::tape::Feed;
use super::{DamageCount, LANES, MIN_STEPS_PER_PERIOD, RunStats, SimConfig, SimError};
use crate::error::ParamError;
use crate::road::{Road, RoadGen};
use crate::vehicle::two_axle::{AxleDesigns, PitchPlane, TwoAxle};
use crate::vehicle::{Axle, Load, Suspension, positive};

/// One run of a two-axle vehicle: a design of both axles at a load.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleRun {
    pub designs: AxleDesigns,
    pub load: Load,
}

/// The seat's statistics of one run (after the warm-up).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct SeatStats {
    /// ISO 2631-1 Wk-weighted RMS acceleration at the seat, a_w, m/s².
    pub weighted_rms_m_s2: f64,
    /// Its vibration dose value, m/s^1.75, and crest factor, –.
    pub vdv_m_s175: f64,
    pub crest_factor: f64,
    /// The seat's unweighted RMS acceleration, m/s².
    pub rms_acceleration_m_s2: f64,
    /// a_w of the floor the seat is mounted on (the body at the seat's position), m/s².
    pub floor_weighted_rms_m_s2: f64,
    /// SEAT: the seat's a_w over the floor's, %.
    pub seat_effective_amplitude_pct: f64,
    /// Seat travel (seat − floor, static offset disregarded): RMS and peak |·|, m.
    pub travel_rms_m: f64,
    pub travel_peak_m: f64,
}

/// The statistics of one two-axle run: each axle's corner as the quarter car reports it
/// (Index1 and Index2 from the body's acceleration above that axle), the pitch, the seat.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct VehicleStats {
    pub front: RunStats,
    pub rear: RunStats,
    /// RMS and peak |·| pitch acceleration, rad/s².
    pub rms_pitch_acceleration_rad_s2: f64,
    pub peak_pitch_acceleration_rad_s2: f64,
    /// RMS vertical acceleration of the body at the whole sprung mass's centre of gravity,
    /// m/s² (the objective's comfort with `objective = "body"`).
    pub rms_cg_acceleration_m_s2: f64,
    /// `None` without a seat.
    pub seat: Option<SeatStats>,
    /// True when the run blew up (either axle, the pitch or the seat): the statistics are
    /// then 0 but each axle's static deflection.
    pub diverged: bool,
}

impl VehicleStats {
    fn diverged(front: RunStats, rear: RunStats) -> Self {
        let gone = |r: RunStats| RunStats {
            diverged: true,
            static_deflection_m: r.static_deflection_m,
            ..Default::default()
        };
        VehicleStats {
            front: gone(front),
            rear: gone(rear),
            diverged: true,
            ..Default::default()
        }
    }

    pub fn axle(&self, axle: Axle) -> &RunStats {
        match axle {
            Axle::Front => &self.front,
            Axle::Rear => &self.rear,
        }
    }
}

/// A free-decay start: the state `[z, θ, zu_f, zu_r, z_s]` and its rates from static
/// equilibrium (the seat's entries ignored without a seat; in a final state without a seat
/// they keep their start's offset from the floor).
pub type VehicleState = [f64; 10];

/// The mode whose faster root is the fastest of `plane` (an overdamped pair's faster root is
/// `ω·(ζ + √(ζ² − 1))`), named as the time-step error names it, with the stiffness and
/// damping of the part that sets it: the seat's, or the axle's spring and the damper branch
/// checked (`tension`, as the design gives it) for its wheel hop; for a body mode or an
/// overdamped root labelled as one, the axle whose damper is the faster over its wheel
/// (`c/m_u`, which sets such a root).
fn fastest_part(
    plane: &PitchPlane,
    vehicle: &TwoAxle,
    designs: &AxleDesigns,
    tension: bool,
) -> (&'static str, f64, f64) {
    use crate::vehicle::two_axle::ModeLabel;
    let root = |m: &crate::vehicle::two_axle::VehicleMode| {
        let z = m.damping_ratio;
        m.frequency_hz
            * if m.overdamped {
                z + (z * z - 1.0).max(0.0).sqrt()
            } else {
                1.0
            }
    };
    let label = plane
        .modes()
        .into_iter()
        .max_by(|a, b| root(a).total_cmp(&root(b)))
        .map(|m| m.label);
    // The axle's spring and the damper branch checked, as designed.
    let part = |a: Axle| {
        let d = designs.get(a);
        let c = if tension {
            d.tension_damping_ns_per_m
        } else {
            d.compression_damping_ns_per_m
        };
        (d.stiffness_n_per_m, c)
    };
    let named = |mode, a| {
        let (k, c) = part(a);
        (mode, k, c)
    };
    match (label, vehicle.seat) {
        (Some(ModeLabel::Seat), Some(seat)) => {
            ("seat", seat.stiffness_n_per_m, seat.damping_ns_per_m)
        }
        (Some(ModeLabel::FrontWheelHop), _) => named("front wheel-hop", Axle::Front),
        (Some(ModeLabel::RearWheelHop), _) => named("rear wheel-hop", Axle::Rear),
        // A body mode, or an overdamped root a damper sets: the axle whose damper is the
        // faster over its wheel (c/m_u), which sets the fastest such root.
        _ => {
            let rate = |a: Axle| part(a).1 / vehicle.axle(a).unsprung_mass_kg;
            if rate(Axle::Front) > rate(Axle::Rear) {
                named("fastest vehicle (front axle)", Axle::Front)
            } else {
                named("fastest vehicle (rear axle)", Axle::Rear)
            }
        }
    }
}

/// One simulation of two-axle runs on one road realisation at one speed (flat until
/// [`VehicleSim::road`] sets it). Call [`check_vehicle`] first.
#[derive(Clone)]
pub struct VehicleSim<'a> {
    vehicle: &'a TwoAxle,
    runs: &'a [VehicleRun],
    cfg: SimConfig,
    road: Road,
    speed_m_s: f64,
    seed: u64,
    initial: Option<VehicleState>,
    damage: Option<DamageCount>,
}

impl<'a> VehicleSim<'a> {
    pub fn new(vehicle: &'a TwoAxle, runs: &'a [VehicleRun], cfg: &SimConfig) -> Self {
        let flat = crate::road::RoadKind::Sine {
            amplitude_m: 0.0,
            wavelength_m: 1.0,
        };
        VehicleSim {
            vehicle,
            runs,
            cfg: *cfg,
            road: flat.into(),
            speed_m_s: 1.0,
            seed: 0,
            initial: None,
            damage: None,
        }
    }

    /// On `road` at `speed_m_s`, realisation `seed`: the front wheel's road is the quarter
    /// car's, the rear wheel's the same `L/v` later.
    pub fn road(mut self, road: impl Into<Road>, speed_m_s: f64, seed: u64) -> Self {
        self.road = road.into();
        self.speed_m_s = speed_m_s;
        self.seed = seed;
        self
    }

    /// Counts each axle's load cycles (docs/model.md §11) as the runs step: each axle's
    /// [`RunStats`] then carry its damage per km. `None` counts nothing.
    pub fn count_damage(mut self, damage: Option<DamageCount>) -> Self {
        self.damage = damage;
        self
    }

    /// Every run starts from `x` instead of static equilibrium (free decay).
    pub fn from_state(mut self, x: VehicleState) -> Self {
        self.initial = Some(x);
        self
    }

    /// The road's front wheel's feed and its rear wheel's delay, as one block.
    fn road_block(&self) -> Box<RoadBlock> {
        let road = RoadGen::new(&self.road, self.speed_m_s, self.cfg.dt_s, self.seed);
        RoadBlock::new(Feed::from(road), self.vehicle.delay_s(self.speed_m_s))
    }

    /// A batch of `runs` from the simulation's start, on the road `road`
    /// ([`VehicleSim::road_block`]), or without ([`batch::next_blocks_on`]).
    fn batch_on(&self, runs: &[VehicleRun], road: Option<Box<RoadBlock>>) -> VehicleBatch {
        let warm = (self.cfg.warmup_s / self.cfg.dt_s).round() as u64;
        let mut b = VehicleBatch::new(
            self.vehicle,
            runs,
            road,
            self.cfg.dt_s,
            self.cfg.steps(),
            warm,
            self.damage,
        );
        if let Some(q) = self.initial {
            for i in 0..LANES {
                let x = kernel::to_coordinates(&b.st.p, i, &q);
                for (lane, v) in b.st.x.iter_mut().zip(x) {
                    lane[i] = v;
                }
            }
        }
        b
    }

    /// A batch of `runs` on the simulation's own road, and the steps it runs.
    fn batch(&self, runs: &[VehicleRun]) -> (VehicleBatch, u64) {
        (
            self.batch_on(runs, Some(self.road_block())),
            self.cfg.steps(),
        )
    }

    /// The statistics of every run, in order, [`LANES`] runs at a time, all batches in step
    /// on the road generated once: [`VehicleSim::stats_packed`] of this simulation alone.
    pub fn stats(&self) -> Vec<VehicleStats> {
        Self::stats_packed(std::slice::from_ref(self))
    }

    /// The statistics of the runs of every simulation of `sims`, in order, each on its own
    /// road: the runs packed into batches of [`LANES`] that may span two roads, so that a
    /// road's last batch is not left part empty. Every road is generated once, and every
    /// batch steps in lockstep on them. A lane reads its own road's terms, so each run has
    /// the bits it has in its simulation's own batches ([`VehicleSim::stats`]). The
    /// simulations share the vehicle, the steps, the warm-up, the step, the damage count and
    /// the start ([`VehicleSim::from_state`]).
    pub fn stats_packed(sims: &[VehicleSim]) -> Vec<VehicleStats> {
        let Some(first) = sims.first() else {
            return Vec::new();
        };
        assert!(
            sims.iter().all(|s| std::ptr::eq(s.vehicle, first.vehicle)
                && s.cfg == first.cfg
                && s.damage == first.damage
                && s.initial == first.initial),
            "packed simulations share their vehicle, steps, damage count and start"
        );
        // Each batch's runs, its roads and the first lane on its second road.
        let mut packs: Vec<(Vec<VehicleRun>, [usize; 2], usize)> = Vec::new();
        for (r, s) in sims.iter().enumerate() {
            for &run in s.runs {
                match packs.last_mut() {
                    Some((runs, on, split))
                        if runs.len() < LANES && (on[1] == r || on[0] == on[1]) =>
                    {
                        if on[1] != r {
                            (on[1], *split) = (r, runs.len());
                        }
                        runs.push(run);
                    }
                    _ => packs.push((vec![run], [r, r], LANES)),
                }
            }
        }
        let mut batches: Vec<VehicleBatch> = packs
            .iter()
            .map(|(runs, on, split)| {
                let mut b = first.batch_on(runs, None);
                (b.on, b.split) = (*on, *split);
                b
            })
            .collect();
        let mut roads: Vec<Box<RoadBlock>> = sims.iter().map(VehicleSim::road_block).collect();
        let steps = first.cfg.steps();
        while batch::next_blocks_on(&mut roads, &mut batches, steps) {}
        batches.iter_mut().flat_map(VehicleBatch::finish).collect()
    }

    /// Every run's state at the end (for checks of the integration).
    pub fn final_states(&self) -> Vec<VehicleState> {
        self.runs
            .chunks(LANES)
            .flat_map(|runs| {
                let (mut b, steps) = self.batch(runs);
                while b.next_block(steps).is_some() {}
                (0..runs.len())
                    .map(|i| {
                        kernel::from_coordinates(&b.st.p, i, &std::array::from_fn(|j| b.st.x[j][i]))
                    })
                    .collect::<Vec<_>>()
            })
            .collect()
    }
}

/// Checks the vehicle, the step and every run's designs, and that `dt` resolves the fastest
/// mode of each run (every stop's steepest slope added to its spring, either damper branch).
pub fn check_vehicle(
    vehicle: &TwoAxle,
    runs: &[VehicleRun],
    speed_m_s: f64,
    cfg: &SimConfig,
) -> Result<(), SimError> {
    vehicle.validate()?;
    cfg.validate()?;
    positive("speed", speed_m_s)?;
    let stop_slope = |axle: Axle| {
        let c = vehicle.axle(axle).corner;
        [c.bump_stop, c.rebound_stop]
            .iter()
            .flatten()
            .map(|s| s.max_slope())
            .fold(0.0, f64::max)
    };
    // The designs below are linear at their steepest: the vehicle without its measured parts.
    let mut linear = *vehicle;
    for a in [&mut linear.front, &mut linear.rear] {
        (a.corner.spring_table, a.corner.damper_table) = (None, None);
    }
    for r in runs {
        for axle in Axle::ALL {
            r.designs.get(axle).validate()?;
        }
        for branch in [true, false] {
            let pick = |s: &Suspension, axle: Axle| {
                let c = if branch {
                    s.tension_damping_ns_per_m
                } else {
                    s.compression_damping_ns_per_m
                };
                // A measured part at its steepest, as a linear part of that rate.
                let (k, c) = vehicle
                    .corner_vehicle(axle)
                    .steepest_rates(s.stiffness_n_per_m, c)
                    .unwrap_or((s.stiffness_n_per_m, c));
                Suspension::symmetric(k + stop_slope(axle), c)
            };
            let designs = AxleDesigns {
                front: pick(&r.designs.front, Axle::Front),
                rear: pick(&r.designs.rear, Axle::Rear),
            };
            let plane = PitchPlane::new(&linear, &designs, r.load);
            let a = plane.state_matrix();
            let fastest = nalgebra::linalg::Schur::try_new(a, f64::EPSILON, 10_000)
                .map(|s| {
                    s.complex_eigenvalues()
                        .iter()
                        .map(|l| l.norm())
                        .fold(0.0, f64::max)
                })
                .filter(|f| f.is_finite())
                .ok_or_else(|| {
                    ParamError::new(
                        "stiffness",
                        r.designs.front.stiffness_n_per_m,
                        "a vehicle whose modes can be computed",
                    )
                })?;
            let max_dt = std::f64::consts::TAU / (MIN_STEPS_PER_PERIOD * fastest);
            if !(cfg.dt_s <= max_dt) {
                let (mode, stiffness, damping) = fastest_part(&plane, vehicle, &r.designs, branch);
                return Err(SimError::StepTooCoarse {
                    dt_s: cfg.dt_s,
                    mode,
                    mode_hz: fastest / std::f64::consts::TAU,
                    max_dt_s: max_dt,
                    stiffness_n_per_mm: stiffness / 1000.0,
                    damping_ns_per_mm: damping / 1000.0,
                    load: r.load.as_str(),
                });
            }
        }
    }
    Ok(())
}
