//! `suspviz replay`: a recording opened in the Rerun viewer, or (`--verify`) re-simulated
//! from its stored scenario and compared with its stored indexes bit for bit.

use std::path::{Path, PathBuf};

use anyhow::bail;

use super::{road_copy, viewer};
use crate::error::UsageError;
use crate::method::engine;
use crate::method::outcome::Outcome;
use crate::method::plan::{Options, TimeSeries};
use crate::output::stored::{self, Stored};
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
    let stored = stored::load(&dir)?;
    let files = road_files(&dir, &stored)?;
    let scenario = scenario::parse_with(
        &dir.join("scenario.toml"),
        &stored.scenario_text,
        &files,
        &stored.parts,
    )
    .map_err(|e| UsageError(e.to_string()))?;
    let opts = Options {
        timeseries: TimeSeries::None,
        decimate: 1,
        jobs: 1,
    };
    let fresh = engine::run(&scenario, &opts, &mut [], &|_| {})?;
    let (mismatches, compared) = compare(&fresh, &stored);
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

/// Where the re-simulation finds a profile road: the copy the recording keeps (or, in a
/// recording written before copies were kept, the file the run read), the very bytes the run
/// read (see [`road_copy::find`]).
fn road_files(dir: &Path, stored: &Stored) -> anyhow::Result<RoadFiles> {
    match stored.road.as_ref().and_then(|r| r.source.as_ref()) {
        None => Ok(RoadFiles::Relative),
        Some(source) => Ok(RoadFiles::At(road_copy::find(dir, source)?)),
    }
}

/// Compares every re-simulated cell's indexes with the stored ones, bit for bit (a diverged
/// run's missing values match); prints each that differs. Returns (differing, compared).
fn compare(fresh: &Outcome, stored: &Stored) -> (usize, usize) {
    let stored_cells = stored.indexes_by_cell();
    let mut mismatches = 0;
    let mut compared = 0;
    for stage in &fresh.stages {
        for p in &stage.points {
            for c in &p.cells {
                compared += 1;
                let mine = crate::method::indexes::engineering_units(&c.indexes);
                let theirs = stored_cells.get(&(
                    stage.stage,
                    p.index as i32,
                    c.speed_kmh.to_bits(),
                    c.seed as i64,
                ));
                let same = match theirs {
                    Some(t) => t.iter().zip(mine).all(|(a, b)| match a {
                        Some(a) => a.to_bits() == b.to_bits(),
                        None => c.diverged,
                    }),
                    None => false,
                };
                if !same {
                    mismatches += 1;
                    eprintln!(
                        "differs: stage {} point {} speed {} km/h seed {}",
                        stage.stage.as_str(),
                        p.index,
                        c.speed_kmh,
                        c.seed
                    );
                }
            }
        }
    }
    (mismatches, compared)
}
