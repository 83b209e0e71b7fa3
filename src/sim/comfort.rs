//! Ride comfort per ISO 2631-1 (docs/model.md §4, "beyond the paper"): the vertical frequency
//! weighting `Wk = Hh·Hl·Ht·Hs`, applied in the time domain as four biquads obtained by the
//! bilinear transform, each pre-warped at its own characteristic frequency.

use nalgebra::Complex;
use std::f64::consts::TAU;

/// Band limits, a–v transition and upward step of Wk (ISO 2631-1 Table A.2).
const F1: f64 = 0.4;
const Q1: f64 = 0.71;
const F2: f64 = 100.0;
const Q2: f64 = 0.71;
const F3: f64 = 12.5;
const F4: f64 = 12.5;
const Q4: f64 = 0.63;
const F5: f64 = 2.37;
const Q5: f64 = 0.91;
const F6: f64 = 3.35;
const Q6: f64 = 0.91;

/// An analog second-order section `(b2 s² + b1 s + b0) / (a2 s² + a1 s + a0)` and the
/// angular frequency to pre-warp it at.
#[derive(Debug, Clone, Copy)]
struct Analog {
    b: [f64; 3],
    a: [f64; 3],
    warp: f64,
}

fn sections() -> [Analog; 4] {
    let (w1, w2, w3, w4, w5, w6) = (TAU * F1, TAU * F2, TAU * F3, TAU * F4, TAU * F5, TAU * F6);
    let g = (w5 / w6).powi(2);
    [
        // Hh: band-limiting high-pass.
        Analog {
            b: [0.0, 0.0, 1.0],
            a: [w1 * w1, w1 / Q1, 1.0],
            warp: w1,
        },
        // Hl: band-limiting low-pass.
        Analog {
            b: [w2 * w2, 0.0, 0.0],
            a: [w2 * w2, w2 / Q2, 1.0],
            warp: w2,
        },
        // Ht: acceleration–velocity transition.
        Analog {
            b: [1.0, 1.0 / w3, 0.0],
            a: [1.0, 1.0 / (Q4 * w4), 1.0 / (w4 * w4)],
            warp: w4,
        },
        // Hs: upward step.
        Analog {
            b: [g, g / (Q5 * w5), g / (w5 * w5)],
            a: [1.0, 1.0 / (Q6 * w6), 1.0 / (w6 * w6)],
            warp: w6,
        },
    ]
}

/// The analog Wk magnitude at `f_hz` (the definition the digital filter approximates).
pub fn wk_magnitude_analog(f_hz: f64) -> f64 {
    let s = Complex::new(0.0, TAU * f_hz);
    sections()
        .iter()
        .map(|sec| {
            let num = s * s * sec.b[2] + s * sec.b[1] + sec.b[0];
            let den = s * s * sec.a[2] + s * sec.a[1] + sec.a[0];
            (num / den).norm()
        })
        .product()
}

/// A digital biquad `(b0 + b1 z⁻¹ + b2 z⁻²)/(1 + a1 z⁻¹ + a2 z⁻²)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Biquad {
    pub b0: f64,
    pub b1: f64,
    pub b2: f64,
    pub a1: f64,
    pub a2: f64,
}

impl Biquad {
    fn bilinear(sec: &Analog, dt: f64) -> Self {
        let k = sec.warp / (0.5 * sec.warp * dt).tan();
        let k2 = k * k;
        let [b0, b1, b2] = sec.b;
        let [a0, a1, a2] = sec.a;
        let d0 = a2 * k2 + a1 * k + a0;
        Self {
            b0: (b2 * k2 + b1 * k + b0) / d0,
            b1: 2.0 * (b0 - b2 * k2) / d0,
            b2: (b2 * k2 - b1 * k + b0) / d0,
            a1: 2.0 * (a0 - a2 * k2) / d0,
            a2: (a2 * k2 - a1 * k + a0) / d0,
        }
    }

    fn response(&self, f_hz: f64, dt: f64) -> Complex<f64> {
        let zi = Complex::from_polar(1.0, -TAU * f_hz * dt);
        let num = Complex::new(self.b0, 0.0) + zi * self.b1 + zi * zi * self.b2;
        let den = Complex::new(1.0, 0.0) + zi * self.a1 + zi * zi * self.a2;
        num / den
    }
}

/// Wk as four digital biquads at the step `dt`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WkFilter {
    pub sections: [Biquad; 4],
}

impl WkFilter {
    pub fn new(dt: f64) -> Self {
        let s = sections();
        Self {
            sections: [0, 1, 2, 3].map(|i| Biquad::bilinear(&s[i], dt)),
        }
    }

    /// |Wk| of the digital filter at `f_hz` (must be below the Nyquist frequency).
    pub fn magnitude(&self, f_hz: f64, dt: f64) -> f64 {
        self.sections
            .iter()
            .map(|b| b.response(f_hz, dt).norm())
            .product()
    }
}

/// ISO 2631-1 Annex C comfort band of a weighted RMS acceleration.
pub fn comfort_band(aw_m_s2: f64) -> &'static str {
    match aw_m_s2 {
        a if a < 0.315 => "not uncomfortable",
        a if a < 0.63 => "a little uncomfortable",
        a if a < 1.0 => "fairly uncomfortable",
        a if a < 1.6 => "uncomfortable",
        a if a < 2.5 => "very uncomfortable",
        _ => "extremely uncomfortable",
    }
}
