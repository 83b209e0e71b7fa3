//! The two-axle scenario as written (`[vehicle] layout = "two_axle"`): a serde mirror of the
//! TOML in engineering units, `deny_unknown_fields` everywhere. The sections the quarter car
//! shares (`[road]`, `[run]`, a corner's elements, a design) are the quarter car's own types.

use serde::Deserialize;

use crate::scenario::raw::{
    RawDamper, RawDesign, RawGrid, RawRoad, RawRun, RawSpring, RawStop, RawTire, RawWeights,
};

/// The layout of `[vehicle]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum RawLayout {
    /// The paper's quarter car (the default).
    Quarter,
    /// A body that heaves and pitches on a front and a rear axle (docs/model.md §10).
    TwoAxle,
}

/// A two-axle vehicle in the pitch plane, empty and full, with an optional seat.
#[derive(Debug, Clone, Deserialize, schemars::JsonSchema)]
#[serde(
    deny_unknown_fields,
    expecting = "a two-axle scenario: name, [vehicle], [vehicle.empty], [vehicle.full], [axle.front], [axle.rear], [road], [run], [design.front] and [design.rear]"
)]
pub struct RawVehicleScenario {
    pub name: String,
    #[serde(default)]
    pub description: String,
    pub vehicle: RawTwoAxleVehicle,
    pub axle: RawAxles,
    /// The driver's suspended seat (optional).
    pub seat: Option<RawSeat>,
    #[serde(default)]
    pub limits: RawVehicleLimits,
    pub road: RawRoad,
    pub run: RawRun,
    /// One design of both axles, evaluated at every speed, seed and load (stage `design`).
    pub design: Option<RawAxleDesigns>,
    /// The three stages, each sweeping its parameter on each axle in turn (docs/model.md §10.7).
    pub matching: Option<RawVehicleMatching>,
    /// A map over two of the vehicle's six parameters.
    pub map: Option<RawVehicleMap>,
    /// Each axle's initial selection (with `[matching]` or `[map]`).
    pub initial: Option<RawVehicleInitial>,
    /// Load cycles (docs/model.md §11), counted on each axle's corner.
    pub damage: Option<crate::scenario::raw::RawDamage>,
}

/// `[initial]` of a two-axle vehicle: each axle's full-load partial frequency per corner and
/// damping ratio.
#[derive(Debug, Clone, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, expecting = "an [initial] table")]
pub struct RawVehicleInitial {
    /// Target full-load partial frequency of the front corner, Hz (paper, trucks: 1.5–2.1).
    pub front_frequency_hz: Option<f64>,
    /// Target full-load partial frequency of the rear corner, Hz (paper, trucks: 1.7–2.17).
    pub rear_frequency_hz: Option<f64>,
    /// Target partial damping ratio at full load of both axles (default 0.4136).
    pub damping_ratio: Option<f64>,
    /// The front axle's own damping ratio (instead of `damping_ratio`).
    pub front_damping_ratio: Option<f64>,
    /// The rear axle's own damping ratio (instead of `damping_ratio`).
    pub rear_damping_ratio: Option<f64>,
}

/// An axle's name as a scenario writes it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum RawAxleName {
    Front,
    Rear,
}

/// The comfort the objective counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum RawObjective {
    /// The seat's a_w (the default where there is a seat).
    Seat,
    /// The body's vertical RMS acceleration at its centre of gravity.
    Body,
}

/// `[matching]` of a two-axle vehicle.
#[derive(Debug, Clone, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, expecting = "a [matching] table")]
pub struct RawVehicleMatching {
    /// The order in which each stage sweeps the axles (default `["rear", "front"]`).
    pub axles: Option<Vec<RawAxleName>>,
    /// Coefficients of the swept axle's design: `ks = k·a`.
    pub stiffness_coefficients: RawGrid,
    /// `cs = c·b`.
    pub damping_coefficients: RawGrid,
    /// Tension/compression ratios, geometric-mean split.
    pub ratios: RawGrid,
    /// `seat` (the default with a seat) or `body`.
    pub objective: Option<RawObjective>,
    /// Weights of comfort empty, comfort full and road holding (`index1`, `index2`, `index3`).
    #[serde(default)]
    pub weights: RawWeights,
    /// As the quarter car's.
    pub feasible_share: Option<f64>,
}

/// `[map]` of a two-axle vehicle: two of `front_stiffness`, `front_damping`, `front_ratio`,
/// `rear_stiffness`, `rear_damping`, `rear_ratio`.
#[derive(Debug, Clone, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, expecting = "a [map] table")]
pub struct RawVehicleMap {
    pub x: String,
    pub y: String,
    /// Coefficients of the axle's initial `k0` or `c0`, or ratio values.
    pub x_coefficients: RawGrid,
    pub y_coefficients: RawGrid,
    /// Values for parameters not mapped, as the axes take them (default: the stages'
    /// choice, or the initial selection and ratio 1).
    pub front_stiffness: Option<f64>,
    pub front_damping: Option<f64>,
    pub front_ratio: Option<f64>,
    pub rear_stiffness: Option<f64>,
    pub rear_damping: Option<f64>,
    pub rear_ratio: Option<f64>,
    /// As `[matching]`'s, for a map without `[matching]`.
    pub objective: Option<RawObjective>,
    pub feasible_share: Option<f64>,
    pub weights: Option<RawWeights>,
}

/// `[vehicle]` of a two-axle scenario.
#[derive(Debug, Clone, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, expecting = "a [vehicle] table")]
pub struct RawTwoAxleVehicle {
    pub layout: RawLayout,
    /// Distance between the axles, m.
    pub wheelbase_m: f64,
    pub empty: RawAxleLoads,
    pub full: RawAxleLoads,
}

/// One load case as weighed.
#[derive(Debug, Clone, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, expecting = "a load case table")]
pub struct RawAxleLoads {
    /// The front axle's static load, both sides, unsprung masses, seat and driver included, kg.
    pub front_axle_load_kg: f64,
    /// The rear axle's static load, kg.
    pub rear_axle_load_kg: f64,
    /// Pitch radius of gyration of the whole sprung mass (seat included) about its centre of
    /// gravity, m.
    pub pitch_radius_of_gyration_m: f64,
}

/// `[axle.front]` and `[axle.rear]`.
#[derive(Debug, Clone, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, expecting = "[axle.front] and [axle.rear]")]
pub struct RawAxles {
    pub front: RawAxle,
    pub rear: RawAxle,
}

/// One corner (wheel station) of an axle, with the quarter car's corner keys.
#[derive(Debug, Clone, Deserialize, schemars::JsonSchema)]
#[serde(
    deny_unknown_fields,
    expecting = "an [axle.front] or [axle.rear] table"
)]
pub struct RawAxle {
    /// Unsprung mass per corner (twin tires: their sum), kg.
    pub unsprung_mass_kg: f64,
    /// Tire vertical stiffness per corner, N/mm.
    pub tire_stiffness_n_per_mm: f64,
    /// Tire vertical damping per corner, N·s/mm (default 0).
    #[serde(default)]
    pub tire_damping_ns_per_mm: f64,
    /// This axle's suspension travel to the bump stop from static, mm (its Index5 limit).
    pub travel_mm: f64,
    pub tire: Option<RawTire>,
    pub bump_stop: Option<RawStop>,
    pub rebound_stop: Option<RawStop>,
    pub damper: Option<RawDamper>,
    pub spring: Option<RawSpring>,
}

/// `[seat]`: the driver's seat, a point mass on its spring and damper, on the body.
#[derive(Debug, Clone, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, expecting = "a [seat] table")]
pub struct RawSeat {
    /// Its mount along the body from the front axle, positive rearwards (negative: ahead of the
    /// front axle, as in a cab-over), m.
    pub x_from_front_axle_m: f64,
    /// The seated person's vibrating mass and the seat's moving frame, kg.
    pub mass_kg: f64,
    pub stiffness_n_per_mm: f64,
    pub damping_ns_per_mm: f64,
}

/// `[limits]` of a two-axle vehicle: each axle's travel is in its `[axle.*]`; the caps apply
/// to each axle.
#[derive(Debug, Clone, Default, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, expecting = "a [limits] table")]
pub struct RawVehicleLimits {
    /// Cap on the ISO 2631-1 a_w at the seat, at every speed, empty and full, m/s² (needs [seat]).
    pub seat_weighted_rms_m_s2: Option<f64>,
    /// Cap on each axle's Index3, –.
    pub tire_load_coefficient: Option<f64>,
    /// Cap on each axle's peak bump-stop force, either load, N.
    pub bump_stop_force_n: Option<f64>,
    /// Cap on each axle's time off the ground, either load, s.
    pub time_off_ground_s: Option<f64>,
    /// Cap on each axle's pseudo-damage per km over the initial selection's, either load,
    /// each force counted, – (needs [damage]).
    pub relative_damage: Option<f64>,
    /// Each axle's travel is `axle.front.travel_mm` / `axle.rear.travel_mm` (refused here).
    pub travel_mm: Option<f64>,
}

/// `[design.front]` and `[design.rear]`, per corner.
#[derive(Debug, Clone, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, expecting = "[design.front] and [design.rear]")]
pub struct RawAxleDesigns {
    /// Required (the schema says so), but read as optional: a scenario that gives one axle's
    /// design beside `[matching]` is refused for the conflict, not for the missing axle.
    #[schemars(required, with = "RawDesign")]
    pub front: Option<RawDesign>,
    #[schemars(required, with = "RawDesign")]
    pub rear: Option<RawDesign>,
}
