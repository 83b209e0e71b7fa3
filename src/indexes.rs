//! The seven performance indexes of docs/model.md §4, from the statistics of an empty-load run and
//! a full-load run of the same design on the same road. Pure functions, SI units.

use crate::sim::RunStats;

/// Index1–7 of one design at one speed and seed, SI units (m/s², –, m).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Indexes {
    /// RMS sprung acceleration, empty, m/s².
    pub index1: f64,
    /// RMS sprung acceleration, full, m/s².
    pub index2: f64,
    /// RMS tire dynamic load coefficient, empty, –.
    pub index3: f64,
    /// Minimum suspension deformation `max_t(zs − zu) − Δ_E`, empty, m (must be < 0).
    pub index4: f64,
    /// Maximum suspension deformation `min_t(zs − zu) − Δ_F`, full, m (must be > −travel).
    pub index5: f64,
    /// RMS suspension workspace, empty, m.
    pub index6: f64,
    /// RMS suspension workspace, full, m.
    pub index7: f64,
}

impl Indexes {
    pub fn new(empty: &RunStats, full: &RunStats) -> Self {
        Self {
            index1: empty.rms_sprung_acceleration_m_s2,
            index2: full.rms_sprung_acceleration_m_s2,
            index3: empty.rms_tire_load_coefficient,
            index4: empty.max_workspace_m - empty.static_deflection_m,
            index5: full.min_workspace_m - full.static_deflection_m,
            index6: empty.rms_workspace_m,
            index7: full.rms_workspace_m,
        }
    }

    /// The indexes as an array, Index1 first.
    pub fn to_array(&self) -> [f64; 7] {
        [self.index1, self.index2, self.index3, self.index4, self.index5, self.index6, self.index7]
    }
}

/// Names, units (as written in tables) and meaning of Index1–7.
pub const INDEX_INFO: [(&str, &str, &str); 7] = [
    ("index1", "m/s2", "RMS sprung-mass acceleration, empty"),
    ("index2", "m/s2", "RMS sprung-mass acceleration, full"),
    ("index3", "-", "RMS tire dynamic load coefficient (zu - zr)/static tire deflection, empty"),
    ("index4", "mm", "minimum suspension deformation max_t(zs - zu) - static deflection, empty (must be < 0)"),
    ("index5", "mm", "maximum suspension deformation min_t(zs - zu) - static deflection, full (must be > -travel)"),
    ("index6", "mm", "RMS suspension workspace zs - zu, empty"),
    ("index7", "mm", "RMS suspension workspace zs - zu, full"),
];

/// Index values in the units of [`INDEX_INFO`] (m/s², –, mm).
pub fn engineering_units(ix: &Indexes) -> [f64; 7] {
    let a = ix.to_array();
    [a[0], a[1], a[2], a[3] * 1e3, a[4] * 1e3, a[5] * 1e3, a[6] * 1e3]
}
