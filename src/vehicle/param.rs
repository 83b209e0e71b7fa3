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
            Param::Damping => s.mean_damping_ns_per_m() / 1e3,
            Param::Ratio => s.ratio(),
        }
    }
}

/// A parameter of one axle of a two-axle vehicle: what a vehicle's sweep varies and its map
/// spans (`front_stiffness`, …, `rear_ratio`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct AxleParam {
    pub axle: super::Axle,
    pub param: Param,
}

impl AxleParam {
    /// The six, front first.
    pub const ALL: [AxleParam; 6] = {
        use super::Axle::{Front, Rear};
        [
            AxleParam::new(Front, Param::Stiffness),
            AxleParam::new(Front, Param::Damping),
            AxleParam::new(Front, Param::Ratio),
            AxleParam::new(Rear, Param::Stiffness),
            AxleParam::new(Rear, Param::Damping),
            AxleParam::new(Rear, Param::Ratio),
        ]
    };

    pub const fn new(axle: super::Axle, param: Param) -> Self {
        AxleParam { axle, param }
    }

    /// As the scenario writes it: `front_stiffness`.
    pub fn name(self) -> String {
        format!("{}_{}", self.axle.as_str(), self.param.as_str())
    }

    /// The parameter named `s` (`rear_damping`).
    pub fn parse(s: &str) -> Option<AxleParam> {
        AxleParam::ALL.into_iter().find(|p| p.name() == s)
    }

    /// The axle both parameters are on, if one: what a map of `self` × `other` sweeps
    /// (`None` for a front × rear map).
    pub fn common_axle(self, other: AxleParam) -> Option<super::Axle> {
        (self.axle == other.axle).then_some(self.axle)
    }

    /// Its value in the parameter's unit in a design of both axles.
    pub fn value(self, d: &super::two_axle::AxleDesigns) -> f64 {
        self.param.value(d.get(self.axle))
    }
}

impl serde::Serialize for AxleParam {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.name())
    }
}
