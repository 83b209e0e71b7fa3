//! A shard's folder, `OUT/NAME/shards/I-of-N/` (the split is [`crate::method::shard`]'s):
//! - `runs.parquet`: every run's statistics in SI units at full precision
//!   ([`crate::output::table::RunRow`]; a two-axle run's two corners as two rows), which the
//!   merge rebuilds the cells from, so the merged analysis is the unsharded one bit for bit;
//! - `vehicle_runs.parquet` (two-axle maps): each vehicle run's pitch, body and seat
//!   statistics ([`crate::output::table::VehicleRunRow`]);
//! - `indexes.parquet`: its cells as rows of the final table, readable before any merge
//!   (`OUT/NAME/shards/*/indexes.parquet`); the columns that need the whole map are not known
//!   yet: `point_feasible` and `chosen` false, `objective` null, `seed_share` null;
//! - `shard.json`: which shard of how many, the suspviz version and the run's options.
//!
//! [`quarter::write`] and [`vehicle::write`] make one; [`gather`] reads and checks them all
//! for `suspviz merge`, whichever layout the shards' scenario has.

pub mod quarter;
pub mod vehicle;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::VERSION;
use super::table::{self, RUN_COLUMNS, RunRow};
use crate::error::UsageError;
use crate::method::engine::MapWork;
use crate::method::plan::{Options, SweepStats, TimeSeries};
use crate::method::shard::{SHARDS_DIR, Shard};
use crate::scenario::{self, AnyScenario, Scenario};

const MANIFEST: &str = "shard.json";
const RUNS: &str = "runs.parquet";

/// What a shard records about itself, beside its tables.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
struct Manifest {
    shard: usize,
    of: usize,
    suspviz_version: String,
    scenario_name: String,
    /// `selected`, `all` or `none`: the time series the merge traces.
    timeseries: String,
    decimate: usize,
    /// Its work items, `[first, end)`.
    items: [usize; 2],
    runs: usize,
}

/// Refuses a shard's own folder where a whole run's is needed (`report`, `replay`): it holds
/// a slice of a map's rows, without the points' judgement or the reports, which `merge`
/// makes.
pub fn refuse_shard_folder(dir: &Path) -> Result<(), UsageError> {
    if !dir.join(MANIFEST).is_file() {
        return Ok(());
    }
    let what = manifest(dir).ok().map_or_else(
        || "a shard of a map".to_owned(),
        |m| format!("shard {}/{} of the map {}", m.shard, m.of, m.scenario_name),
    );
    let run = match dir.parent().and_then(Path::parent) {
        Some(p) if p.as_os_str().is_empty() => ".".to_owned(),
        Some(p) => p.display().to_string(),
        None => "OUT/NAME".to_owned(),
    };
    Err(UsageError(format!(
        "{} is {what} ({MANIFEST}): a slice of its rows, not a whole run; `suspviz merge {run}` once every shard is there, then report or verify {run}",
        dir.display()
    )))
}

fn timeseries_name(t: TimeSeries) -> &'static str {
    match t {
        TimeSeries::Selected => "selected",
        TimeSeries::All => "all",
        TimeSeries::None => "none",
    }
}

fn timeseries_of(s: &str) -> Option<TimeSeries> {
    [TimeSeries::Selected, TimeSeries::All, TimeSeries::None]
        .into_iter()
        .find(|&t| timeseries_name(t) == s)
}

/// The Parquet metadata of a shard's tables: the outputs' own (`kv`), and which shard.
fn shard_metadata(
    mut kv: Vec<(&'static str, String)>,
    shard: Shard,
) -> Vec<(&'static str, String)> {
    kv.push(("suspviz.shard", format!("{}/{}", shard.index, shard.count)));
    kv
}

/// Writes a shard's `shard.json` and `scenario.toml` into `dir`: shard `shard` of the
/// scenario `name` (its `text`), holding the work items (or points) `items` and `runs` runs.
fn write_manifest(
    dir: &Path,
    name: &str,
    text: &str,
    shard: Shard,
    items: std::ops::Range<usize>,
    runs: usize,
    opts: &Options,
) -> anyhow::Result<()> {
    let manifest = Manifest {
        shard: shard.index,
        of: shard.count,
        suspviz_version: VERSION.to_string(),
        scenario_name: name.to_owned(),
        timeseries: timeseries_name(opts.timeseries).to_string(),
        decimate: opts.decimate,
        items: [items.start, items.end],
        runs,
    };
    std::fs::write(
        dir.join(MANIFEST),
        serde_json::to_string_pretty(&manifest)? + "\n",
    )?;
    std::fs::write(dir.join("scenario.toml"), text)?;
    Ok(())
}

/// Every shard of a recording folder, checked and put together.
pub struct Gathered {
    pub layout: GatheredLayout,
    pub timeseries: TimeSeries,
    pub decimate: usize,
    pub count: usize,
}

/// What the shards hold, by the layout of their scenario.
pub enum GatheredLayout {
    /// A quarter car's map: every run's statistics.
    Quarter(Box<GatheredQuarter>),
    /// A two-axle map: every point's cells, as [`crate::method::vehicle::simulate`] gives them.
    TwoAxle(Box<vehicle::GatheredMap>),
}

/// A quarter car's map's shards put together.
pub struct GatheredQuarter {
    pub scenario: Scenario,
    pub work: MapWork,
    pub stats: SweepStats,
}

/// One shard's folder read back.
pub(super) struct Read {
    label: String,
    manifest: Manifest,
    text: String,
    /// The measured parts' files as the shard read them.
    parts: scenario::PartFiles,
    rows: Vec<RunRow>,
}

/// Reads and checks every shard under `dir/shards/`: all of 0..N there, of one split, from
/// one scenario text and this suspviz version, with the same options, covering every run of
/// the map once. Each refusal names the shard.
pub fn gather(dir: &Path) -> anyhow::Result<Gathered> {
    let shards = dir.join(SHARDS_DIR);
    let found = find_shards(dir, &shards)?;
    let count = complete_split(dir, &shards, &found)?;
    let read = (0..count)
        .map(|i| read_shard(&found[&(count, i)], i, count))
        .collect::<anyhow::Result<Vec<Read>>>()?;
    let agreed = Agreed::of(&read)?;
    let parsed = scenario::parse_any_with(&dir.join("scenario.toml"), &agreed.text, &agreed.parts)
        .map_err(|e| {
            let what = "the shards' scenario (their suspviz.scenario) no longer validates";
            crate::output::stored::stored_scenario_error(what, dir, e)
        })?;
    let layout = match parsed {
        AnyScenario::Quarter(scenario) => {
            let work = MapWork::of(&scenario)
                .ok_or_else(|| UsageError("the shards' scenario is not a map alone".into()))?;
            let stats = quarter::fill_stats(dir, &scenario, &work, &read, count)?;
            GatheredLayout::Quarter(Box::new(GatheredQuarter {
                scenario: *scenario,
                work,
                stats,
            }))
        }
        AnyScenario::TwoAxle(scenario) => GatheredLayout::TwoAxle(Box::new(vehicle::gather(
            dir, *scenario, &found, &read, count,
        )?)),
    };
    Ok(Gathered {
        layout,
        timeseries: agreed.timeseries,
        decimate: agreed.decimate,
        count,
    })
}

/// How a shard is named in messages: `shards/I-of-N`.
pub(super) fn label(index: usize, count: usize) -> String {
    format!("{SHARDS_DIR}/{}", Shard { index, count }.dir_name())
}

/// The shard folders under `shards`, by (count, index); anything else there is refused
/// (hidden entries and files are skipped: a shard still being written, or not a shard).
fn find_shards(dir: &Path, shards: &Path) -> Result<BTreeMap<(usize, usize), PathBuf>, UsageError> {
    let entries = std::fs::read_dir(shards).map_err(|e| {
        UsageError(format!("{}: cannot read its shards ({e}): is {} a folder written by `suspviz run --shard I/N`?", shards.display(), dir.display()))
    })?;
    let mut found: BTreeMap<(usize, usize), PathBuf> = BTreeMap::new();
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if name.starts_with('.') || !e.path().is_dir() {
            continue; // a shard still being written, or not a shard
        }
        match Shard::parse_dir_name(&name) {
            Some((i, n)) if i < n => {
                found.insert((n, i), e.path());
            }
            _ => {
                return Err(UsageError(format!(
                    "{}: not a shard folder (expected I-of-N, e.g. 0-of-4); remove it",
                    e.path().display()
                )));
            }
        }
    }
    Ok(found)
}

/// The shard count N, once the folders `found` are checked to be of one split with none of
/// 0..N missing.
fn complete_split(
    dir: &Path,
    shards: &Path,
    found: &BTreeMap<(usize, usize), PathBuf>,
) -> Result<usize, UsageError> {
    let counts: BTreeMap<usize, Vec<usize>> =
        found.keys().fold(BTreeMap::new(), |mut m, &(n, i)| {
            m.entry(n).or_insert_with(Vec::new).push(i);
            m
        });
    if counts.is_empty() {
        return Err(UsageError(format!(
            "{}: no shards (run `suspviz run FILE --shard I/N` first)",
            shards.display()
        )));
    }
    if counts.len() > 1 {
        let listed: Vec<String> = counts
            .iter()
            .map(|(n, is)| {
                format!(
                    "{} of {n} ({})",
                    is.len(),
                    is.iter()
                        .map(|&i| label(i, *n))
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            })
            .collect();
        return Err(UsageError(format!(
            "{}: shards of different splits: {}; remove the stale ones",
            shards.display(),
            listed.join(" and ")
        )));
    }
    let (&count, present) = counts.iter().next().expect("one split");
    let missing: Vec<usize> = (0..count).filter(|i| !present.contains(i)).collect();
    if !missing.is_empty() {
        let names: Vec<String> = missing
            .iter()
            .map(|&i| format!("{} (run it with --shard {i}/{count})", label(i, count)))
            .collect();
        return Err(UsageError(format!(
            "{}: {} of {count} shards missing: {}",
            dir.display(),
            missing.len(),
            names.join(", ")
        )));
    }
    Ok(count)
}

/// The manifest of the shard folder `path`, or why it has none that reads.
fn manifest(path: &Path) -> Result<Manifest, UsageError> {
    let text = std::fs::read_to_string(path.join(MANIFEST)).map_err(|e| {
        UsageError(format!(
            "{}: no readable {MANIFEST} ({e}): not a shard written by `suspviz run --shard`",
            path.display()
        ))
    })?;
    serde_json::from_str(&text)
        .map_err(|e| UsageError(format!("{}: {e}", path.join(MANIFEST).display())))
}

/// Reads shard `i` of `count` from its folder `path`: its manifest, checked to be of this
/// version and this shard, and its runs with the scenario text they were run from.
fn read_shard(path: &Path, i: usize, count: usize) -> anyhow::Result<Read> {
    let lbl = label(i, count);
    let manifest = manifest(path)?;
    if manifest.suspviz_version != VERSION {
        return Err(UsageError(format!(
            "{lbl} was written by suspviz {}, and this is suspviz {VERSION}: every shard and the merge must be one version (numerics may differ in the last bits); rerun it with this version",
            manifest.suspviz_version
        ))
        .into());
    }
    if (manifest.shard, manifest.of) != (i, count) {
        return Err(UsageError(format!(
            "{lbl}: its {MANIFEST} says shard {}/{}: the folder was renamed; rerun it",
            manifest.shard, manifest.of
        ))
        .into());
    }
    let t = table::read(&path.join(RUNS), RUN_COLUMNS)?;
    let text = t.metadata.get("suspviz.scenario").cloned().ok_or_else(|| {
        UsageError(format!(
            "{}: no suspviz.scenario metadata",
            path.join(RUNS).display()
        ))
    })?;
    let parts = crate::output::recorded_parts(&t.metadata)
        .map_err(|e| UsageError(format!("{}: {e}", path.join(RUNS).display())))?;
    Ok(Read {
        label: lbl,
        manifest,
        text,
        parts,
        rows: t.rows,
    })
}

/// What every shard must share: the scenario text and the options of the run.
struct Agreed {
    text: String,
    parts: scenario::PartFiles,
    timeseries: TimeSeries,
    decimate: usize,
}

impl Agreed {
    /// The scenario most shards share (shard 0's on a tie): a shard from another one, or run
    /// with other options, is refused.
    fn of(read: &[Read]) -> Result<Self, UsageError> {
        let mut votes: Vec<(&str, usize)> = Vec::new();
        for r in read {
            match votes.iter_mut().find(|v| v.0 == r.text) {
                Some(v) => v.1 += 1,
                None => votes.push((&r.text, 1)),
            }
        }
        let text = votes
            .iter()
            .max_by_key(|v| {
                (
                    v.1,
                    std::cmp::Reverse(votes.iter().position(|w| w.0 == v.0)),
                )
            })
            .expect("a shard")
            .0
            .to_owned();
        let reference = read
            .iter()
            .find(|r| r.text == text)
            .expect("a shard has it");
        if let Some(foreign) = read.iter().find(|r| r.text != text) {
            return Err(UsageError(format!(
                "{} comes from another scenario: its scenario text ({:?}) differs from {}'s ({:?}) {}; rerun it from the same file",
                foreign.label,
                foreign.manifest.scenario_name,
                reference.label,
                reference.manifest.scenario_name,
                first_difference(&foreign.text, &reference.text)
            )));
        }
        if let Some(other) = read.iter().find(|r| r.parts != reference.parts) {
            return Err(UsageError(format!(
                "{} read other measured parts' files than {} (the same scenario text, a changed curve); rerun it from the same files",
                other.label, reference.label
            )));
        }
        let options = |r: &Read| (r.manifest.timeseries.clone(), r.manifest.decimate);
        if let Some(other) = read.iter().find(|r| options(r) != options(reference)) {
            return Err(UsageError(format!(
                "{} was run with --timeseries {} --decimate {}, {} with --timeseries {} --decimate {}: run every shard with the same options",
                other.label,
                other.manifest.timeseries,
                other.manifest.decimate,
                reference.label,
                reference.manifest.timeseries,
                reference.manifest.decimate
            )));
        }
        let timeseries = timeseries_of(&reference.manifest.timeseries).ok_or_else(|| {
            UsageError(format!(
                "{}: unknown timeseries {:?}",
                reference.label, reference.manifest.timeseries
            ))
        })?;
        Ok(Self {
            text,
            parts: reference.parts.clone(),
            timeseries,
            decimate: reference.manifest.decimate.max(1),
        })
    }
}

/// Where two scenario texts first differ, as a merge names it: `at line 12 (\"ratio = 2.0\"
/// against \"ratio = 1.5\")`, or which one goes on.
pub(crate) fn first_difference(a: &str, b: &str) -> String {
    let (mut la, mut lb) = (a.lines(), b.lines());
    for n in 1.. {
        match (la.next(), lb.next()) {
            (Some(x), Some(y)) if x == y => continue,
            (Some(x), Some(y)) => {
                return format!("at line {n} ({:?} against {:?})", x.trim(), y.trim());
            }
            (Some(x), None) => {
                return format!("at line {n} ({:?}, where the other ends)", x.trim());
            }
            (None, Some(y)) => {
                return format!("at line {n} (its text ends, the other has {:?})", y.trim());
            }
            (None, None) => break,
        }
    }
    "in its line endings or whitespace".to_owned()
}

#[cfg(test)]
mod difference_tests {
    use super::first_difference;

    #[test]
    fn the_first_differing_line_is_named() {
        assert_eq!(
            first_difference("a\nratio = 2.0\nc", "a\nratio = 1.5\nc"),
            "at line 2 (\"ratio = 2.0\" against \"ratio = 1.5\")"
        );
        assert_eq!(
            first_difference("a\nb", "a"),
            "at line 2 (\"b\", where the other ends)"
        );
        assert_eq!(
            first_difference("a\n", "a"),
            "in its line endings or whitespace"
        );
    }
}
