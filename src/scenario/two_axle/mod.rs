//! A two-axle scenario (`[vehicle] layout = "two_axle"`, docs/model.md §10): the vehicle, its
//! design, its limits, the road and the run, validated into SI units.

pub mod raw;

use crate::road::Road;
use crate::road::roughness::Summary;
use crate::scenario::Initial;
use crate::sim::SimConfig;
use crate::vehicle::two_axle::{AxleDesigns, TwoAxle};
use crate::vehicle::{Axle, AxleParam};

/// The caps a two-axle design is judged by beyond each axle's Index4 and Index5 (each axle's
/// travel is in its [`crate::vehicle::two_axle::AxleCorner`]); the axle caps apply to each axle.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VehicleLimits {
    /// ISO 2631-1 a_w at the seat, every speed, empty and full, m/s².
    pub seat_weighted_rms_m_s2: Option<f64>,
    pub tire_load_cap: Option<f64>,
    pub bump_stop_force_cap: Option<f64>,
    pub time_off_ground_cap: Option<f64>,
    /// `limits.relative_damage`: each axle's pseudo-damage per km over the initial
    /// selection's, either load, each force counted.
    pub relative_damage_cap: Option<f64>,
}

/// What a two-axle scenario runs (docs/model.md §10.7).
#[derive(Debug, Clone, PartialEq)]
pub enum VehiclePlan {
    /// `[design.front]` and `[design.rear]`: one design at every speed, seed and load.
    Design,
    /// `[matching]`: the three stages, each sweeping its parameter on each axle in turn.
    Matching(VehicleMatching),
    /// `[map]` alone, around the initial selection.
    MapOnly,
}

/// `[matching]` of a two-axle vehicle.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleMatching {
    /// The order in which each stage sweeps the axles.
    pub axles: [Axle; 2],
    pub stiffness_coefficients: Vec<f64>,
    pub damping_coefficients: Vec<f64>,
    pub ratios: Vec<f64>,
}

/// What the objective's comfort terms measure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Objective {
    /// The seat's ISO 2631-1 a_w, empty and full.
    Seat,
    /// The body's vertical RMS acceleration at its centre of gravity, empty and full.
    Body,
}

impl Objective {
    pub fn as_str(self) -> &'static str {
        match self {
            Objective::Seat => "seat",
            Objective::Body => "body",
        }
    }
}

/// `[map]` of a two-axle vehicle: two of the six axle parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleMapSpec {
    pub x: AxleParam,
    pub y: AxleParam,
    /// Coefficients of the axle's `k0` or `c0`, or ratio values, ascending.
    pub x_coefficients: Vec<f64>,
    pub y_coefficients: Vec<f64>,
    /// Values given for parameters not mapped, as the axes take them; the others stay at the
    /// stages' choice (or the initial selection, ratio 1, without stages).
    pub fixed: Vec<(AxleParam, f64)>,
}

impl VehicleMapSpec {
    pub fn points(&self) -> usize {
        self.x_coefficients.len() * self.y_coefficients.len()
    }
}

/// Each axle's initial selection (`[initial]`), per corner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxleInitial {
    pub front: Initial,
    pub rear: Initial,
}

impl AxleInitial {
    pub fn get(&self, axle: Axle) -> &Initial {
        match axle {
            Axle::Front => &self.front,
            Axle::Rear => &self.rear,
        }
    }

    /// `k0` and `c0` on both axles, ratio 1: where the stages and a map start.
    pub fn designs(&self) -> AxleDesigns {
        let d = |i: &Initial| i.design();
        AxleDesigns {
            front: d(&self.front),
            rear: d(&self.rear),
        }
    }

    /// The value in its unit of a coefficient of `p` as the grids take it.
    pub fn value_of(&self, p: AxleParam, a: f64) -> f64 {
        self.get(p.axle).value_of(p.param, a)
    }
}

/// A validated two-axle scenario, SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleScenario {
    pub name: String,
    pub description: String,
    pub source_text: String,
    pub vehicle: TwoAxle,
    /// The design evaluated (`[design]`), else where the plan starts (the initial selection).
    pub designs: AxleDesigns,
    pub plan: VehiclePlan,
    /// `[initial]`: with `[matching]` or `[map]`.
    pub initial: Option<AxleInitial>,
    pub map: Option<VehicleMapSpec>,
    pub objective: Objective,
    /// Of comfort empty, comfort full and road holding.
    pub weights: [f64; 3],
    pub feasible_share: f64,
    pub limits: VehicleLimits,
    /// `[damage]`: the load cycles counted on each axle's corner (docs/model.md §11).
    pub damage: Option<crate::scenario::Damage>,
    pub road: Road,
    pub road_summary: Option<Summary>,
    pub speeds_kmh: Vec<f64>,
    pub durations_s: Vec<f64>,
    pub seeds: Vec<u64>,
    pub sim: SimConfig,
    /// The text of each measured part's file read, by its name as written.
    pub part_files: std::collections::BTreeMap<String, String>,
    /// Where each axle's measured parts are written (by `Axle as usize`).
    pub part_sources: [crate::scenario::PartSources; 2],
}

impl VehicleScenario {
    /// The settings of the runs at speed number `speed`.
    pub fn sim_at(&self, speed: usize) -> SimConfig {
        SimConfig {
            duration_s: self
                .durations_s
                .get(speed)
                .copied()
                .unwrap_or(self.sim.duration_s),
            ..self.sim
        }
    }

    /// What the runs at speed `speed` (an index of `speeds_kmh`) count, if `[damage]` asks.
    pub fn damage_at(&self, speed: usize) -> Option<crate::sim::DamageCount> {
        self.damage
            .as_ref()
            .map(|d| d.count_at(self.speeds_kmh[speed]))
    }

    /// Designs the plan evaluates: each sweep's points, the map's, and the design it ends
    /// with (evaluated again, traced, with its frequency domain).
    pub fn total_points(&self) -> u64 {
        let stages = match &self.plan {
            VehiclePlan::Design => 0,
            VehiclePlan::Matching(m) => {
                2 * (m.stiffness_coefficients.len() + m.damping_coefficients.len() + m.ratios.len())
            }
            VehiclePlan::MapOnly => 0,
        };
        (stages + self.map.as_ref().map_or(0, |m| m.points()) + 1) as u64
    }

    /// Runs: designs × speeds × seeds × 2 loads.
    pub fn total_runs(&self) -> u64 {
        self.total_points() * self.speeds_kmh.len() as u64 * self.seeds.len() as u64 * 2
    }

    /// Vehicle-steps of the whole plan.
    pub fn total_steps(&self) -> u64 {
        self.total_points()
            * (0..self.speeds_kmh.len())
                .map(|i| self.seeds.len() as u64 * 2 * self.sim_at(i).steps())
                .sum::<u64>()
    }
}
