//! The linear corner in the frequency domain (docs/model.md §2, §6): partial frequencies and
//! damping ratios, the modes labelled by their eigenvectors, the transmissibility.

use nalgebra::{Complex, Matrix4};

use super::{G, Load, Suspension, Vehicle};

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
            cs: vehicle.linear_damping_ns_per_m(suspension),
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

    /// Body and wheel-hop modes from the eigenvalues of the state matrix, each labelled by its
    /// eigenvector: the body mode is the one in which the sprung mass moves most (the larger
    /// [`LinearCorner::sprung_share`], averaged over an overdamped pair's two roots), never by
    /// frequency order, which swaps them on a soft, heavily damped corner where one mode's
    /// roots turn real.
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
        // (mode, the sprung mass's share of the motion)
        let mut modes: Vec<(Mode, f64)> = complex
            .iter()
            .map(|l| {
                let wn = l.norm();
                let mode = Mode {
                    frequency_hz: wn / std::f64::consts::TAU,
                    damping_ratio: -l.re / wn,
                    overdamped: false,
                    damped_frequency_hz: l.im.abs() / std::f64::consts::TAU,
                    decay_rate_per_s: -l.re,
                };
                (mode, self.sprung_share(*l))
            })
            .collect();
        real.sort_by(|a, b| b.total_cmp(a)); // slowest (closest to zero) first
        for pair in real.chunks(2) {
            let (l1, l2) = (pair[0], *pair.get(1).unwrap_or(&pair[0]));
            let wn = (l1 * l2).abs().sqrt();
            let mode = Mode {
                frequency_hz: wn / std::f64::consts::TAU,
                damping_ratio: -(l1 + l2) / (2.0 * wn.max(1e-300)),
                overdamped: true,
                damped_frequency_hz: 0.0,
                decay_rate_per_s: -l1,
            };
            let share = 0.5
                * (self.sprung_share(Complex::new(l1, 0.0))
                    + self.sprung_share(Complex::new(l2, 0.0)));
            modes.push((mode, share));
        }
        let body = modes
            .iter()
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .expect("a corner has two modes");
        let hop = modes
            .iter()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .expect("a corner has two modes");
        Modes {
            body: body.0,
            wheel_hop: hop.0,
        }
    }

    /// The sprung mass's share `ms·|zs|² / (ms·|zs|² + mu·|zu|²)` of the motion of the mode
    /// shape of eigenvalue `l` (its kinetic energy in the sprung mass, as a fraction): the
    /// shape `[zs, zu]` is the null vector of `D(l) = l²·M + l·C + K`, from the row of `D`
    /// that is not (numerically) zero.
    pub fn sprung_share(&self, l: Complex<f64>) -> f64 {
        let [d11, d12, d22] = self.dynamic_stiffness(l);
        // D·x = 0: x = [−d12, d11] from the first row, or [d22, −d12] from the second.
        let (zs, zu) = if d11.norm() + d12.norm() >= d12.norm() + d22.norm() {
            (d12.norm(), d11.norm())
        } else {
            (d22.norm(), d12.norm())
        };
        let (es, eu) = (self.ms * zs * zs, self.mu * zu * zu);
        es / (es + eu).max(1e-300)
    }

    /// `D(s) = s²·M + s·C + K` of `[zs, zu]` as `[D11, D12, D22]` (`D21 = D12`): the modes'
    /// shapes (its null vectors) and the transmissibility (its inverse) both read it.
    fn dynamic_stiffness(&self, s: Complex<f64>) -> [Complex<f64>; 3] {
        let Self {
            ms,
            mu,
            ks,
            cs,
            kt,
            ct,
        } = *self;
        [
            s * s * ms + s * cs + ks,
            -(s * cs + ks),
            s * s * mu + s * (cs + ct) + ks + kt,
        ]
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
        // Laplace domain, zr = 1:
        //  (ms s² + cs s + ks) Zs - (cs s + ks) Zu = 0
        //  -(cs s + ks) Zs + (mu s² + (cs+ct) s + ks + kt) Zu = (ct s + kt)
        let [a11, a12, a22] = self.dynamic_stiffness(s);
        let rhs = s * self.ct + self.kt;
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
