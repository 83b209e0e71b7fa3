//! Validation: the scenario as written ([`RawScenario`]) into a typed [`Scenario`] in SI
//! units, one section at a time. Every refusal names the dotted key it concerns; the caller
//! finds its place in the file.

pub(super) mod corner;
pub(super) mod damage;
mod extremes;
mod limits;
mod map;
pub(crate) mod numbers;
pub mod parts;
mod profile;
pub(super) mod road;
pub(super) mod run;
pub(super) mod stages;
pub(super) mod two_axle;
mod vehicle;
mod vehicle_plan;

use std::path::Path;

use crate::scenario::raw::RawScenario;
use crate::scenario::{RoadFiles, Scenario};
use crate::vehicle::Vehicle;

/// A validation failure: the dotted key it concerns (`run.speeds_kmh[2]`; empty: none) and
/// what is wrong, with the offending value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{key}: {message}")]
pub struct Invalid {
    pub key: String,
    pub message: String,
}

impl Invalid {
    pub fn new(key: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            key: key.into(),
            message: message.into(),
        }
    }
}

/// Longest scenario name: it names a folder, with a `.NAME.tmp-PID` sibling.
const MAX_NAME_CHARS: usize = 128;

/// The scenario `raw`, read from `text` at `path` (a profile road's file is found as `files`
/// says), checked section by section in the order of the file, then as a whole.
pub fn validate(
    raw: RawScenario,
    text: &str,
    path: &Path,
    files: &RoadFiles,
    part_files: &parts::PartFiles,
) -> Result<Scenario, Invalid> {
    let name = name(&raw.name)?;
    let vehicle = vehicle::vehicle(&raw.vehicle)?;
    let limits = limits::limits(&raw.limits, raw.bump_stop.is_some())?;
    // Measured parts first: the stages start from them.
    let reader = parts::PartReader::new(path, part_files);
    let measured = parts::measured(
        "",
        raw.damper.as_ref(),
        raw.spring.as_ref(),
        vehicle.sprung_mass_full_kg,
        &reader,
    )?;
    let initial = measured.initial(vehicle::initial(&raw.initial, &vehicle)?);
    let step = run::run(&raw.run)?;
    let road = road::road(&raw.road, &raw.run.speeds_kmh, &step, path, files)?;
    let sim = run::sim(&step, &road.durations_s, road.duration_key)?;
    let damage = raw
        .damage
        .as_ref()
        .map(|d| damage::damage(d, raw.run.speeds_kmh.len()))
        .transpose()?;
    let map = map::map(&raw)?;
    let (plan, feasible_share) = stages::plan(&raw, &measured)?;
    damage::relative_cap(
        limits.relative_damage_cap,
        damage.as_ref(),
        matches!(plan, crate::scenario::Plan::Design(_)),
    )?;
    let span = extremes::Span::of(&plan, map.as_ref(), &initial);
    let vehicle = Vehicle {
        corner: corner::corner(&raw, &vehicle, span.stiffness.0, &measured)?,
        ..vehicle
    };
    let scenario = Scenario {
        name,
        description: raw.description.clone(),
        source_text: text.to_owned(),
        vehicle,
        travel_limit_m: limits.travel_limit_m,
        tire_load_cap: limits.tire_load_cap,
        bump_stop_force_cap: limits.bump_stop_force_cap,
        time_off_ground_cap: limits.time_off_ground_cap,
        relative_damage_cap: limits.relative_damage_cap,
        initial,
        road: road.road,
        road_summary: road.summary,
        speeds_kmh: raw.run.speeds_kmh.clone(),
        durations_s: road.durations_s,
        seeds: raw.run.seeds.clone(),
        sim,
        plan,
        map,
        feasible_share,
        max_runs: raw.run.max_runs,
        damage,
        part_files: reader.into_read(),
        part_sources: parts::sources("", &measured, raw.damper.as_ref(), raw.spring.as_ref()),
    };
    extremes::plan_fits(&scenario)?;
    Ok(scenario)
}

/// The name, trimmed: letters, digits, `_` and `-`, at most [`MAX_NAME_CHARS`].
fn name(raw: &str) -> Result<String, Invalid> {
    let name = raw.trim().to_owned();
    if name.is_empty()
        || !name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    {
        return Err(Invalid::new(
            "name",
            format!(
                "{raw:?} is not allowed: use letters, digits, '_' and '-' (it names the output folder)"
            ),
        ));
    }
    if name.chars().count() > MAX_NAME_CHARS {
        return Err(Invalid::new(
            "name",
            format!(
                "{raw:?} is too long: at most {MAX_NAME_CHARS} characters (it names the output folder)"
            ),
        ));
    }
    Ok(name)
}
