//! The one place a unit is converted.

/// A travel speed. Scenarios, tables and figures give it in km/h; the physics runs in m/s.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd, Default)]
pub struct Speed {
    kmh: f64,
}

impl Speed {
    pub const fn from_kmh(kmh: f64) -> Self {
        Self { kmh }
    }

    pub fn from_m_s(m_s: f64) -> Self {
        Self { kmh: m_s * 3.6 }
    }

    pub const fn kmh(self) -> f64 {
        self.kmh
    }

    pub fn m_s(self) -> f64 {
        self.kmh / 3.6
    }
}

/// The fastest of some speeds in km/h (0 for none), in m/s.
pub fn max_m_s(speeds_kmh: &[f64]) -> f64 {
    Speed::from_kmh(speeds_kmh.iter().copied().fold(0.0, f64::max)).m_s()
}

/// The slowest of some speeds in km/h (infinite for none), in m/s.
pub fn min_m_s(speeds_kmh: &[f64]) -> f64 {
    Speed::from_kmh(speeds_kmh.iter().copied().fold(f64::INFINITY, f64::min)).m_s()
}
