//! Scenario files: loading (`raw`, a serde mirror), validation into a typed [`Scenario`] in
//! SI units, and errors that name the file, line, column, key and value.

pub mod raw;

use std::path::{Path, PathBuf};

use toml::de::{DeTable, DeValue};

use crate::method::plan::Param;
use crate::road::file::{Columns, Setting};
use crate::road::profile::{self, ProfileRoad};
use crate::road::roughness::Summary;
use crate::road::{Pulse, PulseShape, PulseTrain, Road, RoadKind, Segment};
use crate::sim::{RunSpec, SimConfig};
use crate::vehicle::corner::{BlowOff, Corner, MAX_STOP_POINTS, SpringKind, Stop};
use crate::vehicle::{G, LinearCorner, Load, Suspension, Vehicle, initial_selection};
use raw::{RawGrid, RawRoadKind, RawScenario};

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
        let points: u64 = self.stage_sizes().iter().map(|s| s.1 as u64).sum();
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

    /// How often a profile road is driven over at each speed (1 or less: once).
    pub fn road_laps(&self) -> Vec<f64> {
        match &self.road.kind {
            RoadKind::Profile(p) => self
                .speeds_kmh
                .iter()
                .zip(&self.durations_s)
                .map(|(v, d)| v / 3.6 * d / p.length_m())
                .collect(),
            _ => vec![],
        }
    }
}

/// Reads and validates a scenario file. Every failure names the file, and where it can, the
/// line, column and key.
pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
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
    let text = match String::from_utf8(bytes) {
        Ok(t) => t,
        Err(e) => {
            let at = e.utf8_error().valid_up_to();
            // The bytes before the first invalid one are valid UTF-8.
            let before = std::str::from_utf8(&e.as_bytes()[..at]).unwrap_or_default();
            let (line, column) = line_col(before, at);
            return Err(ScenarioError {
                file: path.to_owned(),
                line,
                column,
                key: one_line(&key_near(before, at).0),
                message: format!(
                    "the file is not UTF-8 text (invalid byte 0x{:02x}): save it as UTF-8",
                    e.as_bytes()[at]
                ),
            });
        }
    };
    parse(path, &text)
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
    parse_with(path, text, &RoadFiles::Relative)
}

/// Like [`parse`], with a profile road's file found as `files` says.
pub fn parse_with(path: &Path, text: &str, files: &RoadFiles) -> Result<Scenario, ScenarioError> {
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
    let raw: RawScenario = toml::from_str(text).map_err(|e| locator.from_toml(&e))?;
    validate(raw, text, path, files).map_err(|(key, message)| locator.at_key(&key, message))
}

/// A validation failure: dotted key path and message.
type Invalid = (String, String);

fn bad(key: impl Into<String>, message: impl Into<String>) -> Invalid {
    (key.into(), message.into())
}

/// A number as short as it reads: `1500`, `0.001`, `1e308`, `5e-324` (not 300 digits).
struct Num(f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let plain = self.0.to_string();
        if plain.len() <= 20 {
            f.write_str(&plain)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

fn finite(key: &str, v: f64) -> Result<f64, Invalid> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(bad(key, format!("{v} is not a finite number")))
    }
}

fn positive(key: &str, v: f64) -> Result<f64, Invalid> {
    finite(key, v)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(bad(key, format!("{} is not allowed: must be > 0", Num(v))))
    }
}

fn non_negative(key: &str, v: f64) -> Result<f64, Invalid> {
    finite(key, v)?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(bad(key, format!("{} is not allowed: must be >= 0", Num(v))))
    }
}

/// Most points in one stage's grid.
const MAX_GRID_POINTS: u64 = 10_000;
/// Most integration steps in one run (`duration_s / dt_s`).
const MAX_STEPS_PER_RUN: u64 = 1_000_000_000;
/// Longest scenario name: it names a folder, with a `.NAME.tmp-PID` sibling.
const MAX_NAME_CHARS: usize = 128;
/// Largest rate `k/m` (1/s²) or `c/m` (1/s) in the corner's state matrix. Far beyond any
/// step the simulation could take (it would need dt < 1e-15 s), and far from overflow, so
/// the eigenvalue iteration of the step-size check always has finite input to converge on.
const MAX_RATE: f64 = 1e30;

/// A length in mm in metres, which must not underflow to 0 (5e-324 mm is 0 m).
fn in_m(key: &str, mm: f64) -> Result<f64, Invalid> {
    let m = mm / 1e3;
    if m == 0.0 && mm != 0.0 {
        Err(bad(key, format!("{} mm is too small: it is 0 m", Num(mm))))
    } else {
        Ok(m)
    }
}

/// A value per mm (N/mm, N·s/mm) in SI units (per m), which must stay finite.
fn per_mm(key: &str, v: f64) -> Result<f64, Invalid> {
    let si = v * 1e3;
    if si.is_finite() {
        Ok(si)
    } else {
        Err(bad(key, format!("{} is too large: {si} per m", Num(v))))
    }
}

fn grid(key: &str, g: &RawGrid) -> Result<Vec<f64>, Invalid> {
    let values = match g {
        RawGrid::List(v) => {
            if v.is_empty() {
                return Err(bad(key, "the list is empty: give at least one value"));
            }
            for (i, &x) in v.iter().enumerate() {
                positive(&format!("{key}[{i}]"), x)?;
            }
            v.clone()
        }
        RawGrid::Range(r) => {
            let from = positive(&format!("{key}.from"), r.from)?;
            let to = positive(&format!("{key}.to"), r.to)?;
            let step = finite(&format!("{key}.step"), r.step)?;
            if step <= 0.0 {
                return Err(bad(
                    format!("{key}.step"),
                    format!("{step} is not allowed: the step must be > 0"),
                ));
            }
            if to < from {
                return Err(bad(
                    format!("{key}.to"),
                    format!("the range is reversed: to = {to} is below from = {from}"),
                ));
            }
            // Counted in floating point first: a huge count must not wrap when cast.
            let count = ((to - from) / step + 1e-9).floor() + 1.0;
            if !(count <= MAX_GRID_POINTS as f64) {
                return Err(bad(
                    format!("{key}.step"),
                    format!(
                        "{step} gives {count:.0} points from {from} to {to}: too many for one stage (at most {MAX_GRID_POINTS})"
                    ),
                ));
            }
            let values: Vec<f64> = (0..count as u64)
                .map(|i| {
                    let x = from + i as f64 * step;
                    let rounded = (x * 1e9).round() / 1e9;
                    if rounded.is_finite() { rounded } else { x }
                })
                .collect();
            if values[0] <= 0.0 {
                return Err(bad(
                    format!("{key}.from"),
                    format!(
                        "{} rounds to {} (grids are rounded to 9 decimals): give at least 1e-9",
                        Num(from),
                        values[0]
                    ),
                ));
            }
            if let Some(w) = values.windows(2).find(|w| w[0] >= w[1]) {
                return Err(bad(
                    format!("{key}.step"),
                    format!(
                        "{step} is too small: points {} and {} coincide (grids are rounded to 9 decimals)",
                        w[0], w[1]
                    ),
                ));
            }
            values
        }
    };
    // Duplicates (only a list can have them): sorted by value, then by position.
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&a, &b| values[a].total_cmp(&values[b]).then(a.cmp(&b)));
    if let Some(w) = order.windows(2).find(|w| values[w[0]] == values[w[1]]) {
        return Err(bad(
            format!("{key}[{}]", w[1]),
            format!("{} appears twice (also at position {})", values[w[1]], w[0]),
        ));
    }
    let mut sorted = values;
    sorted.sort_by(f64::total_cmp);
    Ok(sorted)
}

fn validate(
    raw: RawScenario,
    text: &str,
    path: &Path,
    files: &RoadFiles,
) -> Result<Scenario, Invalid> {
    let name = raw.name.trim().to_owned();
    if name.is_empty()
        || !name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    {
        return Err(bad(
            "name",
            format!(
                "{:?} is not allowed: use letters, digits, '_' and '-' (it names the output folder)",
                raw.name
            ),
        ));
    }
    if name.chars().count() > MAX_NAME_CHARS {
        return Err(bad(
            "name",
            format!(
                "{:?} is too long: at most {MAX_NAME_CHARS} characters (it names the output folder)",
                raw.name
            ),
        ));
    }
    let v = &raw.vehicle;
    let vehicle = Vehicle {
        sprung_mass_empty_kg: positive("vehicle.sprung_mass_empty_kg", v.sprung_mass_empty_kg)?,
        sprung_mass_full_kg: positive("vehicle.sprung_mass_full_kg", v.sprung_mass_full_kg)?,
        unsprung_mass_kg: positive("vehicle.unsprung_mass_kg", v.unsprung_mass_kg)?,
        tire_stiffness_n_per_m: per_mm(
            "vehicle.tire_stiffness_n_per_mm",
            positive("vehicle.tire_stiffness_n_per_mm", v.tire_stiffness_n_per_mm)?,
        )?,
        tire_damping_ns_per_m: per_mm(
            "vehicle.tire_damping_ns_per_mm",
            non_negative("vehicle.tire_damping_ns_per_mm", v.tire_damping_ns_per_mm)?,
        )?,
        corner: Corner::default(),
    };
    if vehicle.sprung_mass_full_kg < vehicle.sprung_mass_empty_kg {
        return Err(bad(
            "vehicle.sprung_mass_full_kg",
            format!(
                "{} kg is below sprung_mass_empty_kg = {} kg",
                v.sprung_mass_full_kg, v.sprung_mass_empty_kg
            ),
        ));
    }
    let travel_limit_m = in_m(
        "limits.travel_mm",
        positive("limits.travel_mm", raw.limits.travel_mm)?,
    )?;
    let tire_load_cap = raw
        .limits
        .tire_load_coefficient
        .map(|c| positive("limits.tire_load_coefficient", c))
        .transpose()?;
    let bump_stop_force_cap = raw
        .limits
        .bump_stop_force_n
        .map(|c| positive("limits.bump_stop_force_n", c))
        .transpose()?;
    if let (Some(c), None) = (bump_stop_force_cap, &raw.bump_stop) {
        return Err(bad(
            "limits.bump_stop_force_n",
            format!(
                "{} N caps a bump-stop force, but the scenario has no [bump_stop]",
                Num(c)
            ),
        ));
    }
    let time_off_ground_cap = raw
        .limits
        .time_off_ground_s
        .map(|c| positive("limits.time_off_ground_s", c))
        .transpose()?;

    let f = positive(
        "initial.full_load_frequency_hz",
        raw.initial.full_load_frequency_hz,
    )?;
    let zeta = positive("initial.damping_ratio", raw.initial.damping_ratio)?;
    let (k0, c0) = initial_selection(vehicle.sprung_mass_full_kg, f, zeta);
    if !(k0.is_finite() && k0 > 0.0 && c0.is_finite() && c0 > 0.0) {
        return Err(bad(
            "initial.full_load_frequency_hz",
            format!(
                "the initial selection is out of range: k0 = {k0} N/m, c0 = {c0} N·s/m from {f} Hz, damping ratio {zeta} and {} kg",
                vehicle.sprung_mass_full_kg
            ),
        ));
    }
    let initial = Initial {
        full_load_frequency_hz: f,
        damping_ratio: zeta,
        stiffness_n_per_m: k0,
        damping_ns_per_m: c0,
    };

    // Run settings.
    let run = &raw.run;
    if run.speeds_kmh.is_empty() {
        return Err(bad(
            "run.speeds_kmh",
            "the list is empty: give at least one speed",
        ));
    }
    for (i, &s) in run.speeds_kmh.iter().enumerate() {
        positive(&format!("run.speeds_kmh[{i}]"), s)?;
        if s / 3.6 == 0.0 {
            return Err(bad(
                format!("run.speeds_kmh[{i}]"),
                format!("{} km/h is too small: it is 0 m/s", Num(s)),
            ));
        }
        if let Some(j) = run.speeds_kmh[..i].iter().position(|&o| o == s) {
            return Err(bad(
                format!("run.speeds_kmh[{i}]"),
                format!("{s} km/h appears twice (also at position {j})"),
            ));
        }
    }
    if run.seeds.is_empty() {
        return Err(bad(
            "run.seeds",
            "the list is empty: give at least one seed",
        ));
    }
    for (i, &s) in run.seeds.iter().enumerate() {
        if run.seeds[..i].contains(&s) {
            return Err(bad(
                format!("run.seeds[{i}]"),
                format!("seed {s} appears twice"),
            ));
        }
    }
    let dt = positive("run.dt_s", run.dt_s)?;
    if dt > 0.01 {
        return Err(bad(
            "run.dt_s",
            format!("{dt} s is not allowed: at most 0.01 s"),
        ));
    }
    let warmup = non_negative("run.warmup_s", run.warmup_s)?;
    if run.max_runs == 0 {
        return Err(bad("run.max_runs", "0 is not allowed: must be >= 1"));
    }

    // Road.
    let contact_length_m = non_negative(
        "road.contact_length_m",
        raw.road.contact_length_m.unwrap_or(0.0),
    )?;
    let (kind, durations_s, road_summary) = if raw.road.kind == RawRoadKind::Profile {
        // A profile's contact length is its exact moving average (§3.6), not the envelope.
        profile_road(&raw.road, &run.speeds_kmh, path, files)?
    } else {
        let (kind, d) = road(
            &raw.road,
            run.speeds_kmh.iter().copied().fold(f64::INFINITY, f64::min) / 3.6,
        )?;
        if contact_length_m > 0.0 {
            // The envelope's time constant L/(2V) must span a step at the highest speed: RK4 of
            // e' = (z − e)/τ is accurate for dt ≤ τ and unstable beyond dt ≈ 2.8·τ.
            let v_max = run.speeds_kmh.iter().copied().fold(0.0, f64::max) / 3.6;
            let shortest = 2.0 * v_max * dt;
            if contact_length_m < shortest {
                return Err(bad(
                    "road.contact_length_m",
                    format!(
                        "{} m is too short for dt_s = {dt} s at {} km/h: the envelope's time constant L/(2V) must be at least dt_s, \
                         so give at least {shortest:.4} m, or 0 for a point follower",
                        Num(contact_length_m),
                        Num(v_max * 3.6)
                    ),
                ));
            }
        }
        (kind, vec![d; run.speeds_kmh.len()], None)
    };
    let road = Road {
        kind,
        contact_length_m,
    };
    let duration_s = durations_s.iter().copied().fold(0.0, f64::max);
    let shortest = durations_s.iter().copied().fold(f64::INFINITY, f64::min);
    if warmup >= shortest {
        let at = if shortest < duration_s {
            " at the highest speed"
        } else {
            ""
        };
        return Err(bad(
            "run.warmup_s",
            format!("{warmup} s is not less than the road's duration{at} {shortest} s"),
        ));
    }
    let sim = SimConfig {
        dt_s: dt,
        duration_s,
        warmup_s: warmup,
    };
    if (SimConfig {
        duration_s: shortest,
        ..sim
    })
    .steps()
        < 2
    {
        return Err(bad(
            "run.dt_s",
            format!("{dt} s leaves fewer than two steps in {shortest} s"),
        ));
    }
    if sim.steps() > MAX_STEPS_PER_RUN {
        return Err(bad(
            "run.dt_s",
            format!(
                "{dt} s over {duration_s} s is {:.3e} steps per run: too many (at most {MAX_STEPS_PER_RUN:.0e})",
                duration_s / dt
            ),
        ));
    }

    // Plan.
    let weights_of = |section: &str, w: &raw::RawWeights| -> Result<[f64; 3], Invalid> {
        let weights = [
            non_negative(&format!("{section}.weights.index1"), w.index1)?,
            non_negative(&format!("{section}.weights.index2"), w.index2)?,
            non_negative(&format!("{section}.weights.index3"), w.index3)?,
        ];
        if weights.iter().sum::<f64>() <= 0.0 {
            return Err(bad(
                format!("{section}.weights"),
                "all weights are 0: at least one must be > 0",
            ));
        }
        Ok(weights)
    };
    let share_of = |key: &str, v: Option<f64>| -> Result<f64, Invalid> {
        let Some(v) = v else { return Ok(1.0) };
        finite(key, v)?;
        if v > 0.0 && v <= 1.0 {
            Ok(v)
        } else {
            Err(bad(
                key,
                format!(
                    "{} is not allowed: the share of seeds that must meet the limits is > 0 and <= 1",
                    Num(v)
                ),
            ))
        }
    };
    let map = raw.map.as_ref().map(map_spec).transpose()?;
    if let (Some(_), Some(_)) = (&raw.map, &raw.design) {
        return Err(bad(
            "map",
            "a map spans designs around the initial selection (or the stages' choice): give [map] without [design]",
        ));
    }
    if let (Some(m), Some(_)) = (&raw.map, &raw.matching) {
        if let Some(v) = m.feasible_share {
            return Err(bad(
                "map.feasible_share",
                format!(
                    "{} is not allowed here: with [matching] the map takes the stages' feasible_share; give it in [matching] only",
                    Num(v)
                ),
            ));
        }
        if m.weights.is_some() {
            return Err(bad(
                "map.weights",
                "not allowed here: with [matching] the map takes the stages' weights; give them in [matching] only",
            ));
        }
    }
    let feasible_share = match (&raw.matching, &raw.map) {
        (Some(m), _) => share_of("matching.feasible_share", m.feasible_share)?,
        (None, Some(m)) => share_of("map.feasible_share", m.feasible_share)?,
        (None, None) => 1.0,
    };
    let plan = match (&raw.matching, &raw.design) {
        (Some(_), Some(_)) => return Err(bad("design", "give [matching] or [design], not both")),
        (None, None) => match &raw.map {
            Some(m) => Plan::MapOnly {
                weights: weights_of("map", &m.weights.clone().unwrap_or_default())?,
            },
            None => {
                return Err(bad(
                    "matching",
                    "missing: give [matching] (the three-stage sweep), [design] (one design) or [map] (a design-space map)",
                ));
            }
        },
        (Some(m), None) => {
            let weights = weights_of("matching", &m.weights)?;
            let ratios = grid("matching.ratios", &m.ratios)?;
            Plan::Matching {
                stiffness_coefficients: grid(
                    "matching.stiffness_coefficients",
                    &m.stiffness_coefficients,
                )?,
                damping_coefficients: grid(
                    "matching.damping_coefficients",
                    &m.damping_coefficients,
                )?,
                ratios,
                weights,
            }
        }
        (None, Some(d)) => Plan::Design(Suspension {
            stiffness_n_per_m: per_mm(
                "design.stiffness_n_per_mm",
                positive("design.stiffness_n_per_mm", d.stiffness_n_per_mm)?,
            )?,
            tension_damping_ns_per_m: per_mm(
                "design.tension_damping_ns_per_mm",
                non_negative(
                    "design.tension_damping_ns_per_mm",
                    d.tension_damping_ns_per_mm,
                )?,
            )?,
            compression_damping_ns_per_m: per_mm(
                "design.compression_damping_ns_per_mm",
                non_negative(
                    "design.compression_damping_ns_per_mm",
                    d.compression_damping_ns_per_mm,
                )?,
            )?,
        }),
    };

    let mut vehicle = vehicle;
    let span = Span::of(&plan, map.as_ref(), &initial);
    vehicle.corner = corner(&raw, &vehicle, span.stiffness.0)?;
    let scenario = Scenario {
        name,
        description: raw.description.clone(),
        source_text: text.to_owned(),
        vehicle,
        travel_limit_m,
        tire_load_cap,
        bump_stop_force_cap,
        time_off_ground_cap,
        initial,
        road,
        road_summary,
        speeds_kmh: run.speeds_kmh.clone(),
        durations_s,
        seeds: run.seeds.clone(),
        sim,
        plan,
        map,
        feasible_share,
        max_runs: run.max_runs,
    };
    let runs = scenario.total_runs();
    if runs > scenario.max_runs {
        return Err(bad(
            "run.max_runs",
            format!(
                "the plan has {runs} runs ({} run-steps), over the cap of {}: shrink the grids, speeds or seeds, or raise run.max_runs",
                scenario.total_run_steps(),
                scenario.max_runs
            ),
        ));
    }
    // The step must resolve the fastest mode of the stiffest, most damped corner of the plan.
    let extremes = extreme_designs(&scenario);
    let plan_key = match scenario.plan {
        Plan::Design(_) => "design",
        Plan::Matching { .. } => "matching",
        Plan::MapOnly { .. } => "map",
    };
    for d in &extremes {
        let s = &d.suspension;
        if let Err(e) = s.validate() {
            let key = match &scenario.plan {
                Plan::Design(_) => plan_key.to_owned(),
                _ if !s.stiffness_n_per_m.is_finite() => format!(
                    "{plan_key}.{}",
                    if plan_key == "map" {
                        "x_coefficients"
                    } else {
                        "stiffness_coefficients"
                    }
                ),
                _ => format!(
                    "{plan_key}.{}",
                    if plan_key == "map" {
                        "y_coefficients"
                    } else {
                        "damping_coefficients"
                    }
                ),
            };
            return Err(bad(
                key,
                format!("the most extreme design of the plan is out of range: {e}"),
            ));
        }
    }
    corner_rates_in_range(&scenario.vehicle, &extremes, &scenario.plan)?;
    let max_speed = scenario.speeds_kmh.iter().copied().fold(0.0, f64::max) / 3.6;
    crate::sim::check(&scenario.vehicle, &extremes, max_speed, &scenario.sim).map_err(
        |e| match e {
            crate::sim::SimError::StepTooCoarse { .. } => bad("run.dt_s", e.to_string()),
            crate::sim::SimError::Param(p) => {
                bad(plan_key, format!("the plan is out of range: {p}"))
            }
        },
    )?;
    Ok(scenario)
}

/// A `[map]` section checked on its own (against the rest of the scenario in `validate`).
fn map_spec(m: &raw::RawMap) -> Result<MapSpec, Invalid> {
    let param = |p: raw::RawParam| match p {
        raw::RawParam::Stiffness => Param::Stiffness,
        raw::RawParam::Damping => Param::Damping,
        raw::RawParam::Ratio => Param::Ratio,
    };
    let (x, y) = (param(m.x), param(m.y));
    if x == y {
        return Err(bad(
            "map.y",
            format!(
                "{:?} is the parameter along x too: map two different parameters (stiffness, damping, ratio)",
                y.as_str()
            ),
        ));
    }
    let mut fixed = None;
    for (p, v) in [
        (Param::Stiffness, m.stiffness),
        (Param::Damping, m.damping),
        (Param::Ratio, m.ratio),
    ] {
        let Some(v) = v else { continue };
        let key = format!("map.{}", p.as_str());
        if p == x || p == y {
            return Err(bad(
                key,
                format!(
                    "{} = {} is not allowed: {} is mapped (along {}); give a value only for the parameter that is not mapped",
                    p.as_str(),
                    Num(v),
                    p.as_str(),
                    if p == x { "x" } else { "y" }
                ),
            ));
        }
        fixed = Some(positive(&key, v)?);
    }
    Ok(MapSpec {
        x,
        y,
        x_coefficients: grid("map.x_coefficients", &m.x_coefficients)?,
        y_coefficients: grid("map.y_coefficients", &m.y_coefficients)?,
        fixed,
    })
}

/// The corner's elements (docs/model.md §8): each section checked against the vehicle and the
/// plan (a bump stop must not carry the load at rest with the plan's softest spring).
fn corner(raw: &RawScenario, vehicle: &Vehicle, k_min: f64) -> Result<Corner, Invalid> {
    let spring = match raw.spring.as_ref().map(|s| s.kind) {
        None | Some(raw::RawSpringKind::Linear) => SpringKind::Linear,
        Some(raw::RawSpringKind::Levelled) => SpringKind::Levelled,
    };
    let stop = |key: &str,
                r: &raw::RawStop,
                min_clearance_m: f64,
                why: &dyn Fn(f64) -> String|
     -> Result<Stop, Invalid> {
        let ckey = format!("{key}.clearance_mm");
        let clearance_mm = finite(&ckey, r.clearance_mm)?;
        if !(clearance_mm / 1e3 > min_clearance_m)
            && !(min_clearance_m == 0.0 && clearance_mm == 0.0)
        {
            return Err(bad(
                ckey,
                format!(
                    "{} mm is not allowed: {}",
                    Num(clearance_mm),
                    why(min_clearance_m * 1e3)
                ),
            ));
        }
        let tkey = format!("{key}.force_n");
        let t = &r.force_n;
        if t.len() < 2 || t.len() > MAX_STOP_POINTS {
            return Err(bad(
                tkey,
                format!(
                    "{} points: a force table needs 2 to {MAX_STOP_POINTS} [penetration mm, force N] points",
                    t.len()
                ),
            ));
        }
        let show = |p: &[f64; 2]| format!("[{}, {}]", Num(p[0]), Num(p[1]));
        for (i, p) in t.iter().enumerate() {
            let pkey = format!("{tkey}[{i}]");
            finite(&pkey, p[0])?;
            finite(&pkey, p[1])?;
            if i == 0 && (p[0] != 0.0 || p[1] != 0.0) {
                return Err(bad(
                    pkey,
                    format!(
                        "{} is not allowed: the table starts at [0.0, 0.0] (no force before contact)",
                        show(p)
                    ),
                ));
            }
            if i > 0 {
                let q = &t[i - 1];
                if !(p[0] > q[0]) {
                    return Err(bad(
                        pkey,
                        format!(
                            "{} is not allowed: penetrations must increase (the point before is {})",
                            show(p),
                            show(q)
                        ),
                    ));
                }
                if !(p[1] > q[1]) {
                    return Err(bad(
                        pkey,
                        format!(
                            "{} is not allowed: the force must increase with penetration, the table is not monotonic (the point before is {})",
                            show(p),
                            show(q)
                        ),
                    ));
                }
            }
        }
        let si: Vec<[f64; 2]> = t.iter().map(|p| [p[0] / 1e3, p[1]]).collect();
        Ok(Stop::new(clearance_mm / 1e3, &si))
    };
    // The softest spring of the plan sags most at full load.
    let static_full = vehicle.sprung_mass_full_kg * G / k_min;
    let bump_stop = raw
        .bump_stop
        .as_ref()
        .map(|b| {
            stop("bump_stop", b, static_full, &|mm| {
                format!(
                    "the clearance must exceed the static deflection at full load, {mm:.1} mm (msF·g/ks with the plan's softest spring, {:.1} N/mm): the stop would carry the load at rest",
                    k_min / 1e3
                )
            })
        })
        .transpose()?;
    let rebound_stop = raw
        .rebound_stop
        .as_ref()
        .map(|r| {
            stop("rebound_stop", r, 0.0, &|_| {
                "the rebound clearance is counted from the free length and must be >= 0".into()
            })
        })
        .transpose()?;
    let damper = raw
        .damper
        .as_ref()
        .map(|d| -> Result<BlowOff, Invalid> {
            if let Some(k) = d.knee_velocity_m_s {
                positive("damper.knee_velocity_m_s", k)?;
            }
            let knee = |key: &str, own: Option<f64>| -> Result<f64, Invalid> {
                match (own, d.knee_velocity_m_s) {
                    (Some(k), _) => positive(&format!("damper.{key}"), k),
                    (None, Some(k)) => Ok(k),
                    (None, None) => Err(bad("damper.knee_velocity_m_s", format!("missing: give knee_velocity_m_s, or {key}"))),
                }
            };
            let slope = non_negative("damper.slope_after_knee", d.slope_after_knee)?;
            if slope > 1.0 {
                return Err(bad(
                    "damper.slope_after_knee",
                    format!("{} is not allowed: a blow-off damper's slope after the knee is a fraction of the coefficient, 0 to 1", Num(slope)),
                ));
            }
            Ok(BlowOff {
                tension_knee_m_s: knee("tension_knee_velocity_m_s", d.tension_knee_velocity_m_s)?,
                compression_knee_m_s: knee("compression_knee_velocity_m_s", d.compression_knee_velocity_m_s)?,
                slope_after_knee: slope,
            })
        })
        .transpose()?;
    Ok(Corner {
        lift_off: raw.tire.as_ref().is_some_and(|t| t.lift_off),
        bump_stop,
        rebound_stop,
        damper,
        spring,
    })
}

/// Every entry of the state matrix of every extreme corner of the plan (each damper branch, as
/// `sim::check` builds them) is finite and at most [`MAX_RATE`]: a sprung mass of 5e-324 kg
/// made `k/m` infinite and the eigenvalue iteration of `sim::check` loop for ever. The key
/// blamed is the mass when a 1 kg mass would have been fine, else the stiffness or damping.
fn corner_rates_in_range(
    vehicle: &Vehicle,
    extremes: &[RunSpec],
    plan: &Plan,
) -> Result<(), Invalid> {
    let design = matches!(plan, Plan::Design(_));
    for run in extremes {
        let s = &run.suspension;
        for (branch, c) in [
            ("tension", s.tension_damping_ns_per_m),
            ("compression", s.compression_damping_ns_per_m),
        ] {
            let corner = LinearCorner::new(
                vehicle,
                &Suspension::symmetric(s.stiffness_n_per_m, c),
                run.load,
            );
            let a = corner.state_matrix();
            // Column-major: entry i is in row i % 4 and column i / 4. Row 1 is over the sprung
            // mass, row 3 over the unsprung mass; even columns are stiffnesses, odd ones dampings.
            let Some((i, x)) = a.iter().enumerate().find(|(_, x)| !(x.abs() <= MAX_RATE)) else {
                continue;
            };
            let (row, column) = (i % 4, i / 4);
            let (mass_key, mass) = match (row, run.load) {
                (1, Load::Empty) => ("vehicle.sprung_mass_empty_kg", corner.ms),
                (1, Load::Full) => ("vehicle.sprung_mass_full_kg", corner.ms),
                _ => ("vehicle.unsprung_mass_kg", corner.mu),
            };
            let tire = row == 3 && column >= 2;
            let (numerator, source) = match (column % 2, tire) {
                (0, true) if corner.kt > corner.ks => {
                    (corner.ks + corner.kt, "vehicle.tire_stiffness_n_per_mm")
                }
                (1, true) if corner.ct > corner.cs => {
                    (corner.cs + corner.ct, "vehicle.tire_damping_ns_per_mm")
                }
                (0, _) => (
                    corner.ks + if tire { corner.kt } else { 0.0 },
                    match plan {
                        Plan::Design(_) => "design.stiffness_n_per_mm",
                        Plan::Matching { .. } => "matching.stiffness_coefficients",
                        Plan::MapOnly { .. } => "map",
                    },
                ),
                _ => (
                    corner.cs + if tire { corner.ct } else { 0.0 },
                    match (design, branch) {
                        (true, "tension") => "design.tension_damping_ns_per_mm",
                        (true, _) => "design.compression_damping_ns_per_mm",
                        (false, _) if matches!(plan, Plan::MapOnly { .. }) => "map",
                        (false, _) => "matching.damping_coefficients",
                    },
                ),
            };
            let key = if numerator.abs() <= MAX_RATE {
                mass_key
            } else {
                source
            };
            return Err(bad(
                key,
                format!(
                    "out of range: a rate k/m or c/m of the corner reaches {x:e} (at most {MAX_RATE:e}) at {} load, {branch} branch, with a mass of {} kg, stiffness {} N/m, damping {} N·s/m, tire {} N/m",
                    run.load.as_str(),
                    Num(mass),
                    Num(corner.ks),
                    Num(corner.cs),
                    Num(corner.kt)
                ),
            ));
        }
    }
    Ok(())
}

/// The span of each parameter over the whole plan (the stages and the map): stiffness in N/m,
/// damping (the geometric mean of tension and compression) in N·s/m, ratio; (min, max) each.
struct Span {
    stiffness: (f64, f64),
    damping: (f64, f64),
    ratio: (f64, f64),
}

impl Span {
    fn of(plan: &Plan, map: Option<&MapSpec>, initial: &Initial) -> Span {
        let (k0, c0) = (initial.stiffness_n_per_m, initial.damping_ns_per_m);
        let hull = |v: &[f64], scale: f64| {
            (
                scale * v.iter().copied().fold(f64::INFINITY, f64::min),
                scale * v.iter().copied().fold(0.0, f64::max),
            )
        };
        let join = |a: (f64, f64), b: (f64, f64)| (a.0.min(b.0), a.1.max(b.1));
        let point = |v: f64| (v, v);
        let stages = match plan {
            Plan::Design(d) => Span {
                stiffness: point(d.stiffness_n_per_m),
                damping: point(d.equivalent_damping_ns_per_m()),
                ratio: point(d.ratio()),
            },
            // Stage 1 runs at c0 (and ratio 1), stage 2 at ratio 1.
            Plan::Matching {
                stiffness_coefficients,
                damping_coefficients,
                ratios,
                ..
            } => Span {
                stiffness: hull(stiffness_coefficients, k0),
                damping: join(hull(damping_coefficients, c0), point(c0)),
                ratio: join(hull(ratios, 1.0), point(1.0)),
            },
            Plan::MapOnly { .. } => Span {
                stiffness: point(k0),
                damping: point(c0),
                ratio: point(1.0),
            },
        };
        let Some(m) = map else { return stages };
        let axis = |p: Param, scale: f64, stage_span: (f64, f64)| -> (f64, f64) {
            if p == m.x {
                hull(&m.x_coefficients, scale)
            } else if p == m.y {
                hull(&m.y_coefficients, scale)
            } else if let Some(v) = m.fixed {
                point(v * scale)
            } else {
                // The stages' choice lies within their span (the initial values without stages).
                stage_span
            }
        };
        let on_map = Span {
            stiffness: axis(Param::Stiffness, k0, stages.stiffness),
            damping: axis(Param::Damping, c0, stages.damping),
            ratio: axis(Param::Ratio, 1.0, stages.ratio),
        };
        if matches!(plan, Plan::MapOnly { .. }) {
            on_map
        } else {
            Span {
                stiffness: join(stages.stiffness, on_map.stiffness),
                damping: join(stages.damping, on_map.damping),
                ratio: join(stages.ratio, on_map.ratio),
            }
        }
    }
}

/// The corners of the plan's parameter space (for the step-size check).
fn extreme_designs(s: &Scenario) -> Vec<RunSpec> {
    let designs = match &s.plan {
        Plan::Design(d) if s.map.is_none() => vec![*d],
        plan => {
            let span = Span::of(plan, s.map.as_ref(), &s.initial);
            let (kmax, cmax) = (span.stiffness.1, span.damping.1);
            vec![
                Suspension::with_ratio(kmax, cmax, span.ratio.1),
                Suspension::with_ratio(kmax, cmax, span.ratio.0),
            ]
        }
    };
    designs
        .iter()
        .flat_map(|&d| {
            Load::BOTH.map(|load| RunSpec {
                suspension: d,
                load,
            })
        })
        .collect()
}

/// Every key given in `[road]` applies to its kind (`kind_name`, as written).
fn check_road_keys(r: &raw::RawRoad, kind_name: &str) -> Result<(), Invalid> {
    use RawRoadKind as K;
    // Which optional keys each kind takes.
    let present: [(&str, bool); 16] = [
        ("grade", r.grade.is_some()),
        ("duration_s", r.duration_s.is_some()),
        ("segments", r.segments.is_some()),
        ("shape", r.shape.is_some()),
        ("height_mm", r.height_mm.is_some()),
        ("length_m", r.length_m.is_some()),
        ("start_m", r.start_m.is_some()),
        ("spacing_m", r.spacing_m.is_some()),
        ("count", r.count.is_some()),
        ("amplitude_mm", r.amplitude_mm.is_some()),
        ("wavelength_m", r.wavelength_m.is_some()),
        ("file", r.file.is_some()),
        ("lateral_m", r.lateral_m.is_some()),
        ("distance_column", r.distance_column.is_some()),
        ("elevation_column", r.elevation_column.is_some()),
        ("kind", true),
    ];
    let pulse_keys = ["shape", "height_mm", "length_m", "start_m"];
    let allowed: Vec<&str> = match r.kind {
        K::Random => vec!["grade", "duration_s"],
        K::Hybrid => vec!["segments"],
        K::SinglePulse => [&pulse_keys[..], &["duration_s"]].concat(),
        K::Sine => vec!["amplitude_mm", "wavelength_m", "duration_s"],
        K::PulseTrain => [&pulse_keys[..], &["spacing_m", "count", "duration_s"]].concat(),
        K::RandomPulse => [
            &pulse_keys[..],
            &["grade", "spacing_m", "count", "duration_s"],
        ]
        .concat(),
        K::Profile => vec![
            "file",
            "lateral_m",
            "contact_length_m",
            "duration_s",
            "distance_column",
            "elevation_column",
        ],
    };
    for (key, is) in present {
        if is && key != "kind" && !allowed.contains(&key) {
            return Err(bad(
                format!("road.{key}"),
                format!(
                    "does not apply to kind = \"{kind_name}\" (it takes: {})",
                    allowed.join(", ")
                ),
            ));
        }
    }
    Ok(())
}

fn road(r: &raw::RawRoad, min_speed_m_s: f64) -> Result<(RoadKind, f64), Invalid> {
    use RawRoadKind as K;
    let kind_name = match r.kind {
        K::Random => "random",
        K::Hybrid => "hybrid",
        K::SinglePulse => "single_pulse",
        K::Sine => "sine",
        K::PulseTrain => "pulse_train",
        K::RandomPulse => "random_pulse",
        K::Profile => "profile",
    };
    check_road_keys(r, kind_name)?;
    let need = |key: &str, v: Option<f64>| {
        v.ok_or_else(|| {
            bad(
                format!("road.{key}"),
                format!("missing: kind = \"{kind_name}\" needs road.{key}"),
            )
        })
    };
    let duration = |r: &raw::RawRoad| -> Result<f64, Invalid> {
        let d = need("duration_s", r.duration_s)?;
        positive("road.duration_s", d)
    };
    let grade = || {
        r.grade.ok_or_else(|| {
            bad(
                "road.grade",
                format!("missing: kind = \"{kind_name}\" needs road.grade (A to H)"),
            )
        })
    };
    let pulse = || -> Result<Pulse, Invalid> {
        let height = finite("road.height_mm", need("height_mm", r.height_mm)?)?;
        if height == 0.0 {
            return Err(bad(
                "road.height_mm",
                "0 mm is not a pulse: give a height (negative for a pothole)",
            ));
        }
        Ok(Pulse {
            shape: r.shape.unwrap_or(PulseShape::Cosine),
            height_m: in_m("road.height_mm", height)?,
            length_m: positive("road.length_m", need("length_m", r.length_m)?)?,
            start_m: non_negative("road.start_m", r.start_m.unwrap_or(10.0))?,
        })
    };
    let fits = |p: &Pulse, d: f64| -> Result<(), Invalid> {
        let road_m = min_speed_m_s * d;
        if p.start_m + p.length_m > road_m {
            return Err(bad(
                "road.length_m",
                format!(
                    "the pulse ends at {} m, beyond the road's end at the lowest speed ({:.1} m = {:.2} m/s × {} s)",
                    p.start_m + p.length_m,
                    road_m,
                    min_speed_m_s,
                    d
                ),
            ));
        }
        Ok(())
    };
    let train = |p: Pulse| -> Result<PulseTrain, Invalid> {
        let spacing = positive("road.spacing_m", need("spacing_m", r.spacing_m)?)?;
        if spacing < p.length_m {
            return Err(bad(
                "road.spacing_m",
                format!(
                    "{spacing} m is shorter than the pulse length {} m: pulses would overlap",
                    p.length_m
                ),
            ));
        }
        if r.count == Some(0) {
            return Err(bad(
                "road.count",
                "0 pulses is not a train: give at least 1 or leave it out",
            ));
        }
        Ok(PulseTrain {
            pulse: p,
            spacing_m: spacing,
            count: r.count,
        })
    };
    Ok(match r.kind {
        K::Random => (RoadKind::Random { grade: grade()? }, duration(r)?),
        K::Hybrid => {
            let segs = r.segments.as_ref().ok_or_else(|| {
                bad(
                    "road.segments",
                    "missing: kind = \"hybrid\" needs road.segments",
                )
            })?;
            if segs.is_empty() {
                return Err(bad(
                    "road.segments",
                    "a hybrid road needs at least one segment",
                ));
            }
            let mut segments = Vec::new();
            for (i, s) in segs.iter().enumerate() {
                segments.push(Segment {
                    grade: s.grade,
                    duration_s: positive(&format!("road.segments[{i}].duration_s"), s.duration_s)?,
                });
            }
            let total = segments.iter().map(|s| s.duration_s).sum();
            (RoadKind::Hybrid { segments }, total)
        }
        K::SinglePulse => {
            let (p, d) = (pulse()?, duration(r)?);
            fits(&p, d)?;
            (RoadKind::SinglePulse { pulse: p }, d)
        }
        K::Sine => {
            let a = in_m(
                "road.amplitude_mm",
                positive("road.amplitude_mm", need("amplitude_mm", r.amplitude_mm)?)?,
            )?;
            let l = positive("road.wavelength_m", need("wavelength_m", r.wavelength_m)?)?;
            (
                RoadKind::Sine {
                    amplitude_m: a,
                    wavelength_m: l,
                },
                duration(r)?,
            )
        }
        K::PulseTrain => {
            let (p, d) = (pulse()?, duration(r)?);
            fits(&p, d)?;
            (RoadKind::PulseTrain { train: train(p)? }, d)
        }
        K::RandomPulse => {
            let g = grade()?;
            let (p, d) = (pulse()?, duration(r)?);
            fits(&p, d)?;
            (
                RoadKind::RandomPulse {
                    grade: g,
                    train: train(p)?,
                },
                d,
            )
        }
        K::Profile => unreachable!("profile roads are validated by profile_road"),
    })
}

/// A profile road: the keys checked by [`road`], the file read, the durations per speed.
fn profile_road(
    r: &raw::RawRoad,
    speeds_kmh: &[f64],
    path: &Path,
    files: &RoadFiles,
) -> Result<(RoadKind, Vec<f64>, Option<Summary>), Invalid> {
    // The keys that do not apply are refused as for every other kind.
    check_road_keys(r, "profile")?;
    let file = r.file.as_deref().ok_or_else(|| {
        bad(
            "road.file",
            "missing: kind = \"profile\" needs road.file (a .csv, .parquet or .crg file)",
        )
    })?;
    let lateral = finite("road.lateral_m", r.lateral_m.unwrap_or(0.0))?;
    let contact = non_negative("road.contact_length_m", r.contact_length_m.unwrap_or(0.0))?;
    let columns = Columns {
        distance: r.distance_column.clone(),
        elevation: r.elevation_column.clone(),
    };
    let (prof, summary) = match files {
        RoadFiles::Recorded(s) => {
            let source = s
                .source
                .clone()
                .ok_or_else(|| bad("road.file", "the recording describes no road file"))?;
            let p = profile::Profile {
                source,
                dx_m: s.length_m,
                z_m: vec![0.0, 0.0],
                start_m: 0.0,
                mean_m: 0.0,
                grade: 0.0,
            };
            (p, (**s).clone())
        }
        _ => {
            let at = match files {
                RoadFiles::At(p) => p.clone(),
                _ => path.parent().unwrap_or(Path::new(".")).join(file),
            };
            let p = profile::read(&at, file, &columns, lateral).map_err(|e| {
                let key = match e.setting() {
                    Setting::File => "road.file",
                    Setting::LateralM => "road.lateral_m",
                    Setting::DistanceColumn => "road.distance_column",
                    Setting::ElevationColumn => "road.elevation_column",
                };
                bad(key, e.to_string())
            })?;
            let (s, _, _) = Summary::of(
                Some(p.source.clone()),
                &p.z_m,
                p.dx_m,
                p.mean_m,
                p.grade,
                contact,
            );
            (p, s)
        }
    };
    let length = prof.length_m();
    if contact > 0.0 && contact > 0.5 * length {
        return Err(bad(
            "road.contact_length_m",
            format!(
                "{} m is more than half the profile's length {length} m",
                Num(contact)
            ),
        ));
    }
    let durations = match r.duration_s {
        Some(d) => vec![positive("road.duration_s", d)?; speeds_kmh.len()],
        None => speeds_kmh.iter().map(|v| length / (v / 3.6)).collect(),
    };
    let road = RoadKind::Profile(std::sync::Arc::new(ProfileRoad::new(
        std::sync::Arc::new(prof),
        contact,
    )));
    Ok((road, durations, Some(summary)))
}

/// The tables every scenario needs (`initial` has defaults; `matching`/`design` are checked
/// in [`validate`]).
const TOP_LEVEL_SECTIONS: [&str; 4] = ["vehicle", "limits", "road", "run"];

/// Control characters (a stray `\r`, NUL) escaped, so that an error stays one printable line
/// whatever the file holds.
fn one_line(s: &str) -> String {
    if !s.chars().any(char::is_control) {
        return s.to_owned();
    }
    s.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

/// serde's Rust type names in words a scenario author knows.
fn plain_words(message: &str) -> String {
    [
        ("expected f64", "expected a number"),
        ("expected u64", "expected a whole number >= 0"),
        ("expected u32", "expected a whole number >= 0"),
        ("expected a sequence", "expected a list"),
        ("invalid type: sequence,", "invalid type: list,"),
        ("invalid type: map,", "invalid type: table,"),
        ("expected a map", "expected a table"),
    ]
    .iter()
    .fold(message.to_owned(), |m, (from, to)| m.replace(from, to))
}

/// A TOML syntax error's message, with the offending line quoted.
fn syntax_message(message: &str, line: &str) -> String {
    let code = strip_comment(line);
    if let Some(eq) = find_outside_quotes(code, |c| c == '=')
        && code[eq + 1..].trim().is_empty()
    {
        return format!("no value after `=` in `{}`", code.trim());
    }
    let quoted: String = line.trim().chars().take(80).collect();
    if message == "duplicate key" {
        return format!("duplicate key: `{quoted}` sets a key that is already set above");
    }
    if quoted.is_empty() {
        message.to_owned()
    } else {
        format!("{message}: `{quoted}`")
    }
}

/// Byte index of the first character outside quoted strings that satisfies `pred`.
fn find_outside_quotes(s: &str, pred: impl Fn(char) -> bool) -> Option<usize> {
    let mut quote: Option<char> = None;
    let mut escaped = false;
    for (i, c) in s.char_indices() {
        match quote {
            Some(q) => {
                if escaped {
                    escaped = false;
                } else if c == '\\' && q == '"' {
                    escaped = true;
                } else if c == q {
                    quote = None;
                }
            }
            None if c == '"' || c == '\'' => quote = Some(c),
            None if pred(c) => return Some(i),
            None => {}
        }
    }
    None
}

/// A line without its comment.
fn strip_comment(line: &str) -> &str {
    let line = line.trim_end_matches(['\n', '\r']);
    find_outside_quotes(line, |c| c == '#').map_or(line, |i| &line[..i])
}

/// Open minus closed brackets and braces outside strings.
fn bracket_balance(code: &str) -> i64 {
    let mut depth = 0;
    let mut rest = code;
    while let Some(i) = find_outside_quotes(rest, |c| "[]{}".contains(c)) {
        depth += if matches!(rest.as_bytes()[i], b'[' | b'{') {
            1
        } else {
            -1
        };
        rest = &rest[i + 1..];
    }
    depth
}

/// For text that is not TOML: the dotted key on the line that holds byte `at` (the table
/// header in force, then the key before `=`, or the key whose multi-line value it is in),
/// and that line. A best effort, for error messages only.
fn key_near(text: &str, at: usize) -> (String, &str) {
    let join = |header: &str, key: &str| match (header.is_empty(), key.is_empty()) {
        (true, _) => key.to_owned(),
        (false, true) => header.to_owned(),
        (false, false) => format!("{header}.{key}"),
    };
    let mut header = String::new();
    let mut key = String::new();
    let mut depth = 0i64;
    let mut start = 0;
    for line in text.split_inclusive('\n') {
        let end = start + line.len();
        let here = at < end || end >= text.len();
        let code = strip_comment(line);
        if depth > 0 {
            depth = (depth + bracket_balance(code)).max(0);
        } else if code.trim_start().starts_with('[') {
            let name = code.trim().trim_start_matches('[');
            let name = name.split(']').next().unwrap_or(name).trim();
            header = name.to_owned();
            key.clear();
            if here {
                return (header, line.trim_end());
            }
        } else if let Some(eq) = find_outside_quotes(code, |c| c == '=') {
            key = code[..eq].trim().to_owned();
            depth = bracket_balance(&code[eq + 1..]).max(0);
        } else if here {
            // No `=`: take the first word as the key the author meant to set.
            let word: String = code
                .trim()
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || "_-.\"'".contains(*c))
                .collect();
            key = word;
        }
        if here {
            return (join(&header, &key), line.trim_end());
        }
        start = end;
    }
    (join(&header, &key), "")
}

/// 1-based line and column (in characters) of byte offset `at`.
fn line_col(text: &str, at: usize) -> (usize, usize) {
    let at = at.min(text.len());
    let before = &text[..text.floor_char_boundary(at)];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// Maps key paths to places in the file and back, from toml's spanned document tree.
struct Locator<'a> {
    path: &'a Path,
    text: &'a str,
    doc: Option<toml::Spanned<DeTable<'a>>>,
}

impl<'a> Locator<'a> {
    fn new(path: &'a Path, text: &'a str) -> Self {
        Self {
            path,
            text,
            doc: DeTable::parse(text).ok(),
        }
    }

    fn error(&self, offset: Option<usize>, key: String, message: String) -> ScenarioError {
        let (line, column) = offset.map_or((0, 0), |o| line_col(self.text, o));
        ScenarioError {
            file: self.path.to_owned(),
            line,
            column,
            key: one_line(&key),
            message: one_line(&message),
        }
    }

    /// A serde/TOML error: its own span, the key found at that span.
    fn from_toml(&self, e: &toml::de::Error) -> ScenarioError {
        let span = e.span();
        let offset = span.as_ref().map(|s| s.start).unwrap_or(0);
        let message = e.message().trim().replace('\n', " ");
        if self.doc.is_none() {
            // Not TOML: there is no tree to look the key up in, so read it off the text.
            let (key, line) = key_near(self.text, offset);
            return self.error(Some(offset), key, syntax_message(&message, line));
        }
        if let Some(field) = message
            .strip_prefix("missing field `")
            .and_then(|m| m.strip_suffix('`'))
        {
            // The span is the table that lacks the field, or the empty span of the document.
            return match span.and_then(|s| self.table_with_span(s)) {
                Some(table) => {
                    let place = if table.ends_with(']') {
                        table.clone()
                    } else {
                        format!("[{table}]")
                    };
                    self.error(
                        Some(offset),
                        format!("{table}.{field}"),
                        format!("missing key `{field}`, required in {place}"),
                    )
                }
                None if TOP_LEVEL_SECTIONS.contains(&field) => self.error(
                    Some(0),
                    field.to_owned(),
                    format!("missing section: the scenario needs a [{field}] table"),
                ),
                None => self.error(
                    Some(0),
                    field.to_owned(),
                    format!("missing key `{field}`, required at the top of the file"),
                ),
            };
        }
        let key = self.key_at(offset).unwrap_or_default();
        let mut message = plain_words(&message);
        // Quote the offending text when the message does not (`1e400`, `[0.001]`).
        if let Some(found) = span.and_then(|s| self.text.get(s)).map(str::trim)
            && !found.is_empty()
            && found.len() <= 60
            && !found.contains('\n')
            && !message.contains(found.trim_matches(['"', '\'']))
        {
            message = format!("{message}: `{found}`");
        }
        self.error(Some(offset), key, message)
    }

    /// The dotted path of the table (or array item that is a table) whose span is `span`.
    fn table_with_span(&self, span: std::ops::Range<usize>) -> Option<String> {
        fn walk(t: &DeTable, span: &std::ops::Range<usize>, prefix: &str) -> Option<String> {
            for (k, v) in t.iter() {
                let path = if prefix.is_empty() {
                    k.get_ref().to_string()
                } else {
                    format!("{prefix}.{}", k.get_ref())
                };
                match v.get_ref() {
                    DeValue::Table(inner) => {
                        if v.span() == *span {
                            return Some(path);
                        }
                        if let Some(p) = walk(inner, span, &path) {
                            return Some(p);
                        }
                    }
                    DeValue::Array(a) => {
                        for (i, item) in a.iter().enumerate() {
                            if let DeValue::Table(inner) = item.get_ref() {
                                let ip = format!("{path}[{i}]");
                                if item.span() == *span {
                                    return Some(ip);
                                }
                                if let Some(p) = walk(inner, span, &ip) {
                                    return Some(p);
                                }
                            }
                        }
                    }
                    _ => {}
                }
            }
            None
        }
        walk(self.doc.as_ref()?.get_ref(), &span, "")
    }

    /// A validation error at a dotted key path (`a.b[2].c`): the value's place, or the
    /// deepest existing parent's.
    fn at_key(&self, key: &str, message: String) -> ScenarioError {
        let offset = self.doc.as_ref().map(|d| {
            let mut span = 0;
            let mut table: Option<&DeTable> = Some(d.get_ref());
            for part in key.split('.').filter(|p| !p.is_empty()) {
                let (name, idx) = match part.split_once('[') {
                    Some((n, rest)) => (n, rest.trim_end_matches(']').parse::<usize>().ok()),
                    None => (part, None),
                };
                let Some(t) = table else { break };
                let Some(v) = t.get(name) else { break };
                span = v.span().start;
                table = None;
                let mut cur = v;
                if let (Some(i), DeValue::Array(a)) = (idx, v.get_ref())
                    && let Some(item) = a.get(i)
                {
                    span = item.span().start;
                    cur = item;
                }
                if let DeValue::Table(t) = cur.get_ref() {
                    table = Some(t);
                }
            }
            span
        });
        self.error(offset, key.to_owned(), message)
    }

    /// The deepest key whose key or value span contains `offset`.
    fn key_at(&self, offset: usize) -> Option<String> {
        fn walk(t: &DeTable, offset: usize, prefix: &str, best: &mut Option<String>) {
            for (k, v) in t.iter() {
                let path = if prefix.is_empty() {
                    k.get_ref().to_string()
                } else {
                    format!("{prefix}.{}", k.get_ref())
                };
                let ks = k.span();
                let vs = v.span();
                let inside = (ks.start <= offset && offset < ks.end.max(ks.start + 1))
                    || (vs.start <= offset && offset < vs.end);
                if inside {
                    *best = Some(path.clone());
                }
                match v.get_ref() {
                    DeValue::Table(t) => walk(t, offset, &path, best),
                    DeValue::Array(a) => {
                        for (i, item) in a.iter().enumerate() {
                            let ip = format!("{path}[{i}]");
                            let s = item.span();
                            if s.start <= offset && offset < s.end {
                                *best = Some(ip.clone());
                            }
                            if let DeValue::Table(t) = item.get_ref() {
                                walk(t, offset, &ip, best);
                            }
                        }
                    }
                    _ => {}
                }
            }
        }
        let doc = self.doc.as_ref()?;
        let mut best = None;
        walk(doc.get_ref(), offset, "", &mut best);
        best
    }
}
