//! Road excitation (docs/model.md §3): ISO 8608 grades, filtered white noise, pulses, sine,
//! pulse trains, random + pulses and hybrid segments of grades.
//!
//! A road is stepped together with the vehicle. For each fixed step the generator produces
//! the road displacement and velocity at the four RK4 stage times, so the batched time loop
//! reads the road once for all its runs. The random part is the filtered white noise
//! `zr' = −2π·f0·zr + 2π·n0·sqrt(Gq(n0)·V)·w` with `w` of one-sided PSD 1, held over a step
//! with variance `1/(2·dt)`; its RK4 stages are those of the joint (vehicle + road) system.
//! With a contact length the tire follows the road enveloped by a first-order low-pass
//! (§3.5), stepped in the same RK4.

pub mod describe;
pub mod file;
pub mod profile;
pub mod roughness;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::error::ParamError;

/// Reference spatial frequency `n0`, 1/m.
pub const N0_PER_M: f64 = 0.1;
/// Lower cut-off frequency of the road filter `f0`, Hz.
pub const F0_HZ: f64 = 0.0628;

/// ISO 8608 road class (the same classes as GB/T 7031).
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Hash,
    serde::Serialize,
    serde::Deserialize,
    schemars::JsonSchema,
)]
pub enum Grade {
    A,
    B,
    C,
    D,
    E,
    F,
    G,
    H,
}

impl Grade {
    pub const ALL: [Grade; 8] = [
        Grade::A,
        Grade::B,
        Grade::C,
        Grade::D,
        Grade::E,
        Grade::F,
        Grade::G,
        Grade::H,
    ];

    /// Geometric-mean roughness `Gq(n0)` at `n0 = 0.1 1/m`, m³.
    pub fn gq_n0_m3(self) -> f64 {
        16e-6 * 4f64.powi(self as i32)
    }

    /// The class whose band holds `gd_n0` (m³): each class spans a factor 4 around its
    /// geometric mean, from half to twice it (ISO 8608 Table 1); A below, H above.
    pub fn classify(gd_n0_m3: f64) -> Self {
        let k = (gd_n0_m3 / Grade::A.gq_n0_m3()).log(4.0).round();
        Self::ALL[k.clamp(0.0, 7.0) as usize]
    }

    /// The class's band of `Gq(n0)`, m³: `[lower, upper)` (A from 0, H without end).
    pub fn band_m3(self) -> (f64, f64) {
        let g = self.gq_n0_m3();
        (
            if self == Grade::A { 0.0 } else { 0.5 * g },
            if self == Grade::H {
                f64::INFINITY
            } else {
                2.0 * g
            },
        )
    }

    pub fn parse(s: &str) -> Result<Self, ParamError> {
        Self::ALL
            .into_iter()
            .find(|g| g.as_str().eq_ignore_ascii_case(s))
            .ok_or_else(|| {
                ParamError::new("grade", format!("{s:?}"), "one of A, B, C, D, E, F, G, H")
            })
    }

    pub fn as_str(self) -> &'static str {
        ["A", "B", "C", "D", "E", "F", "G", "H"][self as usize]
    }

    /// One-sided spatial PSD `Gq(n) = Gq(n0)·(n/n0)⁻²`, m³.
    pub fn spatial_psd_m3(self, n_per_m: f64) -> f64 {
        self.gq_n0_m3() * (n_per_m / N0_PER_M).powi(-2)
    }
}

/// Filter pole `2π·f0`, 1/s.
pub fn road_pole() -> f64 {
    std::f64::consts::TAU * F0_HZ
}

/// White-noise gain `2π·n0·sqrt(Gq(n0)·V)`, m/√s.
pub fn road_gain(grade: Grade, speed_m_s: f64) -> f64 {
    std::f64::consts::TAU * N0_PER_M * (grade.gq_n0_m3() * speed_m_s).sqrt()
}

/// Shape of one bump, given over its length in distance.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum PulseShape {
    /// `h·(1 − cos(2πx/L))/2`: smooth bump, zero slope at both ends.
    Cosine,
    /// Linear up to `h` at mid-length and down again.
    Triangle,
    /// `h·sin(πx/L)`: a half sine, a kink at each end.
    HalfSine,
}

/// One bump of the road.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pulse {
    pub shape: PulseShape,
    /// Height, m (negative for a pothole).
    pub height_m: f64,
    /// Length along the road, m.
    pub length_m: f64,
    /// Distance from the start of the road to the start of the bump, m.
    pub start_m: f64,
}

impl Pulse {
    /// Height and slope (dz/dx) at distance `x`.
    fn profile(&self, x: f64) -> (f64, f64) {
        let u = (x - self.start_m) / self.length_m;
        if !(0.0..1.0).contains(&u) {
            return (0.0, 0.0);
        }
        let (h, l) = (self.height_m, self.length_m);
        match self.shape {
            PulseShape::Cosine => {
                let a = std::f64::consts::TAU * u;
                (
                    0.5 * h * (1.0 - a.cos()),
                    0.5 * h * a.sin() * std::f64::consts::TAU / l,
                )
            }
            PulseShape::Triangle => {
                if u < 0.5 {
                    (2.0 * h * u, 2.0 * h / l)
                } else {
                    (2.0 * h * (1.0 - u), -2.0 * h / l)
                }
            }
            PulseShape::HalfSine => {
                let a = std::f64::consts::PI * u;
                (h * a.sin(), h * a.cos() * std::f64::consts::PI / l)
            }
        }
    }
}

/// A train of identical bumps: the first at `pulse.start_m`, then every `spacing_m`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PulseTrain {
    pub pulse: Pulse,
    pub spacing_m: f64,
    /// Number of bumps; `None` repeats to the end of the road.
    pub count: Option<u32>,
}

impl PulseTrain {
    fn profile(&self, x: f64) -> (f64, f64) {
        let rel = x - self.pulse.start_m;
        if rel < 0.0 {
            return (0.0, 0.0);
        }
        let i = (rel / self.spacing_m).floor();
        if let Some(n) = self.count
            && i >= n as f64
        {
            return (0.0, 0.0);
        }
        let p = Pulse {
            start_m: self.pulse.start_m + i * self.spacing_m,
            ..self.pulse
        };
        p.profile(x)
    }
}

/// One stretch of a hybrid random road.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    pub grade: Grade,
    pub duration_s: f64,
}

/// The six road kinds of the paper's road module, and a measured profile.
#[derive(Debug, Clone, PartialEq)]
pub enum RoadKind {
    /// A measured long section (docs/model.md §3.6).
    Profile(std::sync::Arc<crate::road::profile::ProfileRoad>),
    Random {
        grade: Grade,
    },
    SinglePulse {
        pulse: Pulse,
    },
    Sine {
        amplitude_m: f64,
        wavelength_m: f64,
    },
    PulseTrain {
        train: PulseTrain,
    },
    RandomPulse {
        grade: Grade,
        train: PulseTrain,
    },
    Hybrid {
        segments: Vec<Segment>,
    },
}

impl RoadKind {
    pub fn name(&self) -> &'static str {
        match self {
            RoadKind::Random { .. } => "random",
            RoadKind::SinglePulse { .. } => "single_pulse",
            RoadKind::Sine { .. } => "sine",
            RoadKind::PulseTrain { .. } => "pulse_train",
            RoadKind::RandomPulse { .. } => "random_pulse",
            RoadKind::Hybrid { .. } => "hybrid",
            RoadKind::Profile(_) => "profile",
        }
    }

    /// Deterministic part: height and its time derivative at time `t` and speed `v`.
    fn deterministic(&self, t: f64, v: f64) -> (f64, f64) {
        let x = v * t;
        let (z, dzdx) = match self {
            RoadKind::SinglePulse { pulse } => pulse.profile(x),
            RoadKind::PulseTrain { train } | RoadKind::RandomPulse { train, .. } => {
                train.profile(x)
            }
            RoadKind::Sine {
                amplitude_m,
                wavelength_m,
            } => {
                let k = std::f64::consts::TAU / wavelength_m;
                (amplitude_m * (k * x).sin(), amplitude_m * k * (k * x).cos())
            }
            RoadKind::Profile(p) => p.at(x),
            RoadKind::Random { .. } | RoadKind::Hybrid { .. } => (0.0, 0.0),
        };
        (z, dzdx * v)
    }

    fn has_deterministic(&self) -> bool {
        !matches!(self, RoadKind::Random { .. } | RoadKind::Hybrid { .. })
    }
}

/// A road as the tire sees it: the profile and the tire's contact length (docs/model.md §3.5).
#[derive(Debug, Clone, PartialEq)]
pub struct Road {
    pub kind: RoadKind,
    /// Length of the tire's contact patch along the road, m. With `> 0` the tire follows the
    /// generated road enveloped over this length (a first-order low-pass of time constant
    /// `L/(2V)`, docs/model.md §3.5); 0 is the paper's point follower.
    pub contact_length_m: f64,
}

impl Road {
    /// The paper's road: the tire follows the profile at a point.
    pub fn point(kind: RoadKind) -> Self {
        Road {
            kind,
            contact_length_m: 0.0,
        }
    }

    pub fn name(&self) -> &'static str {
        self.kind.name()
    }

    /// Time constant `τ = L/(2V)` of the envelope at `speed_m_s`, s; `None` for a point follower.
    pub fn envelope_time_constant_s(&self, speed_m_s: f64) -> Option<f64> {
        // A profile applies its contact length itself, as its exact moving average (§3.6).
        if matches!(self.kind, RoadKind::Profile(_)) {
            return None;
        }
        (self.contact_length_m > 0.0).then(|| self.contact_length_m / (2.0 * speed_m_s))
    }
}

impl From<RoadKind> for Road {
    fn from(kind: RoadKind) -> Self {
        Road::point(kind)
    }
}

impl From<&RoadKind> for Road {
    fn from(kind: &RoadKind) -> Self {
        Road::point(kind.clone())
    }
}

impl From<&Road> for Road {
    fn from(road: &Road) -> Self {
        road.clone()
    }
}

/// Road values the vehicle sees during one step: displacement and velocity at the
/// four RK4 stage times `t, t+dt/2, t+dt/2, t+dt`, and the displacement at the step's end.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RoadStep {
    pub z: [f64; 4],
    pub zd: [f64; 4],
    pub z_end: f64,
}

/// One realisation of a road at one speed, stepped at a fixed `dt`.
///
/// The noise sequence depends only on the seed and `dt`, not on the speed or the grade, so
/// every speed and every parameter value sees the same dice (common random numbers).
pub struct RoadGen {
    kind: RoadKind,
    speed_m_s: f64,
    dt: f64,
    step: u64,
    /// Filter state of the random part, m.
    zr: f64,
    rng: ChaCha8Rng,
    /// Brownian refinement: each noise sample of the base step is split into `2^refine`
    /// sub-step samples whose mean is the base sample (used to test convergence in `dt`).
    refine: u32,
    bridge_rng: ChaCha8Rng,
    pending: Vec<f64>,
    noise_std: f64,
    /// Random part as (end time s, white-noise gain) per segment, in order; empty if none.
    schedule: Vec<(f64, f64)>,
    segment: usize,
    /// RK4 of the linear filter `r' = −a·r + u` with `u` held over the step, unrolled: stage
    /// `i` has `r_i = ra[i]·r + rb[i]·u`, `r_i' = ka[i]·r + kb[i]·u`, and the step ends at
    /// `ra[4]·r + rb[4]·u`. The same scheme as stepping the stages one after the other, but the
    /// step-to-step dependency is one multiply-add.
    ra: [f64; 5],
    rb: [f64; 5],
    ka: [f64; 4],
    kb: [f64; 4],
    /// A profile road: height and slope at the end of the last step.
    profile_end: (f64, f64),
    /// The tire's envelope (docs/model.md §3.5), when the road has a contact length.
    envelope: Option<Envelope>,
}

/// The first-order envelope `e' = (z − e)/τ` of the generated road `z`, stepped by the same
/// RK4 as the road and the vehicle (the joint system's stages), unrolled like the road
/// filter: stage `i` has `e_i = ea[i]·e + Σ_j eb[i][j]·z_j` and `e_i' = (z_i − e_i)/τ`, the
/// step ends at `ea[4]·e + Σ_j eb[4][j]·z_j`, with `z_j` the road at stage `j`. The
/// step-to-step dependency is one multiply-add.
#[derive(Debug, Clone, Copy)]
struct Envelope {
    inv_tau: f64,
    ea: [f64; 5],
    eb: [[f64; 4]; 5],
    /// Envelope state, m.
    e: f64,
    /// For a road without a deterministic part, the same stages folded with the road filter's
    /// (`z_j = ra[j]·r + rb[j]·u`): `e_i = ea[i]·e + fr[i]·r + fu[i]·u` and
    /// `e_i' = ga[i]·e + gr[i]·r + gu[i]·u`.
    fr: [f64; 5],
    fu: [f64; 5],
    ga: [f64; 4],
    gr: [f64; 4],
    gu: [f64; 4],
}

impl Envelope {
    /// A placeholder for the point follower's loop, never applied.
    const NONE: Envelope = Envelope {
        inv_tau: 0.0,
        ea: [0.0; 5],
        eb: [[0.0; 4]; 5],
        e: 0.0,
        fr: [0.0; 5],
        fu: [0.0; 5],
        ga: [0.0; 4],
        gr: [0.0; 4],
        gu: [0.0; 4],
    };

    fn new(tau: f64, dt: f64, (ra, rb): ([f64; 5], [f64; 5])) -> Self {
        let inv_tau = 1.0 / tau;
        // Coefficients over (e, z_1..z_4): e_i and k_i = (z_i − e_i)/τ.
        let (mut ea, mut eb) = ([0.0; 5], [[0.0; 4]; 5]);
        let (mut ka, mut kb) = ([0.0; 4], [[0.0; 4]; 4]);
        let fractions = [0.0, 0.5, 0.5, 1.0];
        ea[0] = 1.0;
        for i in 0..4 {
            if i > 0 {
                ea[i] = 1.0 + fractions[i] * dt * ka[i - 1];
                eb[i] = std::array::from_fn(|j| fractions[i] * dt * kb[i - 1][j]);
            }
            ka[i] = -inv_tau * ea[i];
            kb[i] =
                std::array::from_fn(|j| -inv_tau * eb[i][j] + if j == i { inv_tau } else { 0.0 });
        }
        let w = [1.0, 2.0, 2.0, 1.0];
        ea[4] = 1.0 + dt / 6.0 * (0..4).map(|i| w[i] * ka[i]).sum::<f64>();
        eb[4] = std::array::from_fn(|j| dt / 6.0 * (0..4).map(|i| w[i] * kb[i][j]).sum::<f64>());
        let fold = |b: &[f64; 4], c: &[f64; 5]| (0..4).map(|j| b[j] * c[j]).sum::<f64>();
        let fr: [f64; 5] = std::array::from_fn(|i| fold(&eb[i], &ra));
        let fu: [f64; 5] = std::array::from_fn(|i| fold(&eb[i], &rb));
        Envelope {
            inv_tau,
            ea,
            eb,
            e: 0.0,
            fr,
            fu,
            ga: std::array::from_fn(|i| -inv_tau * ea[i]),
            gr: std::array::from_fn(|i| inv_tau * (ra[i] - fr[i])),
            gu: std::array::from_fn(|i| inv_tau * (rb[i] - fu[i])),
        }
    }

    /// The envelope's stages of a step of the random road alone (filter state `r`, input `u`
    /// held over the step), and its step.
    #[inline(always)]
    fn random_step(&mut self, r: f64, u: f64, step: &mut RoadStep) {
        let e = self.e;
        step.z = std::array::from_fn(|i| self.ea[i] * e + self.fr[i] * r + self.fu[i] * u);
        step.zd = std::array::from_fn(|i| self.ga[i] * e + self.gr[i] * r + self.gu[i] * u);
        self.e = self.ea[4] * e + self.fr[4] * r + self.fu[4] * u;
        step.z_end = self.e;
    }

    /// Replaces the road's stage values by the envelope's, and steps it.
    #[inline]
    fn apply(&mut self, step: &mut RoadStep) {
        let (z, e) = (step.z, self.e);
        let mix = |b: &[f64; 4]| b[0] * z[0] + b[1] * z[1] + b[2] * z[2] + b[3] * z[3];
        let stages: [f64; 4] = std::array::from_fn(|i| self.ea[i] * e + mix(&self.eb[i]));
        step.z = stages;
        step.zd = std::array::from_fn(|i| (z[i] - stages[i]) * self.inv_tau);
        self.e = self.ea[4] * e + mix(&self.eb[4]);
        step.z_end = self.e;
    }
}

/// Coefficients of the unrolled RK4 step of `r' = −a·r + u` (see [`RoadGen`]).
fn rk4_linear(a: f64, dt: f64) -> ([f64; 5], [f64; 5], [f64; 4], [f64; 4]) {
    let (mut ra, mut rb, mut ka, mut kb) = ([0.0; 5], [0.0; 5], [0.0; 4], [0.0; 4]);
    let fractions = [0.0, 0.5, 0.5, 1.0];
    ra[0] = 1.0;
    for i in 0..4 {
        if i > 0 {
            ra[i] = 1.0 + fractions[i] * dt * ka[i - 1];
            rb[i] = fractions[i] * dt * kb[i - 1];
        }
        ka[i] = -a * ra[i];
        kb[i] = 1.0 - a * rb[i];
    }
    let w = [1.0, 2.0, 2.0, 1.0];
    ra[4] = 1.0 + dt / 6.0 * (0..4).map(|i| w[i] * ka[i]).sum::<f64>();
    rb[4] = dt / 6.0 * (0..4).map(|i| w[i] * kb[i]).sum::<f64>();
    (ra, rb, ka, kb)
}

impl RoadGen {
    pub fn new(road: impl Into<Road>, speed_m_s: f64, dt: f64, seed: u64) -> Self {
        Self::with_refinement(road, speed_m_s, dt, seed, 0)
    }

    /// A generator stepping at `dt / 2^refine` whose noise, averaged over each block of
    /// `2^refine` steps, equals that of `new(kind, speed, dt, seed)`: the same road
    /// realisation resolved more finely.
    pub fn with_refinement(
        road: impl Into<Road>,
        speed_m_s: f64,
        dt: f64,
        seed: u64,
        refine: u32,
    ) -> Self {
        let road = road.into();
        let step_dt = dt / f64::from(1u32 << refine);
        let (ra, rb, ka, kb) = rk4_linear(road_pole(), step_dt);
        let envelope = road
            .envelope_time_constant_s(speed_m_s)
            .map(|tau| Envelope::new(tau, step_dt, (ra, rb)));
        let kind = road.kind;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(0);
        let mut bridge_rng = ChaCha8Rng::seed_from_u64(seed);
        bridge_rng.set_stream(1);
        Self {
            ra,
            rb,
            ka,
            kb,
            speed_m_s,
            dt: step_dt,
            step: 0,
            zr: 0.0,
            rng,
            refine,
            bridge_rng,
            pending: Vec::new(),
            noise_std: (0.5 / dt).sqrt(),
            schedule: match &kind {
                RoadKind::Random { grade } | RoadKind::RandomPulse { grade, .. } => {
                    vec![(f64::INFINITY, road_gain(*grade, speed_m_s))]
                }
                RoadKind::Hybrid { segments } => {
                    let mut end = 0.0;
                    let mut v: Vec<(f64, f64)> = segments
                        .iter()
                        .map(|s| {
                            end += s.duration_s;
                            (end, road_gain(s.grade, speed_m_s))
                        })
                        .collect();
                    if let Some(last) = v.last_mut() {
                        last.0 = f64::INFINITY;
                    }
                    v
                }
                _ => Vec::new(),
            },
            segment: 0,
            profile_end: (0.0, 0.0),
            kind,
            envelope,
        }
    }

    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The next noise sample of a refined generator (`refine > 0`).
    fn next_noise(&mut self) -> f64 {
        if self.pending.is_empty() {
            let n: f64 = StandardNormal.sample(&mut self.rng);
            let mut level = vec![n * self.noise_std];
            let mut dt = self.dt * f64::from(1u32 << self.refine);
            for _ in 0..self.refine {
                // Split w (variance 1/(2dt)) into w±e with e of variance 1/(2dt): each half
                // then has variance 1/dt = 1/(2·dt/2) and the two halves are independent.
                let e_std = (0.5 / dt).sqrt();
                level = level
                    .iter()
                    .flat_map(|&w| {
                        let e: f64 = StandardNormal.sample(&mut self.bridge_rng);
                        [w + e * e_std, w - e * e_std]
                    })
                    .collect();
                dt *= 0.5;
            }
            level.reverse();
            self.pending = level;
        }
        self.pending
            .pop()
            .expect("refined noise block is never empty")
    }

    /// Fills `out` with the next `out.len()` steps.
    pub fn fill(&mut self, out: &mut [RoadStep]) {
        if let RoadKind::Profile(p) = &self.kind {
            // Two positions a step: the middle (stages 2 and 3) and the end, which is the
            // next step's start.
            let (v, dt) = (self.speed_m_s, self.dt);
            for s in out.iter_mut() {
                let t = self.step as f64 * dt;
                let start = if self.step == 0 {
                    p.at(0.0)
                } else {
                    self.profile_end
                };
                let mid = p.at(v * (t + 0.5 * dt));
                let end = p.at(v * (t + dt));
                *s = RoadStep {
                    z: [start.0, mid.0, mid.0, end.0],
                    zd: [start.1 * v, mid.1 * v, mid.1 * v, end.1 * v],
                    z_end: end.0,
                };
                self.profile_end = end;
                self.step += 1;
            }
            return;
        }
        // The envelope is chosen once per block, not tested per step: the point follower's
        // loop is the one without it.
        match self.envelope.take() {
            None => {
                let mut none = Envelope::NONE;
                self.fill_steps::<false>(out, &mut none)
            }
            Some(mut env) => {
                self.fill_steps::<true>(out, &mut env);
                self.envelope = Some(env);
            }
        }
    }

    fn fill_steps<const ENVELOPE: bool>(&mut self, out: &mut [RoadStep], env: &mut Envelope) {
        let dt = self.dt;
        let det = self.kind.has_deterministic();
        let random = !self.schedule.is_empty();
        // The noise of the whole block first: the generator then runs free of the filter's
        // step-to-step dependency (the sample sits in `z_end` until its step is computed).
        if random {
            if self.refine == 0 {
                let std = self.noise_std;
                for s in out.iter_mut() {
                    let n: f64 = StandardNormal.sample(&mut self.rng);
                    s.z_end = n * std;
                }
            } else {
                for s in out.iter_mut() {
                    s.z_end = self.next_noise();
                }
            }
        }
        // The filter's state, the step and the segment in locals for the block: kept in
        // `self` they went through memory on every step, on the filter's dependency chain.
        let (ra, rb, ka, kb) = (self.ra, self.rb, self.ka, self.kb);
        let (mut zr, mut k, mut segment) = (self.zr, self.step, self.segment);
        let mut seg = self
            .schedule
            .get(segment)
            .copied()
            .unwrap_or((f64::INFINITY, 0.0));
        for s in out.iter_mut() {
            let t = k as f64 * dt;
            let w = s.z_end;
            let mut step = RoadStep::default();
            k += 1;
            if random {
                while t >= seg.0 {
                    segment += 1;
                    seg = self.schedule[segment];
                }
                let u = seg.1 * w;
                let r = zr;
                if ENVELOPE && !det {
                    // The random road alone: its envelope straight from the filter's state.
                    env.random_step(r, u, &mut step);
                    zr = ra[4] * r + rb[4] * u;
                    *s = step;
                    continue;
                }
                step.z = std::array::from_fn(|i| ra[i] * r + rb[i] * u);
                step.zd = std::array::from_fn(|i| ka[i] * r + kb[i] * u);
                zr = ra[4] * r + rb[4] * u;
                step.z_end = zr;
            }
            if det {
                let times = [t, t + 0.5 * dt, t + 0.5 * dt, t + dt];
                for (i, &ti) in times.iter().enumerate() {
                    let (z, zd) = self.kind.deterministic(ti, self.speed_m_s);
                    step.z[i] += z;
                    step.zd[i] += zd;
                }
                step.z_end += self.kind.deterministic(t + dt, self.speed_m_s).0;
            }
            if ENVELOPE {
                env.apply(&mut step);
            }
            *s = step;
        }
        (self.zr, self.step, self.segment) = (zr, k, segment);
    }
}
