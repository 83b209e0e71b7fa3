//! Quarter-vehicle parameters, load cases and the frequency domain (docs/model.md §1–2).
//!
//! Everything here is SI (kg, N/m, N·s/m, Hz). The functions are plain functions of the
//! parameters: no simulation, no I/O.

pub mod corner;

mod frequency;
mod param;
mod stationary;
pub mod two_axle;

pub use frequency::{
    FrequencySummary, LinearCorner, Mode, Modes, Transmissibility, partial_damping_ratio,
    partial_frequency_hz,
};
pub use param::{AxleParam, Param};
pub use stationary::{StationaryRms, stationary_rms, stationary_rms_enveloped, stationary_rms_on};

use crate::error::ParamError;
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

/// A vehicle's layout: which corners (wheel stations) it has. The paper's quarter car is the
/// layout with one corner, on no named axle; a layout with axles names each corner by its
/// [`Axle`], and the tables write that name in their `axle` column (null for the quarter car).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Layout {
    /// One corner carrying its share of the sprung mass (docs/model.md §1).
    #[default]
    Quarter,
}

impl Layout {
    pub fn as_str(self) -> &'static str {
        match self {
            Layout::Quarter => "quarter",
        }
    }
    /// The corners of the layout, in table order: `None` is the quarter car's one corner.
    pub fn corners(self) -> &'static [Option<Axle>] {
        match self {
            Layout::Quarter => &[None],
        }
    }
}

/// The axle a corner belongs to, on a layout with axles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Axle {
    Front,
    Rear,
}

impl Axle {
    pub const ALL: [Axle; 2] = [Axle::Front, Axle::Rear];
    pub fn as_str(self) -> &'static str {
        match self {
            Axle::Front => "front",
            Axle::Rear => "rear",
        }
    }
    /// The axle named `s` (as written in the tables).
    pub fn parse(s: &str) -> Option<Axle> {
        Axle::ALL.into_iter().find(|a| a.as_str() == s)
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
        Self {
            empty,
            full: f(Load::Full),
        }
    }
    pub fn get(&self, load: Load) -> &T {
        match load {
            Load::Empty => &self.empty,
            Load::Full => &self.full,
        }
    }
    pub fn map<U>(&self, mut f: impl FnMut(&T) -> U) -> PerLoad<U> {
        PerLoad {
            empty: f(&self.empty),
            full: f(&self.full),
        }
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
    /// This vehicle's layout: the paper's quarter car, one corner.
    pub fn layout(&self) -> Layout {
        Layout::Quarter
    }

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
    /// `ks`, or for a levelled spring at empty load `ks·msE/msF` (docs/model.md §8.5), or
    /// for a measured spring its tangent rate at that load's static deflection (§8.10).
    pub fn stiffness_at(&self, ks: f64, load: Load) -> f64 {
        if let Some(t) = &self.corner.spring_table {
            return t.tangent_rate(ks, self.sprung_mass_kg(load));
        }
        match (self.corner.spring, load) {
            (SpringKind::Levelled, Load::Empty) => {
                ks * self.sprung_mass_empty_kg / self.sprung_mass_full_kg
            }
            _ => ks,
        }
    }

    /// The static suspension deflection at `load` of the design of stiffness `ks`, m:
    /// `ms·g/k` with the stiffness acting at that load, or where a measured spring carries
    /// the load on its curve (§8.10).
    pub fn static_deflection_m(&self, ks: f64, load: Load) -> f64 {
        let ms = self.sprung_mass_kg(load);
        match &self.corner.spring_table {
            Some(t) => t.static_deflection_m(ks, ms),
            None => ms * G / self.stiffness_at(ks, load),
        }
    }

    /// The equivalent linear damping of the design for the frequency domain, N·s/m: the
    /// arithmetic mean of its two coefficients, or of a measured damper's slopes at zero
    /// velocity (docs/model.md §1, §8.10).
    pub fn linear_damping_ns_per_m(&self, s: &Suspension) -> f64 {
        match &self.corner.damper_table {
            Some(t) => {
                let (a, b) =
                    t.zero_slopes(s.tension_damping_ns_per_m, s.compression_damping_ns_per_m);
                0.5 * (a + b)
            }
            None => s.equivalent_damping_ns_per_m(),
        }
    }

    /// The steepest spring rate and damping of a design of stiffness `ks` and damping `c`
    /// anywhere on its measured parts' curves (for the step-size check), N/m and N·s/m: `None`
    /// where the corner has no measured part.
    pub fn steepest_rates(&self, ks: f64, c: f64) -> Option<(f64, f64)> {
        let corner = &self.corner;
        if corner.spring_table.is_none() && corner.damper_table.is_none() {
            return None;
        }
        let k = corner
            .spring_table
            .map_or(ks, |t| t.scale(ks) * t.curve.max_slope());
        let d = corner
            .damper_table
            .map_or(c, |t| c * t.max_slope_per_coefficient());
        Some((k, d))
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

    /// The geometric mean `sqrt(c_t·c_c)`, the damping level a ratio is split about
    /// ([`Suspension::with_ratio`]); exactly `c` for a symmetric damper.
    pub fn mean_damping_ns_per_m(&self) -> f64 {
        let (t, c) = (
            self.tension_damping_ns_per_m,
            self.compression_damping_ns_per_m,
        );
        if t == c { t } else { (t * c).sqrt() }
    }

    /// The damping level and its split in words, as the stages hold it: `31.43 N·s/mm
    /// (symmetric)`, or `38.96 N·s/mm (geometric mean), ratio 2.007` (a measured damper's
    /// start).
    pub fn damping_words(&self) -> String {
        let c = self.mean_damping_ns_per_m() / 1e3;
        if self.tension_damping_ns_per_m == self.compression_damping_ns_per_m {
            format!("{c:.2} N·s/mm (symmetric)")
        } else {
            format!("{c:.2} N·s/mm (geometric mean), ratio {:.3}", self.ratio())
        }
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
