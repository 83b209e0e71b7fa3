//! The time loop: road and quarter cars stepped together with RK4 at a fixed step.
//!
//! Runs that share a road (same road kind, speed and seed: every parameter value and both
//! loads of a sweep) are stepped in lockstep, [`LANES`] at a time, as a structure of arrays.
//! The road is generated once per step for the whole batch, a block of [`BLOCK`] steps at a
//! time, and the block goes through three passes, each keeping its state in registers: the
//! RK4 kernel, which writes the signals of every step (see [`Model`] for its form), the ISO
//! 2631 Wk filter, and the running statistics. They are written in a lane-vector type
//! ([`lanes::V`]), compiled for several instruction sets and picked at run time
//! (`multiversion`). No allocation happens inside the loop. Floating-point results are the
//! same whichever FMA-capable instruction set runs: Rust never contracts `a*b+c` into an FMA
//! by itself, the kernel fuses explicitly where the selected instruction set has FMA, so
//! every x86-64-v3/v4 or NEON machine gives the same bits, and a machine without FMA differs
//! in the last bits only.

use multiversion::multiversion;

pub mod comfort;
mod lanes;

use lanes::V;

use crate::error::ParamError;
use crate::sim::comfort::WkFilter;
use std::sync::Arc;

use crate::road::{Road, RoadGen, RoadKind, RoadStep};
use crate::vehicle::{G, LinearCorner, Load, Suspension, Vehicle, non_negative, positive};

/// Runs stepped together in one batch.
pub const LANES: usize = 16;
/// Steps per block: road, signals and statistics are made a block at a time, and a block of
/// road and signals fits the first-level cache.
const BLOCK: usize = 64;
/// Beyond these a run counts as diverged (see [`RunStats::diverged`]).
pub const MAX_WORKSPACE_M: f64 = 100.0;
pub const MAX_ACCELERATION_M_S2: f64 = 1e5;
/// Minimum number of steps per period of the fastest mode.
pub const MIN_STEPS_PER_PERIOD: f64 = 20.0;

type L = [f64; LANES];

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

/// Why a simulation cannot start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    #[error(transparent)]
    Param(#[from] ParamError),
    #[error(
        "dt_s = {dt_s} s is too coarse for the {mode} mode at {mode_hz:.2} Hz \
         (stiffness {stiffness_n_per_mm:.1} N/mm, {load} load): use dt_s <= {max_dt_s:.2e} s, \
         at least {MIN_STEPS_PER_PERIOD} steps per period"
    )]
    StepTooCoarse {
        dt_s: f64,
        mode: &'static str,
        mode_hz: f64,
        max_dt_s: f64,
        stiffness_n_per_mm: f64,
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
    /// True when the run blew up: NaN or inf, or beyond [`MAX_WORKSPACE_M`] of suspension
    /// travel or [`MAX_ACCELERATION_M_S2`] of body acceleration. The statistics are then 0
    /// (the tables write nulls).
    pub diverged: bool,
}

/// Per-lane parameters, precomputed reciprocals.
struct Params {
    ks: L,
    ct: L,
    cc: L,
    inv_ms: L,
    inv_static_tire: L,
    inv_mu: f64,
    kt: f64,
    ctire: f64,
    /// The corner's elements, when it has any (docs/model.md §8): the corner kernel runs.
    corner: Option<CornerParams>,
}

/// Most ramps of one stop (one per segment of its table).
const MAX_RAMPS: usize = crate::vehicle::corner::MAX_STOP_POINTS - 1;

/// A stop as the kernel evaluates it: `F = Σ b_i·max(0, x − p_i)` with `x` the penetration.
#[derive(Clone, Copy, Default)]
struct Ramps {
    n: usize,
    /// `(p_i, b_i)`: segment start, m, and slope increment, N/m.
    r: [(f64, f64); MAX_RAMPS],
}

impl Ramps {
    fn of(stop: Option<&crate::vehicle::corner::Stop>) -> Self {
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
struct CornerParams {
    /// Bump-stop penetration `x_b = off_b − w`, `off_b = Δ − clearance`.
    off_b: L,
    /// Rebound-stop penetration `x_r = w − off_r`, `off_r = Δ + clearance`.
    off_r: L,
    bump: Ramps,
    rebound: Ramps,
    knee_t: f64,
    knee_c: f64,
    slope: f64,
    /// `W/mu` with lift-off, else +inf: `ft/mu = min(ft_lin/mu, W/mu)`.
    cap_mu: L,
    /// `W = (ms + mu)·g`, N, and its reciprocal.
    w: L,
    inv_w: L,
    lift_off: bool,
    bump_on: bool,
    rebound_on: bool,
}

#[derive(Default)]
struct State {
    /// Suspension travel `zs − zu` and its rate (see [`Model`]).
    w: L,
    vw: L,
    zu: L,
    vu: L,
    wk: [[L; 2]; 4],
}

#[derive(Default)]
struct Acc {
    acc2: L,
    ws2: L,
    tire2: L,
    ws_max: L,
    ws_min: L,
    acc_peak: L,
    tire_peak: L,
    off: L,
    aw2: L,
    aw4: L,
    aw_peak: L,
    /// Corner kernel only: steps in bump-stop and rebound-stop contact, their peak forces, the
    /// peak tire force, steps with the tire off the ground (tire force 0, with lift-off).
    bump_n: L,
    bump_peak: L,
    rebound_n: L,
    rebound_peak: L,
    tire_force_peak: L,
    airborne_n: L,
}

/// Samples of traced runs, one block at a time (already decimated).
#[derive(Debug, Default, Clone)]
pub struct TraceBlock {
    /// Time at each sample, s.
    pub t_s: Vec<f64>,
    /// Road displacement, m.
    pub road_m: Vec<f64>,
    /// Per traced run, in the order given.
    pub runs: Vec<RunTrace>,
}

/// Signals of one traced run over one block.
#[derive(Debug, Default, Clone)]
pub struct RunTrace {
    /// Sprung displacement from static equilibrium, m.
    pub sprung_m: Vec<f64>,
    /// Unsprung displacement from static equilibrium, m.
    pub unsprung_m: Vec<f64>,
    /// Sprung acceleration, m/s².
    pub sprung_acceleration_m_s2: Vec<f64>,
    /// Suspension deformation `zs − zu − Δ` (negative in compression), m.
    pub deformation_m: Vec<f64>,
    /// Tire dynamic load coefficient `(zu − zr)/Δt` (with lift-off `(W − F_tire)/W`), –.
    pub tire_load_coefficient: Vec<f64>,
    /// Corner kernel only (empty otherwise): bump-stop force (pushing the masses apart),
    /// rebound-stop force (pulling them together) and total tire force, N.
    pub bump_stop_force_n: Vec<f64>,
    pub rebound_stop_force_n: Vec<f64>,
    pub tire_force_n: Vec<f64>,
}

/// Signals the kernel writes per step and lane, signal-major within a step (so the stores
/// stay whole registers): suspension travel `zs − zu`, `zu`, sprung acceleration, tire load
/// coefficient. Statistics and traces are made from them.
const SIGNALS: usize = 4;
const SIG_W: usize = 0;
const SIG_ZU: usize = 1;
const SIG_ACC: usize = 2;
const SIG_TIRE: usize = 3;
/// One step of signals.
type Signals = [f64; SIGNALS * LANES];
/// The corner kernel's further signals per step and lane: bump-stop, rebound-stop and tire
/// force, N. A buffer of their own, so that the paper's kernel does not carry them.
const CORNER_SIGNALS: usize = 3;
const SIG_BUMP: usize = 0;
const SIG_REBOUND: usize = 1;
const SIG_TIRE_FORCE: usize = 2;
type CornerSignals = [f64; CORNER_SIGNALS * LANES];

/// The lane parameters of [`Params`] as registers, in the form the kernel needs them.
///
/// The kernel integrates the state `(w, vw, zu, vu)` with `w = zs − zu`, `vw = vs − vu`:
/// RK4 commutes with a linear change of variables, so this is the same integration as in
/// `(zs, vs, zu, vu)` (up to rounding), but the damper's switch and the spring read `w, vw`
/// directly, the sprung acceleration is never needed inside a step, and the road's part of
/// the tire force is one broadcast value per stage. About a quarter fewer operations.
struct Model {
    ks: V,
    ct: V,
    cc: V,
    /// `−1/ms`.
    neg_inv_ms: V,
    /// `−(1/ms + 1/mu)`: `d(vw)/dt = fs·kw + ft/mu`.
    kw: V,
    inv_mu: V,
    /// `kt/mu`, `ct/mu`.
    kt_mu: V,
    ctire_mu: V,
}

impl Model {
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

impl Model {
    /// The batch's parameters as lane vectors, for both kernels.
    #[inline(always)]
    fn of(p: &Params) -> Model {
        let sp = V::splat;
        Model {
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
fn rk4_sum<const FMA: bool>(dt6: V, x: V, [k1, k2, k3, k4]: [V; 4]) -> V {
    dt6.madd::<FMA>(
        k4,
        dt6.madd::<FMA>(V::splat(2.0).madd::<FMA>(k2 + k3, k1), x),
    )
}

#[inline(always)]
fn advance_impl<const FMA: bool>(
    p: &Params,
    s: &mut State,
    road: &[RoadStep],
    dt: f64,
    out: &mut [Signals],
) {
    let sp = V::splat;
    let (h, dt_, dt6) = (sp(0.5 * dt), sp(dt), sp(dt / 6.0));
    let (kt_mu, ctire_mu) = (p.kt * p.inv_mu, p.ctire * p.inv_mu);
    let m = Model::of(p);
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
struct CornerModel<'a> {
    off_b: V,
    off_r: V,
    neg_knee_c: V,
    knee_t: V,
    slope: V,
    cap_mu: V,
    bump: &'a Ramps,
    rebound: &'a Ramps,
}

/// `Σ b_i·max(0, x − p_i)`: a stop's force at penetration `x` (0 for `x ≤ 0`).
#[inline(always)]
fn stop_force<const FMA: bool>(x: V, r: &Ramps) -> V {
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
    fn suspension<const FMA: bool>(&self, m: &Model, w: V, vw: V) -> (V, V, V) {
        let c = vw.positive_then(m.ct, m.cc);
        let vc = vw.max(self.neg_knee_c).min(self.knee_t);
        let vd = self.slope.madd::<FMA>(vw - vc, vc);
        let fb = stop_force::<FMA>(self.off_b - w, self.bump);
        let fr = stop_force::<FMA>(w - self.off_r, self.rebound);
        (c.madd::<FMA>(vd, m.ks * w) + (fr - fb), fb, fr)
    }
    /// [`Model::accel`] with the tire force capped at `W` (lift-off; the cap is +inf without).
    #[inline(always)]
    fn accel<const FMA: bool>(&self, m: &Model, fs: V, zu: V, vu: V, road_mu: f64) -> (V, V) {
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
fn advance_corner_impl<const FMA: bool>(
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
    let m = Model::of(p);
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

/// The three passes over one block: RK4, the Wk filter, the statistics (after the warm-up).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn block_impl<const FMA: bool, const CORNER: bool>(
    p: &Params,
    s: &mut State,
    a: &mut Acc,
    wk: &WkFilter,
    road: &[RoadStep],
    out: &mut [Signals],
    out2: &mut [CornerSignals],
    dt: f64,
    stats: bool,
) {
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

#[allow(clippy::too_many_arguments)]
#[multiversion(targets(
    "x86_64+avx512f+avx512vl+avx512dq+avx2+avx+fma+sse4.2",
    "x86_64+avx2+avx+fma+sse4.2",
    "aarch64+neon"
))]
fn run_block(
    p: &Params,
    s: &mut State,
    a: &mut Acc,
    wk: &WkFilter,
    road: &[RoadStep],
    out: &mut [Signals],
    out2: &mut [CornerSignals],
    dt: f64,
    stats: bool,
) {
    // The element set is chosen per batch: the paper's model never runs the corner's code.
    // Known when this instruction-set version is compiled: no lookup per block.
    let fma = const { multiversion::target::selected_target!().supports_feature_str("fma") };
    match (fma, p.corner.is_some()) {
        (true, false) => block_impl::<true, false>(p, s, a, wk, road, out, out2, dt, stats),
        (false, false) => block_impl::<false, false>(p, s, a, wk, road, out, out2, dt, stats),
        (true, true) => block_impl::<true, true>(p, s, a, wk, road, out, out2, dt, stats),
        (false, true) => block_impl::<false, true>(p, s, a, wk, road, out, out2, dt, stats),
    }
}

/// A road realisation recorded once, step by step, and replayed by any number of batches: the
/// values its generator gives every batch, so the same bits, made once instead of once per
/// batch (a stage or map with many points has many batches on each road).
pub struct RoadTape {
    steps: Vec<RoadStep>,
    dt: f64,
}

impl RoadTape {
    /// The whole road of a run at `speed_m_s` and `seed`, as [`simulate`] generates it.
    pub fn record(road: impl Into<Road>, speed_m_s: f64, seed: u64, cfg: &SimConfig) -> Self {
        let mut g = RoadGen::new(road, speed_m_s, cfg.dt_s, seed);
        let mut steps = vec![RoadStep::default(); cfg.steps() as usize];
        for block in steps.chunks_mut(BLOCK) {
            g.fill(block);
        }
        RoadTape { steps, dt: g.dt() }
    }
}

/// Where a batch takes its road from: a generator, or a tape and the next step on it.
enum Feed {
    Gen(Box<RoadGen>),
    Tape(Arc<RoadTape>, usize),
}

impl From<RoadGen> for Feed {
    fn from(g: RoadGen) -> Self {
        Feed::Gen(Box::new(g))
    }
}

impl Feed {
    fn dt(&self) -> f64 {
        match self {
            Feed::Gen(g) => g.dt(),
            Feed::Tape(t, _) => t.dt,
        }
    }

    fn fill(&mut self, out: &mut [RoadStep]) {
        match self {
            Feed::Gen(g) => g.fill(out),
            Feed::Tape(t, at) => {
                out.copy_from_slice(&t.steps[*at..*at + out.len()]);
                *at += out.len();
            }
        }
    }
}

/// Like [`simulate`], on a recorded road (the same bits).
pub fn simulate_on(
    vehicle: &Vehicle,
    runs: &[RunSpec],
    tape: &Arc<RoadTape>,
    cfg: &SimConfig,
) -> Vec<RunStats> {
    assert_eq!(
        tape.steps.len() as u64,
        cfg.steps(),
        "the tape holds the run's steps"
    );
    runs.chunks(LANES)
        .flat_map(|batch| {
            let mut b = Batch::new(
                vehicle,
                batch,
                Feed::Tape(Arc::clone(tape), 0),
                cfg.steps(),
                cfg.warmup_steps(),
            );
            while b.next_block(cfg.steps()).is_some() {}
            b.finish()
        })
        .collect()
}

/// One batch being stepped: its parameters, state and statistics, its road, and the buffers
/// of one block.
struct Batch {
    p: Params,
    static_defl: L,
    n_runs: usize,
    s: State,
    a: Acc,
    wk: WkFilter,
    road: Feed,
    dt: f64,
    steps: u64,
    warm: u64,
    /// Steps done.
    k: u64,
    buf: [RoadStep; BLOCK],
    sig: [Signals; BLOCK],
    sig2: [CornerSignals; BLOCK],
}

impl Batch {
    fn new(
        vehicle: &Vehicle,
        runs: &[RunSpec],
        road: impl Into<Feed>,
        steps: u64,
        warm: u64,
    ) -> Self {
        let road = road.into();
        let (p, static_defl, n_runs) = params(vehicle, runs);
        let dt = road.dt();
        Batch {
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
            buf: [RoadStep::default(); BLOCK],
            sig: [[0.0; SIGNALS * LANES]; BLOCK],
            sig2: [[0.0; CORNER_SIGNALS * LANES]; BLOCK],
        }
    }

    /// Steps the next block (road, RK4, Wk, statistics after the warm-up), ending at step `end`
    /// at the latest and never straddling the end of the warm-up. Returns the index of the
    /// block's first step with its road and signals, or `None` at `end`.
    fn next_block(&mut self, end: u64) -> Option<(u64, &[RoadStep], &[Signals], &[CornerSignals])> {
        let start = self.k;
        if start >= end {
            return None;
        }
        let limit = if start < self.warm {
            self.warm.min(end)
        } else {
            end
        };
        let n = ((limit - start) as usize).min(BLOCK);
        let (road, sig, sig2) = (&mut self.buf[..n], &mut self.sig[..n], &mut self.sig2[..n]);
        self.road.fill(road);
        run_block(
            &self.p,
            &mut self.s,
            &mut self.a,
            &self.wk,
            road,
            sig,
            sig2,
            self.dt,
            start >= self.warm,
        );
        self.k += n as u64;
        Some((start, &self.buf[..n], &self.sig[..n], &self.sig2[..n]))
    }

    /// The statistics of each run, after the last step.
    fn finish(&self) -> Vec<RunStats> {
        finish(
            &self.a,
            &self.static_defl,
            self.p.corner.as_ref(),
            self.n_runs,
            self.steps - self.warm,
            self.dt,
        )
    }
}

fn params(vehicle: &Vehicle, runs: &[RunSpec]) -> (Params, L, usize) {
    assert!(
        !runs.is_empty() && runs.len() <= LANES,
        "a batch holds 1..={LANES} runs"
    );
    // Unused lanes repeat the last run; their results are dropped.
    let lane = |i: usize| runs[i.min(runs.len() - 1)];
    let f = |g: &dyn Fn(&RunSpec) -> f64| std::array::from_fn::<f64, LANES, _>(|i| g(&lane(i)));
    let mu = vehicle.unsprung_mass_kg;
    let ms = |r: &RunSpec| vehicle.sprung_mass_kg(r.load);
    let ks = |r: &RunSpec| vehicle.stiffness_at(r.suspension.stiffness_n_per_m, r.load);
    let static_defl = f(&|r| ms(r) * G / ks(r));
    let corner = &vehicle.corner;
    let corner_params = corner.nonlinear().then(|| {
        let inf = f64::INFINITY;
        let knee = corner.damper.map_or((inf, inf, 0.0), |d| {
            (
                d.tension_knee_m_s,
                d.compression_knee_m_s,
                d.slope_after_knee,
            )
        });
        let big_w = f(&|r| vehicle.static_tire_load_n(r.load));
        CornerParams {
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

fn finish(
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

/// Simulates any number of runs on one road realisation (`LANES` at a time) and returns
/// their statistics in order. Call [`check`] first.
pub fn simulate(
    vehicle: &Vehicle,
    runs: &[RunSpec],
    road: impl Into<Road>,
    speed_m_s: f64,
    seed: u64,
    cfg: &SimConfig,
) -> Vec<RunStats> {
    simulate_road(vehicle, runs, &road.into(), speed_m_s, seed, cfg)
}

/// [`simulate`] proper: not generic, so that it is compiled once, here, whoever calls it.
fn simulate_road(
    vehicle: &Vehicle,
    runs: &[RunSpec],
    road: &Road,
    speed_m_s: f64,
    seed: u64,
    cfg: &SimConfig,
) -> Vec<RunStats> {
    runs.chunks(LANES)
        .flat_map(|batch| simulate_batch_road(vehicle, batch, road, speed_m_s, seed, cfg, 0))
        .collect()
}

/// Like [`simulate`] for at most [`LANES`] runs, with the road refined `refine` times
/// (see [`RoadGen::with_refinement`]): `cfg.dt_s` is the base step, the integration step is
/// `dt / 2^refine`.
pub fn simulate_batch(
    vehicle: &Vehicle,
    runs: &[RunSpec],
    road: impl Into<Road>,
    speed_m_s: f64,
    seed: u64,
    cfg: &SimConfig,
    refine: u32,
) -> Vec<RunStats> {
    simulate_batch_road(vehicle, runs, &road.into(), speed_m_s, seed, cfg, refine)
}

fn simulate_batch_road(
    vehicle: &Vehicle,
    runs: &[RunSpec],
    road: &Road,
    speed_m_s: f64,
    seed: u64,
    cfg: &SimConfig,
    refine: u32,
) -> Vec<RunStats> {
    let road = RoadGen::with_refinement(road, speed_m_s, cfg.dt_s, seed, refine);
    let scale = 1u64 << refine;
    let steps = cfg.steps() * scale;
    let mut batch = Batch::new(vehicle, runs, road, steps, cfg.warmup_steps() * scale);
    while batch.next_block(steps).is_some() {}
    batch.finish()
}

/// Simulates at most [`LANES`] runs and hands their time series to `sink` block by block,
/// keeping every `decimate`-th sample. Statistics are identical to [`simulate`]'s.
#[allow(clippy::too_many_arguments)]
pub fn simulate_traced(
    vehicle: &Vehicle,
    runs: &[RunSpec],
    road: impl Into<Road>,
    speed_m_s: f64,
    seed: u64,
    cfg: &SimConfig,
    decimate: usize,
    sink: impl FnMut(&TraceBlock) -> anyhow::Result<()>,
) -> anyhow::Result<Vec<RunStats>> {
    let all: Vec<usize> = (0..runs.len()).collect();
    traced(
        vehicle, runs, road, speed_m_s, seed, cfg, decimate, None, &all, sink,
    )
}

/// Like [`simulate_traced`], with time series of the runs at positions `lanes` of `runs` only
/// (in that order); the statistics are still those of every run.
#[allow(clippy::too_many_arguments)]
pub fn simulate_traced_lanes(
    vehicle: &Vehicle,
    runs: &[RunSpec],
    road: impl Into<Road>,
    speed_m_s: f64,
    seed: u64,
    cfg: &SimConfig,
    decimate: usize,
    lanes: &[usize],
    sink: impl FnMut(&TraceBlock) -> anyhow::Result<()>,
) -> anyhow::Result<Vec<RunStats>> {
    assert!(
        lanes.iter().all(|&l| l < runs.len()),
        "traced lanes are runs of the batch"
    );
    traced(
        vehicle, runs, road, speed_m_s, seed, cfg, decimate, None, lanes, sink,
    )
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

/// Free decay on a flat road from `initial` (every run starts there), traced like
/// [`simulate_traced`]: what the modal eigenvalues predict.
pub fn free_decay(
    vehicle: &Vehicle,
    runs: &[RunSpec],
    initial: InitialState,
    cfg: &SimConfig,
    decimate: usize,
    sink: impl FnMut(&TraceBlock) -> anyhow::Result<()>,
) -> anyhow::Result<Vec<RunStats>> {
    let flat = RoadKind::Sine {
        amplitude_m: 0.0,
        wavelength_m: 1.0,
    };
    let all: Vec<usize> = (0..runs.len()).collect();
    traced(
        vehicle,
        runs,
        flat,
        1.0,
        0,
        cfg,
        decimate,
        Some(initial),
        &all,
        sink,
    )
}

#[allow(clippy::too_many_arguments)]
fn traced(
    vehicle: &Vehicle,
    runs: &[RunSpec],
    road: impl Into<Road>,
    speed_m_s: f64,
    seed: u64,
    cfg: &SimConfig,
    decimate: usize,
    initial: Option<InitialState>,
    lanes: &[usize],
    mut sink: impl FnMut(&TraceBlock) -> anyhow::Result<()>,
) -> anyhow::Result<Vec<RunStats>> {
    let decimate = decimate.max(1);
    let steps = cfg.steps();
    let road = RoadGen::new(road, speed_m_s, cfg.dt_s, seed);
    let mut batch = Batch::new(vehicle, runs, road, steps, cfg.warmup_steps());
    if let Some(x) = initial {
        batch.s.w = [x.sprung_m - x.unsprung_m; LANES];
        batch.s.vw = [x.sprung_m_s - x.unsprung_m_s; LANES];
        batch.s.zu = [x.unsprung_m; LANES];
        batch.s.vu = [x.unsprung_m_s; LANES];
    }
    let (static_defl, dt) = (batch.static_defl, batch.dt);
    // Steps handed to the sink at a time.
    let chunk = 64 * BLOCK as u64;
    let mut out = TraceBlock {
        runs: vec![RunTrace::default(); lanes.len()],
        ..Default::default()
    };
    while batch.k < steps {
        out.t_s.clear();
        out.road_m.clear();
        out.runs.iter_mut().for_each(|r| {
            r.sprung_m.clear();
            r.unsprung_m.clear();
            r.sprung_acceleration_m_s2.clear();
            r.deformation_m.clear();
            r.tire_load_coefficient.clear();
            r.bump_stop_force_n.clear();
            r.rebound_stop_force_n.clear();
            r.tire_force_n.clear();
        });
        let end = (batch.k + chunk).min(steps);
        let corner = batch.p.corner.is_some();
        while let Some((start, road, signals, signals2)) = batch.next_block(end) {
            for (j, ((step_sig, step_sig2), r)) in
                signals.iter().zip(signals2).zip(road).enumerate()
            {
                let step = start + j as u64 + 1;
                if !step.is_multiple_of(decimate as u64) {
                    continue;
                }
                out.t_s.push(step as f64 * dt);
                out.road_m.push(r.z_end);
                for (&i, run) in lanes.iter().zip(out.runs.iter_mut()) {
                    let at = |signal: usize| step_sig[signal * LANES + i];
                    let (w, zu) = (at(SIG_W), at(SIG_ZU));
                    run.sprung_m.push(w + zu);
                    run.unsprung_m.push(zu);
                    run.sprung_acceleration_m_s2.push(at(SIG_ACC));
                    run.deformation_m.push(w - static_defl[i]);
                    run.tire_load_coefficient.push(at(SIG_TIRE));
                    if corner {
                        let at2 = |signal: usize| step_sig2[signal * LANES + i];
                        run.bump_stop_force_n.push(at2(SIG_BUMP));
                        run.rebound_stop_force_n.push(at2(SIG_REBOUND));
                        run.tire_force_n.push(at2(SIG_TIRE_FORCE));
                    }
                }
            }
        }
        if !out.t_s.is_empty() {
            sink(&out)?;
        }
    }
    Ok(batch.finish())
}
