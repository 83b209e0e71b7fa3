//! A recording folder read back: the rows of `indexes.parquet` through the table declaration,
//! the scenario from their key-value metadata, and the result model
//! ([`crate::method::outcome`]) rebuilt by the engine's own [`analyse`], never from the
//! simulation. `suspviz report` and `replay --verify` start here; a two-axle folder's study
//! is rebuilt in [`vehicle`].

pub mod vehicle;

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::anyhow;

use super::table::{self, INDEX_COLUMNS, IndexRow};
use crate::error::UsageError;
use crate::method::indexes::from_engineering_units;
use crate::method::outcome::{Cell, Outcome, Point, analyse};
use crate::method::plan::Stage;
use crate::scenario::{self, Scenario};
use crate::sim::RunStats;
use crate::vehicle::Suspension;

/// Fields of a row beside their column names: `named!(r; index1, index2)` is
/// `[("index1", r.index1), ("index2", r.index2)]`.
macro_rules! named {
    ($r:expr; $($field:ident),+ $(,)?) => {
        [$((stringify!($field), $r.$field)),+]
    };
}
use named;

/// What `indexes.parquet` holds, read back.
pub struct Stored {
    pub scenario_text: String,
    /// The suspviz version that wrote the folder, if recorded.
    pub version: Option<String>,
    /// A profile road's description, as the run recorded it.
    pub road: Option<crate::road::roughness::Summary>,
    /// The measured parts' files, as the run read them.
    pub parts: scenario::PartFiles,
    pub rows: Vec<IndexRow>,
}

impl Stored {
    /// Index1–7 in table units (None = null) per (stage, point, speed bits, seed).
    pub fn indexes_by_cell(&self) -> BTreeMap<(Stage, i32, u64, i64), [Option<f64>; 7]> {
        self.rows
            .iter()
            .map(|r| {
                (
                    (r.stage, r.point, r.speed_kmh.to_bits(), r.seed),
                    r.indexes(),
                )
            })
            .collect()
    }
}

/// Reads `indexes.parquet` of a recording folder.
pub fn load(dir: &Path) -> anyhow::Result<Stored> {
    let path = dir.join("indexes.parquet");
    let read = table::read(&path, INDEX_COLUMNS)?;
    let scenario_text = read
        .metadata
        .get("suspviz.scenario")
        .cloned()
        .ok_or_else(|| {
            UsageError(format!(
                "{} has no suspviz.scenario metadata: is it a table written by `suspviz run`? (pandas' to_parquet drops a table's metadata; write an edited table back with pyarrow, keeping it: pq.write_table(pa.Table.from_pandas(df, preserve_index=False).replace_schema_metadata(pq.read_schema(f).metadata), f))",
                path.display()
            ))
        })?;
    let road = match read.metadata.get("suspviz.road") {
        Some(j) => Some(serde_json::from_str(j).map_err(|e| {
            UsageError(format!(
                "{}: the suspviz.road metadata is not readable: {e}",
                path.display()
            ))
        })?),
        None => None,
    };
    let parts = crate::output::recorded_parts(&read.metadata)
        .map_err(|e| UsageError(format!("{}: {e}", path.display())))?;
    Ok(Stored {
        scenario_text,
        version: read.metadata.get("suspviz.version").cloned(),
        road,
        parts,
        rows: read.rows,
    })
}

/// The load spectra of a recording folder (`spectra.parquet`), none where it has none.
pub fn spectra(dir: &Path) -> anyhow::Result<Vec<table::SpectrumRow>> {
    let path = dir.join("spectra.parquet");
    if !path.exists() {
        return Ok(Vec::new());
    }
    Ok(table::read(&path, table::SPECTRUM_COLUMNS)?.rows)
}

/// The first column of a corner's row that a run that did not diverge leaves null, where
/// `run` writes a value: Index1–7, the comfort and tire figures, and with `damage` the damage
/// of each force it counts (a null would be read as 0 or NaN).
fn missing_corner_value(r: &IndexRow, damage: Option<&scenario::Damage>) -> Option<&'static str> {
    if r.diverged {
        return None;
    }
    let corner = named!(r;
        index1, index2, index3, index4, index5, index6, index7,
        weighted_rms_empty_m_s2, weighted_rms_full_m_s2, vdv_empty_m_s175, vdv_full_m_s175,
        crest_factor_empty, crest_factor_full,
        peak_sprung_acceleration_empty_m_s2, peak_sprung_acceleration_full_m_s2,
        peak_tire_load_coefficient_empty, peak_tire_load_coefficient_full,
        time_off_ground_empty_s, time_off_ground_full_s,
    );
    let counted =
        |yes: bool, of: [(&'static str, Option<f64>); 2]| if yes { of.to_vec() } else { vec![] };
    let (suspension, tire) = damage.map_or((false, false), |d| (d.suspension_force, d.tire_force));
    corner
        .into_iter()
        .chain(counted(
            suspension,
            named!(r; suspension_damage_empty_per_km, suspension_damage_full_per_km),
        ))
        .chain(counted(
            tire,
            named!(r; tire_damage_empty_per_km, tire_damage_full_per_km),
        ))
        .find(|(_, v)| v.is_none())
        .map(|(name, _)| name)
}

/// The cell a stored row describes (the statistics the tables keep; the rest 0).
fn cell_of(r: &IndexRow) -> Cell {
    let v = r.indexes().map(|x| x.unwrap_or(f64::NAN));
    let stats = |w: Option<f64>,
                 vdv: Option<f64>,
                 acc: Option<f64>,
                 tire: Option<f64>,
                 off: Option<f64>,
                 corner: [Option<f64>; 5]| RunStats {
        weighted_rms_m_s2: w.unwrap_or(0.0),
        vdv_m_s175: vdv.unwrap_or(0.0),
        peak_sprung_acceleration_m_s2: acc.unwrap_or(0.0),
        peak_tire_load_coefficient: tire.unwrap_or(0.0),
        time_off_ground_s: off.unwrap_or(0.0),
        bump_stop_contact_s: corner[0],
        peak_bump_stop_force_n: corner[1],
        rebound_stop_contact_s: corner[2],
        peak_rebound_stop_force_n: corner[3],
        peak_tire_force_n: corner[4],
        diverged: r.diverged,
        ..Default::default()
    };
    let mut empty = stats(
        r.weighted_rms_empty_m_s2,
        r.vdv_empty_m_s175,
        r.peak_sprung_acceleration_empty_m_s2,
        r.peak_tire_load_coefficient_empty,
        r.time_off_ground_empty_s,
        [
            r.bump_stop_contact_empty_s,
            r.peak_bump_stop_force_empty_n,
            r.rebound_stop_contact_empty_s,
            r.peak_rebound_stop_force_empty_n,
            r.peak_tire_force_empty_n,
        ],
    );
    let mut full = stats(
        r.weighted_rms_full_m_s2,
        r.vdv_full_m_s175,
        r.peak_sprung_acceleration_full_m_s2,
        r.peak_tire_load_coefficient_full,
        r.time_off_ground_full_s,
        [
            r.bump_stop_contact_full_s,
            r.peak_bump_stop_force_full_n,
            r.rebound_stop_contact_full_s,
            r.peak_rebound_stop_force_full_n,
            r.peak_tire_force_full_n,
        ],
    );
    (empty.suspension_damage_per_km, empty.tire_damage_per_km) =
        (r.suspension_damage_empty_per_km, r.tire_damage_empty_per_km);
    (full.suspension_damage_per_km, full.tire_damage_per_km) =
        (r.suspension_damage_full_per_km, r.tire_damage_full_per_km);
    Cell::with_indexes(
        r.speed_kmh,
        r.seed as u64,
        empty,
        full,
        from_engineering_units(v),
        r.diverged,
    )
}

/// Rebuilds every stage from the stored rows and analyses it with the engine's own function.
pub fn rebuild(stored: &Stored, scenario: &Scenario) -> anyhow::Result<Outcome> {
    if stored.rows.is_empty() {
        return Err(UsageError("indexes.parquet has no rows".to_owned()).into());
    }
    let mut by_point: BTreeMap<(Stage, i32), Vec<&IndexRow>> = BTreeMap::new();
    for r in &stored.rows {
        by_point.entry((r.stage, r.point)).or_default().push(r);
    }
    // Cells speed-major, then seed, in the scenario's order (as the run produced them).
    let pos = |r: &IndexRow| {
        (
            scenario
                .speeds_kmh
                .iter()
                .position(|&v| v == r.speed_kmh)
                .unwrap_or(usize::MAX),
            scenario
                .seeds
                .iter()
                .position(|&v| v as i64 == r.seed)
                .unwrap_or(usize::MAX),
        )
    };
    let expected = scenario.speeds_kmh.len() * scenario.seeds.len();
    let mut stages = Vec::new();
    for stage in Stage::ALL {
        let mut pts = Vec::new();
        let mut start = 0;
        for ((_, p), rows) in by_point.range((stage, i32::MIN)..=(stage, i32::MAX)) {
            let mut rows = rows.clone();
            rows.sort_by_key(|r| pos(r));
            if rows.len() != expected {
                return Err(UsageError(format!(
                    "indexes.parquet: stage {} point {p} has {} rows, expected {expected} (one per speed and seed; was the table edited?)",
                    stage.as_str(),
                    rows.len()
                ))
                .into());
            }
            // A null where `run` writes a value would read as 0 or NaN.
            if let Some((r, column)) = rows
                .iter()
                .find_map(|r| missing_corner_value(r, scenario.damage.as_ref()).map(|c| (r, c)))
            {
                return Err(UsageError(format!(
                    "indexes.parquet: stage {} point {p} at {} km/h, seed {}: {column} is null in a run that did not diverge (was the table edited?)",
                    stage.as_str(),
                    r.speed_kmh,
                    r.seed
                ))
                .into());
            }
            let first = rows[0];
            if first.start {
                start = pts.len();
            }
            let suspension = Suspension {
                stiffness_n_per_m: first.stiffness_n_per_mm * 1e3,
                tension_damping_ns_per_m: first.tension_damping_ns_per_mm * 1e3,
                compression_damping_ns_per_m: first.compression_damping_ns_per_mm * 1e3,
            };
            pts.push(Point::new(
                stage,
                *p as usize,
                first.coefficient,
                suspension,
                rows.iter().map(|r| cell_of(r)).collect(),
            ));
        }
        let planned = stage == Stage::Map && scenario.map.is_some()
            || crate::method::plan::stages(scenario).contains(&stage);
        if pts.is_empty() {
            if planned {
                return Err(UsageError(format!(
                    "indexes.parquet has no rows of stage {}, which the scenario runs (was the table edited?)",
                    stage.as_str()
                ))
                .into());
            }
            continue;
        }
        // The design the stage starts from: the previous stage's choice.
        let carried = stages.last().map_or_else(
            || crate::method::plan::initial_design(scenario),
            |s: &crate::method::outcome::StageResult| s.chosen_point().suspension,
        );
        if stage != Stage::Map {
            let grid = crate::method::plan::stage_points(scenario, stage, &carried);
            if !planned || grid.points.len() != pts.len() {
                return Err(UsageError(format!(
                    "indexes.parquet: stage {} has {} points, the scenario's {} (was the table edited?)",
                    stage.as_str(),
                    pts.len(),
                    if planned { grid.points.len() } else { 0 }
                ))
                .into());
            }
        }
        if stage == Stage::Map {
            let grid = crate::method::plan::stage_points(scenario, Stage::Map, &carried)
                .map
                .ok_or_else(|| {
                    UsageError("indexes.parquet has map rows, the scenario no [map]".to_owned())
                })?;
            if grid.nx() * grid.ny() != pts.len() {
                return Err(UsageError(format!(
                    "indexes.parquet: the map has {} points, the scenario's [map] {}",
                    pts.len(),
                    grid.nx() * grid.ny()
                ))
                .into());
            }
            let map = crate::method::outcome::analyse_map(scenario, pts, start, grid, &stages);
            stages.push(map);
        } else {
            let st = analyse(scenario, stage, pts, start, &stages);
            stages.push(st);
        }
    }
    Outcome::new(stages).ok_or_else(|| UsageError("indexes.parquet has no rows".to_owned()).into())
}

/// A scenario text stored in a table's metadata (`suspviz.scenario`), read as if it were
/// `dir`'s `scenario.toml`, that no longer validates: bad input, said by `what` and placed by
/// its line and column in that text (the folder's own `scenario.toml`, which may be missing
/// or differ, is not what was read). An error in a file the text names (a measured part's
/// table) keeps that file's place.
pub fn stored_scenario_error(what: &str, dir: &Path, e: scenario::ScenarioError) -> UsageError {
    if e.file != dir.join("scenario.toml") {
        return UsageError(format!("{what}: {e}"));
    }
    UsageError(format!("{what}{}", e.in_text()))
}

/// How [`stored_scenario_error`] names the scenario of `dir`'s `indexes.parquet`.
pub fn in_table(dir: &Path) -> String {
    format!(
        "{}: the scenario stored in it (suspviz.scenario) no longer validates",
        dir.join("indexes.parquet").display()
    )
}

/// The scenario and the outcome a recording folder holds, from its tables alone.
pub fn read_folder(dir: &Path) -> anyhow::Result<(Scenario, Outcome)> {
    read_stored(dir, &load(dir)?)
}

/// [`read_folder`] of the table `stored` read from `dir`.
pub fn read_stored(dir: &Path, stored: &Stored) -> anyhow::Result<(Scenario, Outcome)> {
    // A profile road is not read again: the recorded description stands in for it.
    let files = stored
        .road
        .clone()
        .map_or(scenario::RoadFiles::Relative, |r| {
            scenario::RoadFiles::Recorded(Box::new(r))
        });
    let scenario = scenario::parse_with(
        &dir.join("scenario.toml"),
        &stored.scenario_text,
        &files,
        &stored.parts,
    )
    // A recording that is not what `run` wrote (edited, from another tool): bad input.
    .map_err(|e| stored_scenario_error(&in_table(dir), dir, e))?;
    let outcome = rebuild_in(dir, stored, &scenario)?;
    Ok((scenario, outcome))
}

/// [`rebuild`] of the folder `dir`'s table, its errors naming the folder (a table that is
/// not what `run` wrote stays bad input).
pub fn rebuild_in(dir: &Path, stored: &Stored, scenario: &Scenario) -> anyhow::Result<Outcome> {
    rebuild(stored, scenario).map_err(|e| match e.downcast::<UsageError>() {
        Ok(u) => UsageError(format!("{}: {u}", dir.display())).into(),
        Err(e) => anyhow!("{}: {e}", dir.display()),
    })
}
