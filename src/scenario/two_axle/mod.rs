//! A two-axle scenario (`[vehicle] layout = "two_axle"`, docs/model.md §10): the vehicle, its
//! design, its limits, the road and the run, validated into SI units.

pub mod raw;

use crate::road::Road;
use crate::road::roughness::Summary;
use crate::sim::SimConfig;
use crate::vehicle::two_axle::{AxleDesigns, TwoAxle};

/// The caps a two-axle design is judged by beyond each axle's Index4 and Index5 (each axle's
/// travel is in its [`crate::vehicle::two_axle::AxleCorner`]); the axle caps apply to each axle.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VehicleLimits {
    /// ISO 2631-1 a_w at the seat, every speed, empty and full, m/s².
    pub seat_weighted_rms_m_s2: Option<f64>,
    pub tire_load_cap: Option<f64>,
    pub bump_stop_force_cap: Option<f64>,
    pub time_off_ground_cap: Option<f64>,
}

/// A validated two-axle scenario, SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleScenario {
    pub name: String,
    pub description: String,
    pub source_text: String,
    pub vehicle: TwoAxle,
    pub designs: AxleDesigns,
    pub limits: VehicleLimits,
    pub road: Road,
    pub road_summary: Option<Summary>,
    pub speeds_kmh: Vec<f64>,
    pub durations_s: Vec<f64>,
    pub seeds: Vec<u64>,
    pub sim: SimConfig,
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

    /// Runs: speeds × seeds × 2 loads.
    pub fn total_runs(&self) -> u64 {
        self.speeds_kmh.len() as u64 * self.seeds.len() as u64 * 2
    }

    /// Vehicle-steps of the whole plan.
    pub fn total_steps(&self) -> u64 {
        (0..self.speeds_kmh.len())
            .map(|i| self.seeds.len() as u64 * 2 * self.sim_at(i).steps())
            .sum()
    }
}
