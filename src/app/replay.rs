//! `suspviz replay`: a recording opened in the Rerun viewer, or (`--verify`) re-simulated
//! from its stored scenario and compared with its stored indexes bit for bit.

use std::path::{Path, PathBuf};

use anyhow::bail;

use super::{road_copy, viewer};
use crate::method::engine;
use crate::method::outcome::Outcome;
use crate::method::plan::{Options, TimeSeries};
use crate::output::stored::{self, Stored};
use crate::output::table::IndexRow;
use crate::scenario::{self, RoadFiles};

/// What `replay` is asked to do.
#[derive(Debug, Clone)]
pub struct ReplayArgs {
    /// A recording folder or one .rrd file.
    pub path: PathBuf,
    /// Re-simulate and confirm identical indexes.
    pub verify: bool,
}

/// `suspviz replay`.
pub fn replay(args: &ReplayArgs) -> anyhow::Result<()> {
    if !args.verify {
        return viewer::open(&args.path);
    }
    let dir = if args.path.is_file() {
        args.path.parent().unwrap_or(Path::new(".")).to_owned()
    } else {
        args.path.clone()
    };
    crate::output::shard::refuse_shard_folder(&dir)?;
    let stored = stored::load(&dir)?;
    let files = road_files(&dir, &stored)?;
    if scenario::declares_two_axle(&stored.scenario_text) {
        return verify_two_axle(&dir, &stored, &files);
    }
    let scenario = scenario::parse_with(
        &dir.join("scenario.toml"),
        &stored.scenario_text,
        &files,
        &stored.parts,
    )
    .map_err(|e| stored::stored_scenario_error(&stored::in_table(&dir), &dir, e))?;
    // A table whose stages or points are not the scenario's was edited: refused by name
    // before anything is simulated, as `report` refuses it.
    stored::rebuild_in(&dir, &stored, &scenario)?;
    let opts = Options {
        timeseries: TimeSeries::None,
        decimate: 1,
        jobs: 1,
    };
    let fresh = engine::run(&scenario, &opts, &mut [], &|_| {})?;
    let (mismatches, compared) = compare(&fresh, &stored, &scenario.vehicle);
    conclude(&dir, &stored, mismatches, compared)
}

/// The verdict: every stored row re-simulated identically, or how many differ (an error).
fn conclude(dir: &Path, stored: &Stored, mismatches: usize, compared: usize) -> anyhow::Result<()> {
    if mismatches > 0 || compared != stored.rows.len() {
        let recorded_by = match stored.version.as_deref() {
            Some(v) if v != crate::output::VERSION => {
                format!(
                    "; it was written by suspviz {v} and this is {}, whose numerics may differ in the last bits",
                    crate::output::VERSION
                )
            }
            _ => String::new(),
        };
        bail!(
            "{mismatches} of {compared} rows differ from {} (stored rows: {}){recorded_by}",
            dir.display(),
            stored.rows.len()
        );
    }
    println!(
        "verified: {compared} rows of indexes re-simulated identically from the stored scenario"
    );
    Ok(())
}

/// `replay --verify` of a two-axle recording: its stages, map or design simulated again
/// from the stored scenario as `run` simulates them, and every row of `indexes.parquet`
/// (stage × sweep point × speed × seed × axle, in the order the run wrote them) compared
/// with the stored one.
fn verify_two_axle(dir: &Path, stored: &Stored, files: &RoadFiles) -> anyhow::Result<()> {
    let scenario = stored_two_axle(dir, stored, files)?;
    let fresh = super::vehicle::fresh_index_rows(&scenario)?;
    let mut mismatches = 0;
    for (i, mine) in fresh.iter().enumerate() {
        let axle = |a: Option<crate::vehicle::Axle>| a.map_or("-", |a| a.as_str());
        let place = format!(
            "record {}: stage {} ({} axle) point {} speed {} km/h seed {} axle {}",
            i + 1,
            mine.stage.as_str(),
            axle(mine.sweep_axle),
            mine.point,
            mine.speed_kmh,
            mine.seed,
            axle(mine.axle)
        );
        let Some(theirs) = stored.rows.get(i) else {
            mismatches += 1;
            eprintln!("differs: {place}: no stored row");
            continue;
        };
        if let Some((name, stored_value, fresh_value)) = first_difference(theirs, mine) {
            mismatches += 1;
            eprintln!("differs: {place}: {name} stored {stored_value}, re-simulated {fresh_value}");
        }
    }
    conclude(dir, stored, mismatches, fresh.len())
}

/// The first column in which two rows of `indexes.parquet` differ, each value as the table
/// prints it (the shortest text that reads back as the same double): (column, `a`'s, `b`'s).
fn first_difference(a: &IndexRow, b: &IndexRow) -> Option<(&'static str, String, String)> {
    use crate::output::table::INDEX_COLUMNS;
    let text = |c: &crate::output::table::Column<_>, r: &IndexRow| {
        let a = (c.build)(std::slice::from_ref(r));
        if a.is_null(0) {
            "null".to_owned()
        } else {
            arrow::util::display::array_value_to_string(&a, 0).unwrap_or_default()
        }
    };
    INDEX_COLUMNS
        .iter()
        .map(|col| (col.name, text(col, a), text(col, b)))
        .find(|(_, x, y)| x != y)
}

/// The two-axle scenario stored in a folder's `indexes.parquet`, validated again with its
/// road files and parts as the run read them; an error names the table.
pub(super) fn stored_two_axle(
    dir: &Path,
    stored: &Stored,
    files: &RoadFiles,
) -> anyhow::Result<crate::scenario::two_axle::VehicleScenario> {
    scenario::parse_two_axle_with(
        &dir.join("scenario.toml"),
        &stored.scenario_text,
        files,
        &stored.parts,
    )
    .map_err(|e| stored::stored_scenario_error(&stored::in_table(dir), dir, e).into())
}

/// Where the re-simulation finds a profile road: the copy the recording keeps (or, in a
/// recording written before copies were kept, the file the run read), the very bytes the run
/// read (see [`road_copy::find`]).
pub(super) fn road_files(dir: &Path, stored: &Stored) -> anyhow::Result<RoadFiles> {
    match stored.road.as_ref().and_then(|r| r.source.as_ref()) {
        None => Ok(RoadFiles::Relative),
        Some(source) => Ok(RoadFiles::At(road_copy::find(dir, source)?)),
    }
}

/// Compares every re-simulated cell's row of `indexes.parquet` with the stored one, column by
/// column and bit for bit (each value as the table prints it: the shortest text that reads
/// back as the same double); prints each row that differs, with its first differing column.
/// Returns (differing, compared).
fn compare(fresh: &Outcome, stored: &Stored, vehicle: &crate::vehicle::Vehicle) -> (usize, usize) {
    let by_cell: std::collections::BTreeMap<_, _> = stored
        .rows
        .iter()
        .map(|r| ((r.stage, r.point, r.speed_kmh.to_bits(), r.seed), r))
        .collect();
    let mut mismatches = 0;
    let mut compared = 0;
    for stage in &fresh.stages {
        for p in &stage.points {
            for c in &p.cells {
                compared += 1;
                let mine = crate::output::parquet::index_row(stage, vehicle, p, c);
                let place = format!(
                    "stage {} point {} speed {} km/h seed {}",
                    stage.stage.as_str(),
                    p.index,
                    c.speed_kmh,
                    c.seed
                );
                let Some(theirs) =
                    by_cell.get(&(mine.stage, mine.point, mine.speed_kmh.to_bits(), mine.seed))
                else {
                    mismatches += 1;
                    eprintln!("differs: {place}: no stored row");
                    continue;
                };
                if let Some((name, stored_value, fresh_value)) = first_difference(theirs, &mine) {
                    mismatches += 1;
                    eprintln!(
                        "differs: {place}: {name} stored {stored_value}, re-simulated {fresh_value}"
                    );
                }
            }
        }
    }
    (mismatches, compared)
}
