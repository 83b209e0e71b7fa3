//! The design parameters of a suspension: what a stage sweeps and a map spans.

use super::Suspension;

/// A design parameter: what a stage sweeps and a map spans.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Param {
    Stiffness,
    Damping,
    Ratio,
}

impl Param {
    pub const ALL: [Param; 3] = [Param::Stiffness, Param::Damping, Param::Ratio];

    pub fn as_str(self) -> &'static str {
        match self {
            Param::Stiffness => "stiffness",
            Param::Damping => "damping",
            Param::Ratio => "ratio",
        }
    }

    /// Unit of the value as reported.
    pub fn unit(self) -> &'static str {
        match self {
            Param::Stiffness => "N/mm",
            Param::Damping => "N·s/mm",
            Param::Ratio => "-",
        }
    }

    /// The quantity in words.
    pub fn words(self) -> &'static str {
        match self {
            Param::Stiffness => "stiffness",
            Param::Damping => "damping (geometric mean of tension and compression)",
            Param::Ratio => "tension/compression ratio",
        }
    }

    /// The value of a design in the parameter's unit.
    pub fn value(self, s: &Suspension) -> f64 {
        match self {
            Param::Stiffness => s.stiffness_n_per_m / 1e3,
            Param::Damping => {
                (s.tension_damping_ns_per_m * s.compression_damping_ns_per_m).sqrt() / 1e3
            }
            Param::Ratio => s.ratio(),
        }
    }
}
