//! The time loop: road and quarter cars stepped together with RK4 at a fixed step.
//!
//! Runs that share a road (same road kind, speed and seed: every parameter value and both
//! loads of a sweep) are stepped in lockstep, [`LANES`] at a time, as a structure of arrays.
//! The road is generated once per step for the whole batch, a block of [`BLOCK`] steps at a
//! time, and the block goes through three passes, each keeping its state in registers: the
//! RK4 kernel, which writes the signals of every step (see `kernel::LaneParams` for its form), the ISO
//! 2631 Wk filter, and the running statistics. They are written in a lane-vector type
//! ([`lanes::V`]), compiled for several instruction sets and picked at run time ([`isa`]),
//! each stepping the batch in slices as wide as its registers hold. No allocation happens
//! inside the loop. Floating-point results are the same whichever path runs: Rust never
//! contracts `a*b+c` into an FMA by itself, and the kernel fuses every multiply-add
//! explicitly, in hardware where there is an FMA and in the C library's `fma` where not.

mod batch;
pub mod comfort;
pub mod isa;
mod kernel;
mod lanes;
mod passes;
mod tape;
mod trace;
pub mod two_axle;

use std::sync::Arc;

use batch::Batch;
use tape::Feed;
pub use tape::RoadTape;
pub use trace::{RunTrace, TraceBlock};

use crate::error::ParamError;
use crate::road::{Road, RoadGen, RoadKind};
use crate::vehicle::{LinearCorner, Load, Suspension, Vehicle, non_negative, positive};

/// Runs stepped together in one batch.
pub const LANES: usize = 16;
/// Steps per block: road, signals and statistics are made a block at a time, and a block of
/// road and signals fits the first-level cache.
const BLOCK: usize = 64;
/// Batches on one road stepped in step by [`Sim::stats`], the road made once for them: each
/// batch's block buffers stay in the second-level cache beside the others'.
pub const IN_STEP: usize = 4;
/// Beyond these a run counts as diverged (see [`RunStats::diverged`]).
pub const MAX_WORKSPACE_M: f64 = 100.0;
pub const MAX_ACCELERATION_M_S2: f64 = 1e5;
/// Minimum number of steps per period of the fastest mode.
pub const MIN_STEPS_PER_PERIOD: f64 = 20.0;

/// One value per lane.
type L = [f64; LANES];

/// The range histogram of one counted force of one run (docs/model.md §11.4).
#[derive(Debug, Clone, PartialEq)]
pub struct ForceSpectrum {
    pub signal: crate::damage::Signal,
    /// In N.
    pub spectrum: crate::damage::Spectrum,
    /// The distance counted, km.
    pub km: f64,
}

/// What [`Sim::count_damage`] counts: the rainflow cycles of the suspension and the tire
/// force on every step after the warm-up, weighed as pseudo-damage `Σ n·(ΔF/1 kN)^m`
/// (docs/model.md §11), per km of the counted distance at `speed_m_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DamageCount {
    /// The S–N slope `m`.
    pub exponent: f64,
    pub suspension_force: bool,
    pub tire_force: bool,
    /// The speed the counted distance is driven at, m/s.
    pub speed_m_s: f64,
}

/// One run: a design at a load.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunSpec {
    pub suspension: Suspension,
    pub load: Load,
}

/// Fixed-step settings shared by every run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// Integration step, s (default 0.001).
    pub dt_s: f64,
    /// Simulated time, s.
    pub duration_s: f64,
    /// Initial time excluded from RMS values and extremes, s (default 0).
    pub warmup_s: f64,
}

impl SimConfig {
    pub fn steps(&self) -> u64 {
        (self.duration_s / self.dt_s).round() as u64
    }
    fn warmup_steps(&self) -> u64 {
        (self.warmup_s / self.dt_s).round() as u64
    }
    /// Steps after the warm-up: those the RMS values and extremes are taken over.
    pub fn measured_steps(&self) -> u64 {
        self.steps().saturating_sub(self.warmup_steps())
    }
    pub fn validate(&self) -> Result<(), ParamError> {
        positive("dt_s", self.dt_s)?;
        positive("duration_s", self.duration_s)?;
        non_negative("warmup_s", self.warmup_s)?;
        if self.warmup_s >= self.duration_s {
            return Err(ParamError::new(
                "warmup_s",
                self.warmup_s,
                format!("less than duration_s = {}", self.duration_s),
            ));
        }
        if self.steps() < 2 {
            return Err(ParamError::new(
                "duration_s",
                self.duration_s,
                format!("at least two steps of dt_s = {}", self.dt_s),
            ));
        }
        Ok(())
    }
}

/// A mode's frequency or a damping coefficient in words: two decimals, or an exponent where
/// absurd coefficients make it too large to read in fixed notation.
fn readable(v: &f64) -> String {
    if v.abs() < 1e6 {
        format!("{v:.2}")
    } else {
        format!("{v:.3e}")
    }
}

/// Why a simulation cannot start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    #[error(transparent)]
    Param(#[from] ParamError),
    #[error(
        "dt_s = {dt_s} s is too coarse for the {mode} mode at {at} Hz \
         (stiffness {stiffness_n_per_mm:.1} N/mm, damping {c} N·s/mm, {load} load): use \
         dt_s <= {max_dt_s:.2e} s, at least {MIN_STEPS_PER_PERIOD} steps per period",
        at = readable(.mode_hz),
        c = readable(.damping_ns_per_mm)
    )]
    StepTooCoarse {
        dt_s: f64,
        mode: &'static str,
        mode_hz: f64,
        max_dt_s: f64,
        /// The stiffness and damping of the part that sets the mode (a corner's spring and
        /// the damper branch checked, or the seat's).
        stiffness_n_per_mm: f64,
        damping_ns_per_mm: f64,
        load: &'static str,
    },
}

/// Checks the parameters of every run and that `dt` resolves the fastest mode (the
/// wheel-hop mode, or an overdamped root) of every damper branch.
pub fn check(
    vehicle: &Vehicle,
    runs: &[RunSpec],
    speed_m_s: f64,
    cfg: &SimConfig,
) -> Result<(), SimError> {
    vehicle.validate()?;
    cfg.validate()?;
    positive("speed", speed_m_s)?;
    // A stop in contact adds its slope to the spring: the steepest one sets the fastest mode.
    let stop_slope = [vehicle.corner.bump_stop, vehicle.corner.rebound_stop]
        .iter()
        .flatten()
        .map(|s| s.max_slope())
        .fold(0.0, f64::max);
    for r in runs {
        r.suspension.validate()?;
        for c in [
            r.suspension.tension_damping_ns_per_m,
            r.suspension.compression_damping_ns_per_m,
        ] {
            let mut lin = LinearCorner::new(
                vehicle,
                &Suspension::symmetric(r.suspension.stiffness_n_per_m, c),
                r.load,
            );
            if let Some((k, c)) = vehicle.steepest_rates(r.suspension.stiffness_n_per_m, c) {
                (lin.ks, lin.cs) = (k, c);
            }
            lin.ks += stop_slope;
            // A bounded Schur iteration: absurd inputs must end in an error, never a hang.
            let m = lin.state_matrix();
            let fastest = nalgebra::linalg::Schur::try_new(m, f64::EPSILON, 10_000)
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
                        r.suspension.stiffness_n_per_m,
                        "a corner whose modes can be computed",
                    )
                })?;
            let max_dt = std::f64::consts::TAU / (MIN_STEPS_PER_PERIOD * fastest);
            if !(cfg.dt_s <= max_dt) {
                let modes = lin.modes();
                let hop = modes
                    .wheel_hop
                    .frequency_hz
                    .max(fastest / std::f64::consts::TAU);
                return Err(SimError::StepTooCoarse {
                    dt_s: cfg.dt_s,
                    mode: "wheel-hop",
                    mode_hz: hop,
                    max_dt_s: max_dt,
                    stiffness_n_per_mm: r.suspension.stiffness_n_per_m / 1000.0,
                    damping_ns_per_mm: c / 1000.0,
                    load: r.load.as_str(),
                });
            }
        }
    }
    Ok(())
}

/// Statistics of one run, SI units. Extremes and RMS values exclude the warm-up.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct RunStats {
    /// RMS sprung acceleration, m/s².
    pub rms_sprung_acceleration_m_s2: f64,
    /// RMS suspension workspace `zs − zu` (static offset disregarded), m.
    pub rms_workspace_m: f64,
    /// RMS tire dynamic load coefficient `(zu − zr)/Δt`, –.
    pub rms_tire_load_coefficient: f64,
    /// max over time of `zs − zu`, m.
    pub max_workspace_m: f64,
    /// min over time of `zs − zu`, m.
    pub min_workspace_m: f64,
    /// Static suspension deflection `ms·g/ks`, m.
    pub static_deflection_m: f64,
    /// max |sprung acceleration|, m/s².
    pub peak_sprung_acceleration_m_s2: f64,
    /// max |tire dynamic load coefficient|, –.
    pub peak_tire_load_coefficient: f64,
    /// Time with the tire load coefficient above 1 (tire off the ground), s.
    pub time_off_ground_s: f64,
    /// ISO 2631-1 Wk-weighted RMS acceleration, m/s².
    pub weighted_rms_m_s2: f64,
    /// Vibration dose value of the weighted acceleration, m/s^1.75.
    pub vdv_m_s175: f64,
    /// Crest factor of the weighted acceleration (peak / RMS), –.
    pub crest_factor: f64,
    /// Time in bump-stop contact, s (`None`: the corner has no bump stop).
    pub bump_stop_contact_s: Option<f64>,
    /// Peak bump-stop force, N (`None`: no bump stop).
    pub peak_bump_stop_force_n: Option<f64>,
    /// Time in rebound-stop contact, s (`None`: no rebound stop).
    pub rebound_stop_contact_s: Option<f64>,
    /// Peak rebound-stop force, N (`None`: no rebound stop).
    pub peak_rebound_stop_force_n: Option<f64>,
    /// Peak total tire force `W − ft`, N (`None`: the paper's model, where it is not recorded).
    pub peak_tire_force_n: Option<f64>,
    /// Pseudo-damage per km of the suspension force's rainflow cycles (`None`: not counted).
    pub suspension_damage_per_km: Option<f64>,
    /// Pseudo-damage per km of the tire force's rainflow cycles (`None`: not counted).
    pub tire_damage_per_km: Option<f64>,
    /// True when the run blew up: NaN or inf, or beyond [`MAX_WORKSPACE_M`] of suspension
    /// travel or [`MAX_ACCELERATION_M_S2`] of body acceleration. The statistics are then 0
    /// (the tables write nulls).
    pub diverged: bool,
}

/// Initial state of a free-decay run, from static equilibrium.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct InitialState {
    /// Sprung displacement, m.
    pub sprung_m: f64,
    /// Sprung velocity, m/s.
    pub sprung_m_s: f64,
    /// Unsprung displacement, m.
    pub unsprung_m: f64,
    /// Unsprung velocity, m/s.
    pub unsprung_m_s: f64,
}

/// Where a simulation's road comes from.
#[derive(Clone)]
enum Source {
    /// Generated as the batch steps: the road at a speed and seed, with `2^refine` steps per
    /// step of the configuration (see [`RoadGen::with_refinement`]).
    Road {
        road: Road,
        speed_m_s: f64,
        seed: u64,
        refine: u32,
    },
    /// Replayed from a recording of the same generator (the same bits).
    Tape(Arc<RoadTape>),
}

/// One simulation: runs of a vehicle stepped together on one road realisation, the one
/// entry point of the time loop. The road is set by [`Sim::road`] or [`Sim::tape`] (flat
/// until then), the result asked by [`Sim::stats`] or [`Sim::trace`]:
///
/// ```text
/// let stats = Sim::new(&vehicle, &runs, &cfg).road(road, speed_m_s, seed).stats();
/// ```
///
/// Call [`check`] first.
#[derive(Clone)]
pub struct Sim<'a> {
    vehicle: &'a Vehicle,
    runs: &'a [RunSpec],
    cfg: SimConfig,
    source: Source,
    initial: Option<InitialState>,
    damage: Option<DamageCount>,
}

impl<'a> Sim<'a> {
    /// `runs` of `vehicle` with the step and duration of `cfg`, on a flat road.
    pub fn new(vehicle: &'a Vehicle, runs: &'a [RunSpec], cfg: &SimConfig) -> Self {
        let flat = RoadKind::Sine {
            amplitude_m: 0.0,
            wavelength_m: 1.0,
        };
        Sim {
            vehicle,
            runs,
            cfg: *cfg,
            source: Source::Road {
                road: flat.into(),
                speed_m_s: 1.0,
                seed: 0,
                refine: 0,
            },
            initial: None,
            damage: None,
        }
    }

    /// Also counts the load cycles `damage` asks for (nothing with `None`). The corner kernel
    /// then runs, whose arithmetic is the paper's where the corner has no elements.
    pub fn count_damage(mut self, damage: Option<DamageCount>) -> Self {
        self.damage = damage;
        self
    }

    /// On `road` at `speed_m_s`, realisation `seed`.
    pub fn road(mut self, road: impl Into<Road>, speed_m_s: f64, seed: u64) -> Self {
        self.source = Source::Road {
            road: road.into(),
            speed_m_s,
            seed,
            refine: 0,
        };
        self
    }

    /// On a recorded road (the same bits as the road it recorded).
    pub fn tape(mut self, tape: &Arc<RoadTape>) -> Self {
        assert_eq!(
            tape.steps() as u64,
            self.cfg.steps(),
            "the tape holds the run's steps"
        );
        self.source = Source::Tape(Arc::clone(tape));
        self
    }

    /// The same road realisation refined `refine` times (see [`RoadGen::with_refinement`]):
    /// `cfg.dt_s` stays the base step, the integration step is `dt / 2^refine`.
    pub fn refine(mut self, by: u32) -> Self {
        match &mut self.source {
            Source::Road { refine, .. } => *refine = by,
            Source::Tape(_) => panic!("a tape is recorded at its own step"),
        }
        self
    }

    /// Every run starts from `initial` instead of static equilibrium (free decay).
    pub fn from_state(mut self, initial: InitialState) -> Self {
        self.initial = Some(initial);
        self
    }

    /// The statistics of every run, in order, [`LANES`] runs at a time, up to
    /// [`IN_STEP`] batches in step on the road made once for them ([`batch::next_blocks`]).
    pub fn stats(&self) -> Vec<RunStats> {
        let mut out = Vec::with_capacity(self.runs.len());
        for group in self.runs.chunks(LANES * IN_STEP) {
            let mut parts = group.chunks(LANES);
            let lead = self.batch(parts.next().expect("a group has runs"), None);
            let mut batches: Vec<Batch> = parts.map(|runs| self.batch(runs, Some(&lead))).collect();
            batches.insert(0, lead);
            let steps = batches[0].steps;
            while batch::next_blocks(&mut batches, steps) {}
            out.extend(batches.iter_mut().flat_map(Batch::finish));
        }
        out
    }

    /// Steps at most [`LANES`] runs and hands their time series to `sink` block by block,
    /// every `decimate`-th sample. The statistics are those of [`Sim::stats`].
    pub fn trace(
        &self,
        decimate: usize,
        sink: impl FnMut(&TraceBlock) -> anyhow::Result<()>,
    ) -> anyhow::Result<Vec<RunStats>> {
        let all: Vec<usize> = (0..self.runs.len()).collect();
        trace::traced(self, decimate, &all, sink)
    }

    /// [`Sim::trace`] with the time series of the runs at positions `lanes` only (in that
    /// order); the statistics are still those of every run.
    pub fn trace_lanes(
        &self,
        decimate: usize,
        lanes: &[usize],
        sink: impl FnMut(&TraceBlock) -> anyhow::Result<()>,
    ) -> anyhow::Result<Vec<RunStats>> {
        trace::traced(self, decimate, lanes, sink)
    }

    /// A batch of `runs` (at most [`LANES`]) on this simulation's road; `behind` a batch on
    /// the same road, it steps on that batch's road at its step ([`batch::next_blocks`]).
    fn batch(&self, runs: &[RunSpec], behind: Option<&Batch>) -> Batch {
        let scale: u64 = match &self.source {
            Source::Road { refine, .. } => 1 << refine,
            Source::Tape(_) => 1,
        };
        let feed: Feed = match (&self.source, behind) {
            (_, Some(lead)) => Feed::Led(lead.dt),
            (
                Source::Road {
                    road,
                    speed_m_s,
                    seed,
                    refine,
                },
                None,
            ) => RoadGen::with_refinement(road, *speed_m_s, self.cfg.dt_s, *seed, *refine).into(),
            (Source::Tape(tape), None) => Feed::Tape(Arc::clone(tape), 0),
        };
        let steps = self.cfg.steps() * scale;
        let warm = self.cfg.warmup_steps() * scale;
        let mut batch = Batch::new(self.vehicle, runs, feed, steps, warm, self.damage);
        if let Some(x) = self.initial {
            batch.start_from(x);
        }
        batch
    }
}
