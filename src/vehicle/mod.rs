//! Quarter-vehicle parameters, load cases and the frequency domain (docs/model.md §1–2).
//!
//! Everything here is SI (kg, N/m, N·s/m, Hz). The functions are plain functions of the
//! parameters: no simulation, no I/O.

pub mod corner;

use nalgebra::{Complex, DMatrix, DVector, Matrix4, Matrix5, Vector5};

use crate::error::ParamError;
use crate::road::{Grade, Road, RoadKind, road_gain, road_pole};
use crate::vehicle::corner::{Corner, SpringKind};

/// Standard gravity used for static deflections, m/s² (docs/model.md §4).
pub const G: f64 = 9.81;

/// Which of the two load cases a run simulates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Load {
    #[default]
    Empty,
    Full,
}

impl Load {
    pub const BOTH: [Load; 2] = [Load::Empty, Load::Full];
    pub fn as_str(self) -> &'static str {
        match self {
            Load::Empty => "empty",
            Load::Full => "full",
        }
    }
    /// The load named `s` (as written in the tables).
    pub fn parse(s: &str) -> Option<Load> {
        Load::BOTH.into_iter().find(|l| l.as_str() == s)
    }
}

/// One value for each load case: what the tables write as twin `…_empty…`/`…_full…`
/// columns, held as one value with the load as its index.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PerLoad<T> {
    pub empty: T,
    pub full: T,
}

impl<T> PerLoad<T> {
    pub const fn new(empty: T, full: T) -> Self {
        Self { empty, full }
    }
    /// Each load's value from `f(load)`, empty first.
    pub fn from_fn(mut f: impl FnMut(Load) -> T) -> Self {
        let empty = f(Load::Empty);
        Self { empty, full: f(Load::Full) }
    }
    pub fn get(&self, load: Load) -> &T {
        match load {
            Load::Empty => &self.empty,
            Load::Full => &self.full,
        }
    }
    pub fn map<U>(&self, mut f: impl FnMut(&T) -> U) -> PerLoad<U> {
        PerLoad { empty: f(&self.empty), full: f(&self.full) }
    }
    /// `(load, value)`, empty first.
    pub fn iter(&self) -> impl Iterator<Item = (Load, &T)> {
        [(Load::Empty, &self.empty), (Load::Full, &self.full)].into_iter()
    }
}

impl<T> std::ops::Index<Load> for PerLoad<T> {
    type Output = T;
    fn index(&self, load: Load) -> &T {
        self.get(load)
    }
}

/// The parts of the vehicle that do not change with the suspension design.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vehicle {
    /// Sprung mass per corner, empty, kg.
    pub sprung_mass_empty_kg: f64,
    /// Sprung mass per corner, full load, kg.
    pub sprung_mass_full_kg: f64,
    /// Unsprung mass (wheel, axle share), kg.
    pub unsprung_mass_kg: f64,
    /// Tire vertical stiffness, N/m.
    pub tire_stiffness_n_per_m: f64,
    /// Tire vertical damping, N·s/m.
    pub tire_damping_ns_per_m: f64,
    /// Stops, tire lift-off, blow-off damper, levelled spring (docs/model.md §8); the
    /// default is the paper's linear corner.
    pub corner: Corner,
}

impl Vehicle {
    pub fn sprung_mass_kg(&self, load: Load) -> f64 {
        match load {
            Load::Empty => self.sprung_mass_empty_kg,
            Load::Full => self.sprung_mass_full_kg,
        }
    }

    /// Checks every field is finite and positive (tire damping may be zero).
    pub fn validate(&self) -> Result<(), ParamError> {
        positive("sprung_mass_empty_kg", self.sprung_mass_empty_kg)?;
        positive("sprung_mass_full_kg", self.sprung_mass_full_kg)?;
        positive("unsprung_mass_kg", self.unsprung_mass_kg)?;
        positive("tire_stiffness", self.tire_stiffness_n_per_m)?;
        non_negative("tire_damping", self.tire_damping_ns_per_m)?;
        Ok(())
    }

    /// The spring stiffness at `load` of a design whose (full-load) stiffness is `ks`, N/m:
    /// `ks`, or for a levelled spring at empty load `ks·msE/msF` (docs/model.md §8.5).
    pub fn stiffness_at(&self, ks: f64, load: Load) -> f64 {
        match (self.corner.spring, load) {
            (SpringKind::Levelled, Load::Empty) => {
                ks * self.sprung_mass_empty_kg / self.sprung_mass_full_kg
            }
            _ => ks,
        }
    }

    /// The design as it acts at `load` (the stiffness of [`Vehicle::stiffness_at`]).
    pub fn suspension_at(&self, s: &Suspension, load: Load) -> Suspension {
        Suspension {
            stiffness_n_per_m: self.stiffness_at(s.stiffness_n_per_m, load),
            ..*s
        }
    }

    /// Tire load at rest `W = (ms + mu)·g`, N.
    pub fn static_tire_load_n(&self, load: Load) -> f64 {
        (self.sprung_mass_kg(load) + self.unsprung_mass_kg) * G
    }

    /// Wheel-hop frequency of the unsprung mass on the tire, `sqrt(kt/mu)/2π`, Hz.
    pub fn wheel_hop_hz(&self) -> f64 {
        (self.tire_stiffness_n_per_m / self.unsprung_mass_kg).sqrt() / std::f64::consts::TAU
    }
}

/// The suspension design: spring and a damper with separate tension and compression coefficients.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Suspension {
    /// Spring stiffness, N/m.
    pub stiffness_n_per_m: f64,
    /// Damping in tension (rebound, extension, relative velocity > 0), N·s/m.
    pub tension_damping_ns_per_m: f64,
    /// Damping in compression (bump, relative velocity ≤ 0), N·s/m.
    pub compression_damping_ns_per_m: f64,
}

impl Suspension {
    /// A symmetric damper.
    pub fn symmetric(stiffness_n_per_m: f64, damping_ns_per_m: f64) -> Self {
        Self {
            stiffness_n_per_m,
            tension_damping_ns_per_m: damping_ns_per_m,
            compression_damping_ns_per_m: damping_ns_per_m,
        }
    }

    /// Geometric-mean split (docs/model.md §1): `c_t = c·√r`, `c_c = c/√r`, so `c_t/c_c = r`.
    pub fn with_ratio(stiffness_n_per_m: f64, mean_damping_ns_per_m: f64, ratio: f64) -> Self {
        let s = ratio.sqrt();
        Self {
            stiffness_n_per_m,
            tension_damping_ns_per_m: mean_damping_ns_per_m * s,
            compression_damping_ns_per_m: mean_damping_ns_per_m / s,
        }
    }

    /// Tension-to-compression ratio `c_t/c_c`.
    pub fn ratio(&self) -> f64 {
        self.tension_damping_ns_per_m / self.compression_damping_ns_per_m
    }

    /// Equivalent linear damping for the frequency domain: the arithmetic mean (docs/model.md §1).
    pub fn equivalent_damping_ns_per_m(&self) -> f64 {
        0.5 * (self.tension_damping_ns_per_m + self.compression_damping_ns_per_m)
    }

    pub fn validate(&self) -> Result<(), ParamError> {
        positive("stiffness", self.stiffness_n_per_m)?;
        non_negative("tension_damping", self.tension_damping_ns_per_m)?;
        non_negative("compression_damping", self.compression_damping_ns_per_m)?;
        Ok(())
    }
}

pub(crate) fn positive(name: &'static str, v: f64) -> Result<(), ParamError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ParamError::new(name, v, "a finite number > 0"))
    }
}

pub(crate) fn non_negative(name: &'static str, v: f64) -> Result<(), ParamError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(ParamError::new(name, v, "a finite number >= 0"))
    }
}

/// The initial selection from the full-load mass (docs/model.md §2):
/// `k0 = msF·(2πf)²`, `c0 = 2ζ·sqrt(k0·msF)`. Returns `(k0 N/m, c0 N·s/m)`.
pub fn initial_selection(
    sprung_mass_full_kg: f64,
    frequency_hz: f64,
    damping_ratio: f64,
) -> (f64, f64) {
    let w = std::f64::consts::TAU * frequency_hz;
    let k0 = sprung_mass_full_kg * w * w;
    let c0 = 2.0 * damping_ratio * (k0 * sprung_mass_full_kg).sqrt();
    (k0, c0)
}

/// Partial (unsprung mass fixed) natural frequency, Hz.
pub fn partial_frequency_hz(k: f64, ms: f64) -> f64 {
    (k / ms).sqrt() / std::f64::consts::TAU
}

/// Partial damping ratio `c / (2·sqrt(k·ms))`.
pub fn partial_damping_ratio(c: f64, k: f64, ms: f64) -> f64 {
    c / (2.0 * (k * ms).sqrt())
}

/// One vibration mode from complex modal analysis.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Mode {
    /// Undamped natural frequency `|λ|/2π` (for an overdamped pair `sqrt(λ1·λ2)/2π`), Hz.
    pub frequency_hz: f64,
    /// Damping ratio `-Re λ/|λ|`; ≥ 1 for an overdamped mode.
    pub damping_ratio: f64,
    /// True when the mode's eigenvalues are real (no oscillation).
    pub overdamped: bool,
    /// Damped frequency `|Im λ|/2π`, Hz (0 when overdamped).
    pub damped_frequency_hz: f64,
    /// Decay rate `-Re λ`, 1/s (the slower one when overdamped).
    pub decay_rate_per_s: f64,
}

/// Body (sprung) and wheel-hop modes of one load case.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Modes {
    pub body: Mode,
    pub wheel_hop: Mode,
}

/// Frequency-domain summary of one design at one load.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FrequencySummary {
    pub partial_frequency_hz: f64,
    pub partial_damping_ratio: f64,
    pub modes: Modes,
}

/// The linear quarter car at one load, with the equivalent symmetric damping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearCorner {
    pub ms: f64,
    pub mu: f64,
    pub ks: f64,
    pub cs: f64,
    pub kt: f64,
    pub ct: f64,
}

impl LinearCorner {
    /// The corner linearised about static equilibrium (stops out of contact, tire on the
    /// ground, damper below its knee), with the stiffness acting at `load`.
    pub fn new(vehicle: &Vehicle, suspension: &Suspension, load: Load) -> Self {
        Self {
            ms: vehicle.sprung_mass_kg(load),
            mu: vehicle.unsprung_mass_kg,
            ks: vehicle.stiffness_at(suspension.stiffness_n_per_m, load),
            cs: suspension.equivalent_damping_ns_per_m(),
            kt: vehicle.tire_stiffness_n_per_m,
            ct: vehicle.tire_damping_ns_per_m,
        }
    }

    /// State matrix of `x = [zs, zs', zu, zu']` with the road held at zero.
    #[rustfmt::skip]
    pub fn state_matrix(&self) -> Matrix4<f64> {
        let Self {
            ms,
            mu,
            ks,
            cs,
            kt,
            ct,
        } = *self;
        Matrix4::new(
            0.0, 1.0, 0.0, 0.0,
            -ks / ms, -cs / ms, ks / ms, cs / ms,
            0.0, 0.0, 0.0, 1.0,
            ks / mu, cs / mu, -(ks + kt) / mu, -(cs + ct) / mu,
        )
    }

    /// Body and wheel-hop modes from the eigenvalues of the state matrix.
    pub fn modes(&self) -> Modes {
        let eig = self.state_matrix().complex_eigenvalues();
        let mut lambdas: Vec<Complex<f64>> = eig.iter().copied().collect();
        // Complex pairs: keep the one with Im > 0. Real eigenvalues: pair them up in order of size.
        let mut complex: Vec<Complex<f64>> = Vec::new();
        let mut real: Vec<f64> = Vec::new();
        let scale = lambdas
            .iter()
            .map(|l| l.norm())
            .fold(0.0, f64::max)
            .max(1e-300);
        lambdas.sort_by(|a, b| a.im.total_cmp(&b.im));
        for l in &lambdas {
            if l.im.abs() <= 1e-9 * scale {
                real.push(l.re);
            } else if l.im > 0.0 {
                complex.push(*l);
            }
        }
        let mut modes: Vec<Mode> = complex
            .iter()
            .map(|l| {
                let wn = l.norm();
                Mode {
                    frequency_hz: wn / std::f64::consts::TAU,
                    damping_ratio: -l.re / wn,
                    overdamped: false,
                    damped_frequency_hz: l.im.abs() / std::f64::consts::TAU,
                    decay_rate_per_s: -l.re,
                }
            })
            .collect();
        real.sort_by(|a, b| b.total_cmp(a)); // slowest (closest to zero) first
        for pair in real.chunks(2) {
            let (l1, l2) = (pair[0], *pair.get(1).unwrap_or(&pair[0]));
            let wn = (l1 * l2).abs().sqrt();
            modes.push(Mode {
                frequency_hz: wn / std::f64::consts::TAU,
                damping_ratio: -(l1 + l2) / (2.0 * wn.max(1e-300)),
                overdamped: true,
                damped_frequency_hz: 0.0,
                decay_rate_per_s: -l1,
            });
        }
        modes.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
        Modes {
            body: modes[0],
            wheel_hop: modes[modes.len() - 1],
        }
    }

    pub fn summary(&self) -> FrequencySummary {
        FrequencySummary {
            partial_frequency_hz: partial_frequency_hz(self.ks, self.ms),
            partial_damping_ratio: partial_damping_ratio(self.cs, self.ks, self.ms),
            modes: self.modes(),
        }
    }

    /// Static suspension deflection `ms·g/ks`, m.
    pub fn static_deflection_m(&self) -> f64 {
        self.ms * G / self.ks
    }

    /// Static tire deflection `(ms + mu)·g/kt`, m.
    pub fn static_tire_deflection_m(&self) -> f64 {
        (self.ms + self.mu) * G / self.kt
    }

    /// Transmissibility from road displacement at frequency `f_hz`:
    /// returns |sprung acceleration / zr| (1/s²), |deflection / zr| (–) and
    /// |tire dynamic load coefficient / zr| (1/m).
    pub fn transmissibility(&self, f_hz: f64) -> Transmissibility {
        let w = std::f64::consts::TAU * f_hz;
        let s = Complex::new(0.0, w);
        let Self {
            ms,
            mu,
            ks,
            cs,
            kt,
            ct,
        } = *self;
        // Laplace domain, zr = 1:
        //  (ms s² + cs s + ks) Zs - (cs s + ks) Zu = 0
        //  -(cs s + ks) Zs + (mu s² + (cs+ct) s + ks + kt) Zu = (ct s + kt)
        let a11 = s * s * ms + s * cs + ks;
        let a12 = -(s * cs + ks);
        let a22 = s * s * mu + s * (cs + ct) + ks + kt;
        let rhs = s * ct + kt;
        let det = a11 * a22 - a12 * a12;
        let zs = -a12 * rhs / det;
        let zu = a11 * rhs / det;
        Transmissibility {
            frequency_hz: f_hz,
            sprung_acceleration_per_m: (zs * s * s).norm(),
            deflection: (zs - zu).norm(),
            tire_load_coefficient_per_m: ((zu - Complex::new(1.0, 0.0))
                / self.static_tire_deflection_m())
            .norm(),
        }
    }
}

/// Frequency-response magnitudes from road displacement, linear model.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Transmissibility {
    pub frequency_hz: f64,
    /// |Zs''/Zr|, 1/s².
    pub sprung_acceleration_per_m: f64,
    /// |(Zs − Zu)/Zr|, –.
    pub deflection: f64,
    /// |((Zu − Zr)/Δt)/Zr|, 1/m.
    pub tire_load_coefficient_per_m: f64,
}

/// Stationary RMS values for a random road of one grade at one speed, symmetric damping,
/// from the Lyapunov equation of the 5-state system `[zs, zs', zu, zu', zr]` (docs/model.md §7).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct StationaryRms {
    /// RMS sprung acceleration, m/s².
    pub sprung_acceleration_m_s2: f64,
    /// RMS suspension workspace `zs − zu`, m.
    pub workspace_m: f64,
    /// RMS tire dynamic load coefficient `(zu − zr)/Δt`, –.
    pub tire_load_coefficient: f64,
    /// RMS road displacement, m.
    pub road_m: f64,
}

/// Solves `A·P + P·Aᵀ + ½·B·Bᵀ = 0` for the random-road corner and returns the RMS values.
/// `road_gain` is `2π·n0·sqrt(Gq(n0)·V)` and `road_pole` `2π·f0` (see `road`).
pub fn stationary_rms(c: &LinearCorner, road_pole: f64, road_gain: f64) -> Option<StationaryRms> {
    let LinearCorner {
        ms,
        mu,
        ks,
        cs,
        kt,
        ct,
    } = *c;
    #[rustfmt::skip]
    let a = Matrix5::new(
        0.0, 1.0, 0.0, 0.0, 0.0,
        -ks / ms, -cs / ms, ks / ms, cs / ms, 0.0,
        0.0, 0.0, 0.0, 1.0, 0.0,
        ks / mu, cs / mu, -(ks + kt) / mu, -(cs + ct) / mu, (kt + ct * (-road_pole)) / mu,
        0.0, 0.0, 0.0, 0.0, -road_pole,
    );
    // zr' = -pole·zr + gain·w enters zu'' through ct·zr' as well.
    let b = Vector5::new(0.0, 0.0, 0.0, ct * road_gain / mu, road_gain);
    let p = lyapunov5(&a, &(b * b.transpose() * 0.5))?;
    let quad = |v: &Vector5<f64>| (v.transpose() * p * v)[(0, 0)].max(0.0).sqrt();
    let acc = Vector5::new(-ks / ms, -cs / ms, ks / ms, cs / ms, 0.0);
    let ws = Vector5::new(1.0, 0.0, -1.0, 0.0, 0.0);
    let dt = c.static_tire_deflection_m();
    let tire = Vector5::new(0.0, 0.0, 1.0 / dt, 0.0, -1.0 / dt);
    let road = Vector5::new(0.0, 0.0, 0.0, 0.0, 1.0);
    Some(StationaryRms {
        sprung_acceleration_m_s2: quad(&acc),
        workspace_m: quad(&ws),
        tire_load_coefficient: quad(&tire),
        road_m: quad(&road),
    })
}

/// [`stationary_rms`] with the tire following the road enveloped by `e' = (zr − e)/τ`
/// (docs/model.md §3.5, §7.1): the 6-state system `[zs, zs', zu, zu', zr, e]`, the tire
/// reading `e` and `e'`, the load coefficient `(zu − e)/Δt`; `road_m` is the RMS of `e`.
pub fn stationary_rms_enveloped(
    c: &LinearCorner,
    road_pole: f64,
    road_gain: f64,
    tau_s: f64,
) -> Option<StationaryRms> {
    let LinearCorner {
        ms,
        mu,
        ks,
        cs,
        kt,
        ct,
    } = *c;
    let it = 1.0 / tau_s;
    // e' = (zr − e)/τ: no white noise enters the tire through ct any more.
    #[rustfmt::skip]
    let a = DMatrix::from_row_slice(6, 6, &[
        0.0, 1.0, 0.0, 0.0, 0.0, 0.0,
        -ks / ms, -cs / ms, ks / ms, cs / ms, 0.0, 0.0,
        0.0, 0.0, 0.0, 1.0, 0.0, 0.0,
        ks / mu, cs / mu, -(ks + kt) / mu, -(cs + ct) / mu, ct * it / mu, (kt - ct * it) / mu,
        0.0, 0.0, 0.0, 0.0, -road_pole, 0.0,
        0.0, 0.0, 0.0, 0.0, it, -it,
    ]);
    let b = DVector::from_row_slice(&[0.0, 0.0, 0.0, 0.0, road_gain, 0.0]);
    let p = lyapunov(&a, &(&b * b.transpose() * 0.5))?;
    let quad = |v: &[f64]| {
        let v = DVector::from_row_slice(v);
        (v.transpose() * &p * &v)[(0, 0)].max(0.0).sqrt()
    };
    let dt = c.static_tire_deflection_m();
    Some(StationaryRms {
        sprung_acceleration_m_s2: quad(&[-ks / ms, -cs / ms, ks / ms, cs / ms, 0.0, 0.0]),
        workspace_m: quad(&[1.0, 0.0, -1.0, 0.0, 0.0, 0.0]),
        tire_load_coefficient: quad(&[0.0, 0.0, 1.0 / dt, 0.0, 0.0, -1.0 / dt]),
        road_m: quad(&[0.0, 0.0, 0.0, 0.0, 0.0, 1.0]),
    })
}

/// Stationary RMS on the random part of the road: for a hybrid road the time-weighted
/// mean square over its segments, through the tire's envelope when the road has a contact
/// length. `None` for deterministic roads.
pub fn stationary_rms_on(
    road: &Road,
    corner: &LinearCorner,
    speed_m_s: f64,
) -> Option<StationaryRms> {
    let parts: Vec<(Grade, f64)> = match &road.kind {
        RoadKind::Random { grade } | RoadKind::RandomPulse { grade, .. } => vec![(*grade, 1.0)],
        RoadKind::Hybrid { segments } => segments.iter().map(|s| (s.grade, s.duration_s)).collect(),
        _ => return None,
    };
    let total: f64 = parts.iter().map(|p| p.1).sum();
    let mut ms = [0.0; 4];
    for (g, w) in parts {
        let r = match road.envelope_time_constant_s(speed_m_s) {
            None => stationary_rms(corner, road_pole(), road_gain(g, speed_m_s))?,
            Some(tau) => {
                stationary_rms_enveloped(corner, road_pole(), road_gain(g, speed_m_s), tau)?
            }
        };
        let v = [
            r.sprung_acceleration_m_s2,
            r.workspace_m,
            r.tire_load_coefficient,
            r.road_m,
        ];
        for (m, x) in ms.iter_mut().zip(v) {
            *m += w / total * x * x;
        }
    }
    Some(StationaryRms {
        sprung_acceleration_m_s2: ms[0].sqrt(),
        workspace_m: ms[1].sqrt(),
        tire_load_coefficient: ms[2].sqrt(),
        road_m: ms[3].sqrt(),
    })
}

/// `A·P + P·Aᵀ + Q = 0` for any size, by the Kronecker form (see [`lyapunov5`]).
fn lyapunov(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = a.nrows();
    let mut k = DMatrix::<f64>::zeros(n * n, n * n);
    for i in 0..n {
        for j in 0..n {
            let row = j * n + i;
            for m in 0..n {
                k[(row, j * n + m)] += a[(i, m)];
                k[(row, m * n + i)] += a[(j, m)];
            }
        }
    }
    let rhs = DVector::from_iterator(n * n, q.iter().map(|v| -v));
    let sol = k.lu().solve(&rhs)?;
    let p = DMatrix::from_column_slice(n, n, sol.as_slice());
    Some((&p + p.transpose()) * 0.5)
}

/// `A·P + P·Aᵀ + Q = 0` by the Kronecker form `(I⊗A + A⊗I) vec P = −vec Q`.
fn lyapunov5(a: &Matrix5<f64>, q: &Matrix5<f64>) -> Option<Matrix5<f64>> {
    let n = 5;
    let mut k = DMatrix::<f64>::zeros(n * n, n * n);
    // vec is column-major: index (i, j) -> j*n + i.
    for i in 0..n {
        for j in 0..n {
            let row = j * n + i;
            for m in 0..n {
                k[(row, j * n + m)] += a[(i, m)]; // (A P)_{ij} = Σ_m A_im P_mj
                k[(row, m * n + i)] += a[(j, m)]; // (P Aᵀ)_{ij} = Σ_m P_im A_jm
            }
        }
    }
    let rhs = DVector::from_iterator(n * n, q.iter().map(|v| -v));
    let sol = k.lu().solve(&rhs)?;
    let p = Matrix5::from_iterator(sol.iter().copied());
    Some((p + p.transpose()) * 0.5)
}
