//! Scenario files: loading (`raw`, a serde mirror), validation into a typed [`Scenario`] in
//! SI units, and errors that name the file, line, column, key and value.

mod locate;
pub mod raw;
pub mod two_axle;
pub(crate) mod validate;

use std::path::{Path, PathBuf};

use crate::road::roughness::Summary;
use crate::road::{Road, RoadKind};
use crate::sim::SimConfig;
use crate::units::Speed;
use crate::vehicle::{Param, Suspension, Vehicle};
use locate::Locator;
use raw::RawScenario;
use two_axle::VehicleScenario;
use two_axle::raw::RawVehicleScenario;
pub use validate::parts::PartFiles;

/// A scenario file that cannot be used. Displayed as `file:line:column: key: message`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{}: {}{}", file.display(), location(*line, *column), key_prefix(key), message)]
pub struct ScenarioError {
    pub file: PathBuf,
    /// 1-based; 0 when the error has no place in the file (e.g. it cannot be read).
    pub line: usize,
    pub column: usize,
    /// Dotted key path, e.g. `vehicle.sprung_mass_full_kg` or `run.speeds_kmh[2]`.
    pub key: String,
    pub message: String,
}

impl ScenarioError {
    /// The error without its file, placed by line and column in the text that was read:
    /// ` at line L, column C: key: message`. For a text that is not a file of its own (one
    /// stored in a table's metadata), where `file:line:column` would point at the wrong file.
    pub fn in_text(&self) -> String {
        let at = if self.line == 0 {
            String::new()
        } else {
            format!(" at line {}, column {}", self.line, self.column)
        };
        format!("{at}: {}{}", key_prefix(&self.key), self.message)
    }
}

fn location(line: usize, column: usize) -> String {
    if line == 0 {
        String::new()
    } else {
        format!(":{line}:{column}")
    }
}

fn key_prefix(key: &str) -> String {
    if key.is_empty() {
        String::new()
    } else {
        format!("{key}: ")
    }
}

/// How the scenario is evaluated.
#[derive(Debug, Clone, PartialEq)]
pub enum Plan {
    /// The three stages of docs/model.md §5.
    Matching {
        stiffness_coefficients: Vec<f64>,
        damping_coefficients: Vec<f64>,
        ratios: Vec<f64>,
        /// Weights of the normalised Index1, Index2, Index3.
        weights: [f64; 3],
    },
    /// One design at every speed (stage `design`).
    Design(Suspension),
    /// No stages: the scenario's [`MapSpec`] alone.
    MapOnly {
        /// Weights of the normalised Index1, Index2, Index3.
        weights: [f64; 3],
    },
}

/// A design-space map (docs/model.md §9): every pair of the two axes' values.
#[derive(Debug, Clone, PartialEq)]
pub struct MapSpec {
    pub x: Param,
    pub y: Param,
    /// Coefficients of `k0` or `c0`, or ratio values, ascending.
    pub x_coefficients: Vec<f64>,
    pub y_coefficients: Vec<f64>,
    /// The value given for the parameter that is not mapped, as the axes take it (a
    /// coefficient of `k0` or `c0`, or a ratio); `None`: the stages' choice, or `k0`, `c0`, 1.
    pub fixed: Option<f64>,
}

impl MapSpec {
    /// The parameter that is not mapped.
    pub fn fixed_param(&self) -> Param {
        Param::ALL
            .into_iter()
            .find(|p| *p != self.x && *p != self.y)
            .expect("two distinct axes leave one parameter")
    }

    pub fn points(&self) -> usize {
        self.x_coefficients.len() * self.y_coefficients.len()
    }
}

/// The initial (frequency-domain) selection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Initial {
    pub full_load_frequency_hz: f64,
    pub damping_ratio: f64,
    /// `k0`, N/m.
    pub stiffness_n_per_m: f64,
    /// `c0`, N·s/m.
    pub damping_ns_per_m: f64,
    /// The tension/compression ratio the stiffness and damping stages run at: 1 (the paper),
    /// or a measured damper's own.
    pub ratio: f64,
    /// `k0` is a measured spring's nominal rate (the curve as given), not the formula's.
    pub spring_measured: bool,
    /// `c0` and the ratio are a measured damper's (the curve as given).
    pub damper_measured: bool,
}

impl Initial {
    /// The paper's initial selection from the full-load frequency and damping ratio.
    pub fn of(full_load_frequency_hz: f64, damping_ratio: f64, k0: f64, c0: f64) -> Self {
        Self {
            full_load_frequency_hz,
            damping_ratio,
            stiffness_n_per_m: k0,
            damping_ns_per_m: c0,
            ratio: 1.0,
            spring_measured: false,
            damper_measured: false,
        }
    }

    /// The design the stages start from: `k0`, `c0` split at the starting ratio.
    pub fn design(&self) -> Suspension {
        Suspension::with_ratio(self.stiffness_n_per_m, self.damping_ns_per_m, self.ratio)
    }

    /// The value in the parameter's unit of a coefficient as the grids take it (`ks = k0·a`,
    /// `cs = c0·b`, a ratio as itself).
    pub fn value_of(&self, param: Param, a: f64) -> f64 {
        match param {
            Param::Stiffness => self.stiffness_n_per_m * a / 1e3,
            Param::Damping => self.damping_ns_per_m * a / 1e3,
            Param::Ratio => a,
        }
    }
}

/// Where a corner's measured parts' curves are written (`None`: the part is not measured).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PartSources {
    pub damper: Option<String>,
    pub spring: Option<String>,
}

/// A validated scenario, SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    pub name: String,
    pub description: String,
    /// The file's text, stored with every output so a result can be reproduced.
    pub source_text: String,
    pub vehicle: Vehicle,
    /// Travel to the bump stop, m.
    pub travel_limit_m: f64,
    /// Optional cap on Index3.
    pub tire_load_cap: Option<f64>,
    /// Optional cap on the peak bump-stop force (either load), N.
    pub bump_stop_force_cap: Option<f64>,
    /// Optional cap on the time off the ground (either load), s.
    pub time_off_ground_cap: Option<f64>,
    /// `limits.relative_damage`: the cap on the pseudo-damage per km relative to the initial
    /// selection's (docs/model.md §11.3).
    pub relative_damage_cap: Option<f64>,
    pub initial: Initial,
    pub road: Road,
    /// A profile road described (its file, size, ISO 8608 class, IRI); `None` otherwise.
    pub road_summary: Option<Summary>,
    pub speeds_kmh: Vec<f64>,
    /// Simulated time at each speed, s: `sim.duration_s` at every speed, but on a profile
    /// road without `duration_s` the profile's length at that speed.
    pub durations_s: Vec<f64>,
    pub seeds: Vec<u64>,
    /// The step, warm-up and the longest duration (see [`Scenario::sim_at`]).
    pub sim: SimConfig,
    pub plan: Plan,
    /// A design-space map, run after the stages (if any).
    pub map: Option<MapSpec>,
    /// Share of the seeds that must meet every limit at each speed for a point to count as
    /// feasible (1: every realisation).
    pub feasible_share: f64,
    pub max_runs: u64,
    /// `[damage]`: the load cycles counted as the runs step (docs/model.md §11).
    pub damage: Option<Damage>,
    /// The text of each measured part's file the scenario read, by its name as written
    /// (kept in the recording, so that `report` and `replay` read the same curve).
    pub part_files: std::collections::BTreeMap<String, String>,
    /// Where each measured part's curve is written: its file, or the inline key.
    pub part_sources: PartSources,
}

/// `[damage]`, checked: the S–N slope and the forces counted.
#[derive(Debug, Clone, PartialEq)]
pub struct Damage {
    pub exponent: f64,
    pub suspension_force: bool,
    pub tire_force: bool,
    /// `damage.speed_shares`: per speed of `speeds_kmh`, the share of the distance.
    pub speed_shares: Option<Vec<f64>>,
}

impl Damage {
    /// What the runs at `speed_kmh` count.
    pub fn count_at(&self, speed_kmh: f64) -> crate::sim::DamageCount {
        crate::sim::DamageCount {
            exponent: self.exponent,
            suspension_force: self.suspension_force,
            tire_force: self.tire_force,
            speed_m_s: crate::units::Speed::from_kmh(speed_kmh).m_s(),
        }
    }
}

impl Scenario {
    /// Number of sweep points per stage, in stage order (the map last).
    pub fn stage_sizes(&self) -> Vec<(&'static str, usize)> {
        match &self.plan {
            Plan::Matching {
                stiffness_coefficients,
                damping_coefficients,
                ratios,
                ..
            } => vec![
                ("stiffness", stiffness_coefficients.len()),
                ("damping", damping_coefficients.len()),
                ("ratio", ratios.len()),
            ],
            Plan::Design(_) => vec![("design", 1)],
            Plan::MapOnly { .. } => vec![],
        }
        .into_iter()
        .chain(self.map.as_ref().map(|m| ("map", m.points())))
        .collect()
    }

    /// Runs in the whole plan: points × speeds × seeds × 2 loads.
    pub fn total_runs(&self) -> u64 {
        let points: u64 = self.stage_sizes().iter().map(|stage| stage.1 as u64).sum();
        points
            .saturating_mul(self.speeds_kmh.len() as u64)
            .saturating_mul(self.seeds.len() as u64)
            .saturating_mul(2)
    }

    /// Integration steps in the whole plan.
    pub fn total_run_steps(&self) -> u64 {
        let per_speed = self.total_runs() / self.speeds_kmh.len().max(1) as u64;
        (0..self.speeds_kmh.len())
            .map(|i| per_speed.saturating_mul(self.sim_at(i).steps()))
            .fold(0, u64::saturating_add)
    }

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

    /// How often a profile road is driven over at each speed (1 or less: once).
    pub fn road_laps(&self) -> Vec<f64> {
        road_laps(&self.road, &self.speeds_kmh, &self.durations_s)
    }
}

/// How often a profile road is driven over at each of `speeds_kmh` in its `durations_s` (1
/// or less: once); empty on a generated road.
pub fn road_laps(road: &Road, speeds_kmh: &[f64], durations_s: &[f64]) -> Vec<f64> {
    match &road.kind {
        RoadKind::Profile(p) => speeds_kmh
            .iter()
            .zip(durations_s)
            .map(|(v, d)| Speed::from_kmh(*v).m_s() * d / p.length_m())
            .collect(),
        _ => vec![],
    }
}

/// Reads and validates a quarter-car scenario file. Every failure names the file, and where
/// it can, the line, column and key.
pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
    parse(path, &read_text(path)?)
}

/// A scenario of either layout.
#[derive(Debug, Clone)]
pub enum AnyScenario {
    /// The paper's quarter car.
    Quarter(Box<Scenario>),
    /// A two-axle vehicle with its seat (docs/model.md §10).
    TwoAxle(Box<VehicleScenario>),
}

/// Reads and validates a scenario file of either layout (`[vehicle] layout`).
pub fn load_any(path: &Path) -> Result<AnyScenario, ScenarioError> {
    parse_any(path, &read_text(path)?)
}

/// Validates scenario text of either layout as if read from `path`.
pub fn parse_any(path: &Path, text: &str) -> Result<AnyScenario, ScenarioError> {
    parse_any_with(path, text, &PartFiles::Relative)
}

/// Like [`parse_any`], with the measured parts' files found as `parts` says.
pub fn parse_any_with(
    path: &Path,
    text: &str,
    parts: &PartFiles,
) -> Result<AnyScenario, ScenarioError> {
    let probe = LayoutProbe::of(text);
    if probe.two_axle() {
        parse_two_axle_probed(path, text, &RoadFiles::Relative, parts, &probe)
            .map(|s| AnyScenario::TwoAxle(Box::new(s)))
    } else {
        parse_quarter_probed(path, text, &RoadFiles::Relative, parts, &probe)
            .map(|s| AnyScenario::Quarter(Box::new(s)))
    }
}

/// Validates a two-axle scenario's text as if read from `path`, with a profile road's file
/// and the measured parts' files found as `files` and `parts` say (`replay --verify`).
pub fn parse_two_axle_with(
    path: &Path,
    text: &str,
    files: &RoadFiles,
    parts: &PartFiles,
) -> Result<VehicleScenario, ScenarioError> {
    parse_two_axle_probed(path, text, files, parts, &LayoutProbe::of(text))
}

/// [`parse_two_axle_with`], the text's layout already probed.
fn parse_two_axle_probed(
    path: &Path,
    text: &str,
    files: &RoadFiles,
    parts: &PartFiles,
    probe: &LayoutProbe,
) -> Result<VehicleScenario, ScenarioError> {
    let locator = Locator::new(path, text);
    probe.check(&locator)?;
    let raw: RawVehicleScenario = toml::from_str(text).map_err(|e| locator.toml_error(&e))?;
    validate::two_axle::validate(raw, text, path, files, parts)
        .map_err(|e| locator.at_key(&e.key, e.message))
}

/// True when the text's `[vehicle]` says `layout = "two_axle"` (read before the rest, so
/// that each layout's file is checked against its own keys).
pub fn declares_two_axle(text: &str) -> bool {
    LayoutProbe::of(text).two_axle()
}

/// What a scenario's text says of its layout, read once before either layout's keys:
/// `[vehicle] layout` as written, and whether the file has a two-axle vehicle's own sections
/// or keys (`[axle.*]`, `[seat]`, `[vehicle.empty]`/`[vehicle.full]`, `wheelbase_m`).
struct LayoutProbe {
    layout: Option<String>,
    two_axle_keys: bool,
}

impl LayoutProbe {
    fn of(text: &str) -> Self {
        #[derive(serde::Deserialize)]
        struct Probe {
            vehicle: Option<ProbeVehicle>,
            axle: Option<toml::Value>,
            seat: Option<toml::Value>,
        }
        #[derive(serde::Deserialize)]
        struct ProbeVehicle {
            layout: Option<String>,
            wheelbase_m: Option<toml::Value>,
            empty: Option<toml::Value>,
            full: Option<toml::Value>,
        }
        match toml::from_str::<Probe>(text) {
            Ok(p) => {
                let v = p.vehicle;
                let two_axle_keys = p.axle.is_some()
                    || p.seat.is_some()
                    || v.as_ref().is_some_and(|v| {
                        v.wheelbase_m.is_some() || v.empty.is_some() || v.full.is_some()
                    });
                LayoutProbe {
                    layout: v.and_then(|v| v.layout),
                    two_axle_keys,
                }
            }
            Err(_) => LayoutProbe {
                layout: None,
                two_axle_keys: false,
            },
        }
    }

    /// `layout = "two_axle"`.
    fn two_axle(&self) -> bool {
        self.layout.as_deref() == Some("two_axle")
    }

    /// A `[vehicle] layout` that names no layout: refused at `vehicle.layout` before either
    /// layout's keys are checked (which would name a section the other layout does not know).
    fn check(&self, locator: &Locator) -> Result<(), ScenarioError> {
        match self.layout.as_deref() {
            Some(l) if l != "quarter" && l != "two_axle" => Err(locator.at_key(
                "vehicle.layout",
                format!(
                    "\"{l}\" is not a layout: give \"quarter\" (the paper's corner, the default) or \"two_axle\" (a body on a front and a rear axle)"
                ),
            )),
            _ => Ok(()),
        }
    }

    /// A quarter car's key error in a file that has a two-axle vehicle's sections or keys but
    /// no layout, with the hint that it needs `layout = "two_axle"`.
    fn hint(&self, mut e: ScenarioError) -> ScenarioError {
        if self.layout.is_none() && self.two_axle_keys {
            e.message.push_str(
                "; the file has a two-axle vehicle's sections or keys ([axle.*], [seat], [vehicle.empty], [vehicle.full], wheelbase_m): write layout = \"two_axle\" in [vehicle]",
            );
        }
        e
    }
}

/// The scenario file's text.
fn read_text(path: &Path) -> Result<String, ScenarioError> {
    let whole = |message: String| ScenarioError {
        file: path.to_owned(),
        line: 0,
        column: 0,
        key: String::new(),
        message,
    };
    let meta = std::fs::metadata(path)
        .map_err(|e| whole(format!("cannot read the scenario file: {e}")))?;
    if meta.is_dir() {
        return Err(whole(
            "is a directory, not a scenario file (give a .toml file)".into(),
        ));
    }
    let bytes =
        std::fs::read(path).map_err(|e| whole(format!("cannot read the scenario file: {e}")))?;
    String::from_utf8(bytes).map_err(|e| locate::not_utf8(path, &e))
}

/// How a profile road's file is found.
#[derive(Debug, Clone)]
pub enum RoadFiles {
    /// Relative to the scenario file.
    Relative,
    /// At this path (`replay --verify`: the file the run read).
    At(PathBuf),
    /// Not read: the recorded description stands in, without samples (`report`).
    Recorded(Box<Summary>),
}

/// Validates scenario text as if read from `path`.
pub fn parse(path: &Path, text: &str) -> Result<Scenario, ScenarioError> {
    parse_with(path, text, &RoadFiles::Relative, &PartFiles::Relative)
}

/// Like [`parse`], with a profile road's file found as `files` says.
pub fn parse_with(
    path: &Path,
    text: &str,
    files: &RoadFiles,
    parts: &PartFiles,
) -> Result<Scenario, ScenarioError> {
    parse_quarter_probed(path, text, files, parts, &LayoutProbe::of(text))
}

/// [`parse_with`], the text's layout already probed.
fn parse_quarter_probed(
    path: &Path,
    text: &str,
    files: &RoadFiles,
    parts: &PartFiles,
    probe: &LayoutProbe,
) -> Result<Scenario, ScenarioError> {
    if text.trim().is_empty() {
        return Err(ScenarioError {
            file: path.to_owned(),
            line: 1,
            column: 1,
            key: String::new(),
            message: "the file is empty: a scenario needs name, [vehicle], [limits], [road], [run] and [matching] or [design]".into(),
        });
    }
    let locator = Locator::new(path, text);
    probe.check(&locator)?;
    if probe.two_axle() {
        return Err(locator.at_key(
            "vehicle.layout",
            "a two-axle vehicle (layout = \"two_axle\"), where a quarter car's scenario is read"
                .into(),
        ));
    }
    let raw: RawScenario = toml::from_str(text).map_err(|e| probe.hint(locator.toml_error(&e)))?;
    validate::validate(raw, text, path, files, parts).map_err(|e| locator.at_key(&e.key, e.message))
}
