//! The time loop: road and quarter cars stepped together with RK4 at a fixed step.
//!
//! Runs that share a road (same road kind, speed and seed: every parameter value and both
//! loads of a sweep) are stepped in lockstep, [`LANES`] at a time, as a structure of arrays.
//! The road is generated once per step for the whole batch; the per-lane body is straight-line
//! code the compiler vectorises, compiled for several instruction sets and picked at run time
//! (`multiversion`). No allocation happens inside the loop. Floating-point results are the
//! same whichever FMA-capable instruction set runs (Rust never contracts `a*b+c` into an FMA by itself; the kernel fuses explicitly where
//! the selected instruction set has FMA, so every x86-64-v3/v4 or NEON machine gives the same
//! bits, and a machine without FMA differs in the last bits only).

use multiversion::multiversion;

use crate::comfort::WkFilter;
use crate::error::ParamError;
use crate::road::{RoadGen, RoadKind, RoadStep};
use crate::vehicle::{G, LinearCorner, Load, Suspension, Vehicle, non_negative, positive};

/// Runs stepped together in one batch.
pub const LANES: usize = 16;
/// Steps of road generated ahead per block (fits the first-level cache).
const BLOCK: usize = 256;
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
            return Err(ParamError::new("warmup_s", self.warmup_s, format!("less than duration_s = {}", self.duration_s)));
        }
        if self.steps() < 2 {
            return Err(ParamError::new("duration_s", self.duration_s, format!("at least two steps of dt_s = {}", self.dt_s)));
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
    StepTooCoarse { dt_s: f64, mode: &'static str, mode_hz: f64, max_dt_s: f64, stiffness_n_per_mm: f64, load: &'static str },
}

/// Checks the parameters of every run and that `dt` resolves the fastest mode (the
/// wheel-hop mode, or an overdamped root) of every damper branch.
pub fn check(vehicle: &Vehicle, runs: &[RunSpec], speed_m_s: f64, cfg: &SimConfig) -> Result<(), SimError> {
    vehicle.validate()?;
    cfg.validate()?;
    positive("speed", speed_m_s)?;
    for r in runs {
        r.suspension.validate()?;
        for c in [r.suspension.tension_damping_ns_per_m, r.suspension.compression_damping_ns_per_m] {
            let lin = LinearCorner::new(vehicle, &Suspension::symmetric(r.suspension.stiffness_n_per_m, c), r.load);
            // A bounded Schur iteration: absurd inputs must end in an error, never a hang.
            let m = lin.state_matrix();
            let fastest = nalgebra::linalg::Schur::try_new(m, f64::EPSILON, 10_000)
                .map(|s| s.complex_eigenvalues().iter().map(|l| l.norm()).fold(0.0, f64::max))
                .filter(|f| f.is_finite())
                .ok_or_else(|| ParamError::new("stiffness", r.suspension.stiffness_n_per_m, "a corner whose modes can be computed"))?;
            let max_dt = std::f64::consts::TAU / (MIN_STEPS_PER_PERIOD * fastest);
            if !(cfg.dt_s <= max_dt) {
                let modes = lin.modes();
                let hop = modes.wheel_hop.frequency_hz.max(fastest / std::f64::consts::TAU);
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
}

#[derive(Default)]
struct State {
    zs: L,
    vs: L,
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
    /// Tire dynamic load coefficient `(zu − zr)/Δt`, –.
    pub tire_load_coefficient: Vec<f64>,
}

/// Trace buffer: values per step per lane, filled by the traced kernel.
const TRACE_SIGNALS: usize = 4; // zs, zu, acc, tire (deformation derives from zs, zu)

/// `a·b + c`, fused where the instruction set has FMA (then one rounding instead of two).
#[inline(always)]
fn madd<const FMA: bool>(a: f64, b: f64, c: f64) -> f64 {
    if FMA { a.mul_add(b, c) } else { a * b + c }
}

#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn advance_impl<const TRACE: bool, const FMA: bool>(
    p: &Params,
    s: &mut State,
    a: &mut Acc,
    wk: &WkFilter,
    road: &[RoadStep],
    dt: f64,
    accumulate: bool,
    trace: &mut [f64],
) {
    let h = 0.5 * dt;
    let dt6 = dt / 6.0;
    let [w0, w1, w2, w3] = wk.sections;
    let mut none = [0.0; TRACE_SIGNALS * LANES];
    for (k, r) in road.iter().enumerate() {
        let tr: &mut [f64; TRACE_SIGNALS * LANES] = if TRACE {
            (&mut trace[k * TRACE_SIGNALS * LANES..(k + 1) * TRACE_SIGNALS * LANES]).try_into().expect("trace block size")
        } else {
            &mut none
        };
        for i in 0..LANES {
            let (ks, ct, cc, ims) = (p.ks[i], p.ct[i], p.cc[i], p.inv_ms[i]);
            let (imu, kt, ctr) = (p.inv_mu, p.kt, p.ctire);
            let m = madd::<FMA>;
            let deriv = |zs: f64, vs: f64, zu: f64, vu: f64, zr: f64, zrd: f64| {
                let v = vs - vu;
                let c = if v > 0.0 { ct } else { cc };
                let fs = m(ks, zs - zu, c * v);
                let ft = m(kt, zu - zr, ctr * (vu - zrd));
                (-fs * ims, (fs - ft) * imu)
            };
            let (zs, vs, zu, vu) = (s.zs[i], s.vs[i], s.zu[i], s.vu[i]);
            let (as1, au1) = deriv(zs, vs, zu, vu, r.z[0], r.zd[0]);
            let (zs2, vs2, zu2, vu2) = (m(h, vs, zs), m(h, as1, vs), m(h, vu, zu), m(h, au1, vu));
            let (as2, au2) = deriv(zs2, vs2, zu2, vu2, r.z[1], r.zd[1]);
            let (zs3, vs3, zu3, vu3) = (m(h, vs2, zs), m(h, as2, vs), m(h, vu2, zu), m(h, au2, vu));
            let (as3, au3) = deriv(zs3, vs3, zu3, vu3, r.z[2], r.zd[2]);
            let (zs4, vs4, zu4, vu4) = (m(dt, vs3, zs), m(dt, as3, vs), m(dt, vu3, zu), m(dt, au3, vu));
            let (as4, au4) = deriv(zs4, vs4, zu4, vu4, r.z[3], r.zd[3]);
            let zs_n = m(dt6, m(2.0, vs2 + vs3, vs + vs4), zs);
            let vs_n = m(dt6, m(2.0, as2 + as3, as1 + as4), vs);
            let zu_n = m(dt6, m(2.0, vu2 + vu3, vu + vu4), zu);
            let vu_n = m(dt6, m(2.0, au2 + au3, au1 + au4), vu);
            s.zs[i] = zs_n;
            s.vs[i] = vs_n;
            s.zu[i] = zu_n;
            s.vu[i] = vu_n;

            // Outputs at the end of the step.
            let v = vs_n - vu_n;
            let c = if v > 0.0 { ct } else { cc };
            let ws = zs_n - zu_n;
            let acc = -m(ks, ws, c * v) * ims;
            let tire = (zu_n - r.z_end) * p.inv_static_tire[i];

            // ISO 2631 Wk, four biquads in transposed direct form II.
            let mut x = acc;
            for (j, b) in [w0, w1, w2, w3].iter().enumerate() {
                let st = &mut s.wk[j];
                let y = m(b.b0, x, st[0][i]);
                st[0][i] = m(b.b1, x, m(-b.a1, y, st[1][i]));
                st[1][i] = m(b.b2, x, -b.a2 * y);
                x = y;
            }
            let aw = x;

            if accumulate {
                a.acc2[i] = m(acc, acc, a.acc2[i]);
                a.ws2[i] = m(ws, ws, a.ws2[i]);
                a.tire2[i] = m(tire, tire, a.tire2[i]);
                a.ws_max[i] = if ws > a.ws_max[i] { ws } else { a.ws_max[i] };
                a.ws_min[i] = if ws < a.ws_min[i] { ws } else { a.ws_min[i] };
                let aa = acc.abs();
                a.acc_peak[i] = if aa > a.acc_peak[i] { aa } else { a.acc_peak[i] };
                let ta = tire.abs();
                a.tire_peak[i] = if ta > a.tire_peak[i] { ta } else { a.tire_peak[i] };
                a.off[i] += if tire > 1.0 { 1.0 } else { 0.0 };
                let aw2 = aw * aw;
                a.aw2[i] += aw2;
                a.aw4[i] = m(aw2, aw2, a.aw4[i]);
                let awa = aw.abs();
                a.aw_peak[i] = if awa > a.aw_peak[i] { awa } else { a.aw_peak[i] };
            }
            if TRACE {
                // Signal-major within a step, so the stores stay contiguous across lanes.
                tr[i] = zs_n;
                tr[LANES + i] = zu_n;
                tr[2 * LANES + i] = acc;
                tr[3 * LANES + i] = tire;
            }
        }
    }
}

#[multiversion(targets(
    "x86_64+avx512f+avx512vl+avx512dq+avx2+avx+fma+sse4.2",
    "x86_64+avx2+avx+fma+sse4.2",
    "aarch64+neon"
))]
fn advance(p: &Params, s: &mut State, a: &mut Acc, wk: &WkFilter, road: &[RoadStep], dt: f64, accumulate: bool) {
    if multiversion::target::selected_target!().supports_feature_str("fma") {
        advance_impl::<false, true>(p, s, a, wk, road, dt, accumulate, &mut []);
    } else {
        advance_impl::<false, false>(p, s, a, wk, road, dt, accumulate, &mut []);
    }
}

#[allow(clippy::too_many_arguments)]
#[multiversion(targets(
    "x86_64+avx512f+avx512vl+avx512dq+avx2+avx+fma+sse4.2",
    "x86_64+avx2+avx+fma+sse4.2",
    "aarch64+neon"
))]
fn advance_traced(
    p: &Params,
    s: &mut State,
    a: &mut Acc,
    wk: &WkFilter,
    road: &[RoadStep],
    dt: f64,
    accumulate: bool,
    trace: &mut [f64],
) {
    if multiversion::target::selected_target!().supports_feature_str("fma") {
        advance_impl::<true, true>(p, s, a, wk, road, dt, accumulate, trace);
    } else {
        advance_impl::<true, false>(p, s, a, wk, road, dt, accumulate, trace);
    }
}

fn params(vehicle: &Vehicle, runs: &[RunSpec]) -> (Params, L, usize) {
    assert!(!runs.is_empty() && runs.len() <= LANES, "a batch holds 1..={LANES} runs");
    // Unused lanes repeat the last run; their results are dropped.
    let lane = |i: usize| runs[i.min(runs.len() - 1)];
    let f = |g: &dyn Fn(&RunSpec) -> f64| std::array::from_fn::<f64, LANES, _>(|i| g(&lane(i)));
    let mu = vehicle.unsprung_mass_kg;
    let ms = |r: &RunSpec| vehicle.sprung_mass_kg(r.load);
    let p = Params {
        ks: f(&|r| r.suspension.stiffness_n_per_m),
        ct: f(&|r| r.suspension.tension_damping_ns_per_m),
        cc: f(&|r| r.suspension.compression_damping_ns_per_m),
        inv_ms: f(&|r| 1.0 / ms(r)),
        inv_mu: 1.0 / mu,
        kt: vehicle.tire_stiffness_n_per_m,
        ctire: vehicle.tire_damping_ns_per_m,
        inv_static_tire: f(&|r| vehicle.tire_stiffness_n_per_m / ((ms(r) + mu) * G)),
    };
    let static_defl = f(&|r| ms(r) * G / r.suspension.stiffness_n_per_m);
    (p, static_defl, runs.len())
}

fn finish(a: &Acc, static_defl: &L, n_runs: usize, n: u64, dt: f64) -> Vec<RunStats> {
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
                time_off_ground_s: a.off[i] * dt,
                weighted_rms_m_s2: aw_rms,
                vdv_m_s175: (a.aw4[i] * dt).powf(0.25),
                crest_factor: if aw_rms > 0.0 { a.aw_peak[i] / aw_rms } else { 0.0 },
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
            .all(|v| v.is_finite());
            // An unstable integration can stay finite for a while: suspension travel beyond
            // 100 m or a body acceleration beyond 10 000 g is no physical answer either.
            let physical = st.max_workspace_m.abs() < MAX_WORKSPACE_M
                && st.min_workspace_m.abs() < MAX_WORKSPACE_M
                && st.peak_sprung_acceleration_m_s2 < MAX_ACCELERATION_M_S2;
            if finite && physical { st } else { RunStats { diverged: true, static_deflection_m: static_defl[i], ..Default::default() } }
        })
        .collect()
}

fn new_acc() -> Acc {
    Acc { ws_max: [f64::NEG_INFINITY; LANES], ws_min: [f64::INFINITY; LANES], ..Default::default() }
}

/// Simulates any number of runs on one road realisation (`LANES` at a time) and returns
/// their statistics in order. Call [`check`] first.
pub fn simulate(vehicle: &Vehicle, runs: &[RunSpec], road: &RoadKind, speed_m_s: f64, seed: u64, cfg: &SimConfig) -> Vec<RunStats> {
    runs.chunks(LANES)
        .flat_map(|batch| simulate_batch(vehicle, batch, road, speed_m_s, seed, cfg, 0))
        .collect()
}

/// Like [`simulate`] for at most [`LANES`] runs, with the road refined `refine` times
/// (see [`RoadGen::with_refinement`]): `cfg.dt_s` is the base step, the integration step is
/// `dt / 2^refine`.
pub fn simulate_batch(
    vehicle: &Vehicle,
    runs: &[RunSpec],
    road: &RoadKind,
    speed_m_s: f64,
    seed: u64,
    cfg: &SimConfig,
    refine: u32,
) -> Vec<RunStats> {
    let (p, static_defl, n_runs) = params(vehicle, runs);
    let mut gen_ = RoadGen::with_refinement(road.clone(), speed_m_s, cfg.dt_s, seed, refine);
    let dt = gen_.dt();
    let wk = WkFilter::new(dt);
    let scale = 1u64 << refine;
    let (steps, warm) = (cfg.steps() * scale, cfg.warmup_steps() * scale);
    let mut s = State::default();
    let mut a = new_acc();
    let mut buf = [RoadStep::default(); BLOCK];
    let mut k = 0u64;
    while k < steps {
        // Blocks never straddle the end of the warm-up.
        let limit = if k < warm { warm } else { steps };
        let n = ((limit - k) as usize).min(BLOCK);
        gen_.fill(&mut buf[..n]);
        advance(&p, &mut s, &mut a, &wk, &buf[..n], dt, k >= warm);
        k += n as u64;
    }
    finish(&a, &static_defl, n_runs, steps - warm, dt)
}

/// Simulates at most [`LANES`] runs and hands their time series to `sink` block by block,
/// keeping every `decimate`-th sample. Statistics are identical to [`simulate`]'s.
#[allow(clippy::too_many_arguments)]
pub fn simulate_traced(
    vehicle: &Vehicle,
    runs: &[RunSpec],
    road: &RoadKind,
    speed_m_s: f64,
    seed: u64,
    cfg: &SimConfig,
    decimate: usize,
    sink: impl FnMut(&TraceBlock) -> anyhow::Result<()>,
) -> anyhow::Result<Vec<RunStats>> {
    traced(vehicle, runs, road, speed_m_s, seed, cfg, decimate, None, sink)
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
    let flat = RoadKind::Sine { amplitude_m: 0.0, wavelength_m: 1.0 };
    traced(vehicle, runs, &flat, 1.0, 0, cfg, decimate, Some(initial), sink)
}

#[allow(clippy::too_many_arguments)]
fn traced(
    vehicle: &Vehicle,
    runs: &[RunSpec],
    road: &RoadKind,
    speed_m_s: f64,
    seed: u64,
    cfg: &SimConfig,
    decimate: usize,
    initial: Option<InitialState>,
    mut sink: impl FnMut(&TraceBlock) -> anyhow::Result<()>,
) -> anyhow::Result<Vec<RunStats>> {
    let decimate = decimate.max(1);
    let (p, static_defl, n_runs) = params(vehicle, runs);
    let mut gen_ = RoadGen::new(road.clone(), speed_m_s, cfg.dt_s, seed);
    let dt = cfg.dt_s;
    let wk = WkFilter::new(dt);
    let (steps, warm) = (cfg.steps(), cfg.warmup_steps());
    let mut s = State::default();
    if let Some(x) = initial {
        s.zs = [x.sprung_m; LANES];
        s.vs = [x.sprung_m_s; LANES];
        s.zu = [x.unsprung_m; LANES];
        s.vu = [x.unsprung_m_s; LANES];
    }
    let mut a = new_acc();
    let trace_block = 4096usize;
    let mut buf = vec![RoadStep::default(); trace_block];
    let mut tr = vec![0.0; trace_block * LANES * TRACE_SIGNALS];
    let mut out = TraceBlock { runs: vec![RunTrace::default(); n_runs], ..Default::default() };
    let mut k = 0u64;
    while k < steps {
        let limit = if k < warm { warm } else { steps };
        let n = ((limit - k) as usize).min(trace_block);
        gen_.fill(&mut buf[..n]);
        advance_traced(&p, &mut s, &mut a, &wk, &buf[..n], dt, k >= warm, &mut tr);
        out.t_s.clear();
        out.road_m.clear();
        out.runs.iter_mut().for_each(|r| {
            r.sprung_m.clear();
            r.unsprung_m.clear();
            r.sprung_acceleration_m_s2.clear();
            r.deformation_m.clear();
            r.tire_load_coefficient.clear();
        });
        for j in 0..n {
            let step = k + j as u64 + 1;
            if step % decimate as u64 != 0 {
                continue;
            }
            out.t_s.push(step as f64 * dt);
            out.road_m.push(buf[j].z_end);
            for (i, r) in out.runs.iter_mut().enumerate() {
                let o = j * TRACE_SIGNALS * LANES + i;
                r.sprung_m.push(tr[o]);
                r.unsprung_m.push(tr[o + LANES]);
                r.sprung_acceleration_m_s2.push(tr[o + 2 * LANES]);
                r.deformation_m.push(tr[o] - tr[o + LANES] - static_defl[i]);
                r.tire_load_coefficient.push(tr[o + 3 * LANES]);
            }
        }
        if !out.t_s.is_empty() {
            sink(&out)?;
        }
        k += n as u64;
    }
    Ok(finish(&a, &static_defl, n_runs, steps - warm, dt))
}
