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
        [
            self.index1,
            self.index2,
            self.index3,
            self.index4,
            self.index5,
            self.index6,
            self.index7,
        ]
    }
}

/// Name, units and meaning of one index: the one place they are written.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IndexInfo {
    /// Column name in the tables, e.g. `index1`.
    pub column: &'static str,
    /// Unit as written in table metadata (ASCII), e.g. `m/s2`.
    pub unit: &'static str,
    /// Unit as shown to people, e.g. `m/s²`.
    pub symbol: &'static str,
    /// Meaning, as written in the table metadata.
    pub description: &'static str,
    /// Short title of its plot, e.g. `RMS sprung acc., empty`.
    pub title: &'static str,
    /// Factor from SI to the table unit (1 or 1000).
    pub scale: f64,
}

impl IndexInfo {
    /// `Index1` … `Index7`.
    pub fn name(&self) -> String {
        let mut s = self.column.to_string();
        s[..1].make_ascii_uppercase();
        s
    }
}

/// Index1–7: names, units and meaning.
pub const INDEX_INFO: [IndexInfo; 7] = [
    IndexInfo {
        column: "index1",
        unit: "m/s2",
        symbol: "m/s²",
        description: "RMS sprung-mass acceleration, empty",
        title: "RMS sprung acc., empty",
        scale: 1.0,
    },
    IndexInfo {
        column: "index2",
        unit: "m/s2",
        symbol: "m/s²",
        description: "RMS sprung-mass acceleration, full",
        title: "RMS sprung acc., full",
        scale: 1.0,
    },
    IndexInfo {
        column: "index3",
        unit: "-",
        symbol: "–",
        description: "RMS tire dynamic load coefficient (zu - zr)/static tire deflection, empty",
        title: "RMS tire load coeff., empty",
        scale: 1.0,
    },
    IndexInfo {
        column: "index4",
        unit: "mm",
        symbol: "mm",
        description: "minimum suspension deformation max_t(zs - zu) - static deflection, empty (limit: < 0)",
        title: "min. deformation, empty",
        scale: 1e3,
    },
    IndexInfo {
        column: "index5",
        unit: "mm",
        symbol: "mm",
        description: "maximum suspension deformation min_t(zs - zu) - static deflection, full (limit: > -travel)",
        title: "max. deformation, full",
        scale: 1e3,
    },
    IndexInfo {
        column: "index6",
        unit: "mm",
        symbol: "mm",
        description: "RMS suspension workspace zs - zu, empty",
        title: "RMS workspace, empty",
        scale: 1e3,
    },
    IndexInfo {
        column: "index7",
        unit: "mm",
        symbol: "mm",
        description: "RMS suspension workspace zs - zu, full",
        title: "RMS workspace, full",
        scale: 1e3,
    },
];

/// Index values in the units of [`INDEX_INFO`] (m/s², –, mm).
pub fn engineering_units(ix: &Indexes) -> [f64; 7] {
    let a = ix.to_array();
    std::array::from_fn(|i| a[i] * INDEX_INFO[i].scale)
}

/// Indexes from values in the units of [`INDEX_INFO`] (the inverse of [`engineering_units`]).
pub fn from_engineering_units(v: [f64; 7]) -> Indexes {
    let si: [f64; 7] = std::array::from_fn(|i| v[i] / INDEX_INFO[i].scale);
    Indexes {
        index1: si[0],
        index2: si[1],
        index3: si[2],
        index4: si[3],
        index5: si[4],
        index6: si[5],
        index7: si[6],
    }
}
