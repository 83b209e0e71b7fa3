//! A shard's folder, `OUT/NAME/shards/I-of-N/` (the split is [`crate::method::shard`]'s):
//! - `runs.parquet`: every run's statistics in SI units at full precision
//!   ([`crate::output::table::RunRow`]), which the merge rebuilds the cells from, so the merged
//!   analysis is the unsharded one bit for bit;
//! - `indexes.parquet`: its cells as rows of the final table, readable before any merge
//!   (`OUT/NAME/shards/*/indexes.parquet`); the columns that need the whole map are not known
//!   yet: `point_feasible` and `chosen` false, `objective` null, `seed_share` null;
//! - `shard.json`: which shard of how many, the suspviz version and the run's options.
//!
//! [`write`] makes one; [`gather`] reads and checks them all for `suspviz merge`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::table::{self, INDEX_COLUMNS, RUN_COLUMNS, RunRow, Writer};
use super::{VERSION, file_metadata};
use crate::error::UsageError;
use crate::method::engine::MapWork;
use crate::method::outcome::{self, Cell, Point};
use crate::method::plan::{RunIndex, Stage, SweepStats, TimeSeries};
use crate::method::shard::{SHARDS_DIR, Shard};
use crate::scenario::{self, Scenario};
use crate::sim::RunStats;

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

/// The Parquet metadata of a shard's tables: the outputs' own, and which shard.
fn shard_metadata(scenario: &Scenario, shard: Shard) -> Vec<(&'static str, String)> {
    let mut kv = file_metadata(scenario);
    kv.push(("suspviz.shard", format!("{}/{}", shard.index, shard.count)));
    kv
}

/// Writes a shard's folder contents into `dir` (a temporary folder the caller moves into
/// place): `stats` are the statistics of the shard's items, in item order.
pub fn write(
    dir: &Path,
    scenario: &Scenario,
    work: &MapWork,
    shard: Shard,
    stats: &[Vec<RunStats>],
    opts: &crate::method::plan::Options,
) -> anyhow::Result<()> {
    let range = shard.items(work.items.len());
    let kv = shard_metadata(scenario, shard);
    let mut runs = Writer::create(&dir.join(RUNS), RUN_COLUMNS, &kv, 3)?;
    let mut indexes = Writer::create(&dir.join("indexes.parquet"), INDEX_COLUMNS, &kv, 3)?;
    let grid = work.grid.map.as_ref().expect("a map's grid");
    let mut n_runs = 0;
    for (it, st) in work.items[range.clone()].iter().zip(stats) {
        let (speed_kmh, seed) = (scenario.speeds_kmh[it.speed], scenario.seeds[it.seed]);
        for (&r, s) in it.runs.iter().zip(st) {
            let run = RunIndex::at(r);
            runs.push(RunRow::of(run.point, run.load, speed_kmh, seed, s));
            n_runs += 1;
        }
        // Batches hold whole points: a point's empty and full run side by side.
        for (pair, s) in it.runs.chunks(2).zip(st.chunks(2)) {
            let p = RunIndex::at(pair[0]).point;
            debug_assert_eq!(pair, RunIndex::of_point(p).map(RunIndex::position));
            let (coefficient, suspension) = work.grid.points[p];
            let mut point = Point::new(Stage::Map, p, coefficient, suspension, vec![]);
            point.y_coefficient = Some(grid.y_coefficients[grid.xy(p).1]);
            point.objective = f64::NAN;
            point.share = f64::NAN;
            let mut cell = Cell::new(speed_kmh, seed, s[0], s[1]);
            cell.margins = outcome::cell_margins(scenario, &cell);
            cell.feasible = !cell.margins.iter().any(|&v| v <= 0.0);
            indexes.push(super::parquet::row_of(
                Stage::Map,
                p == work.grid.start,
                false,
                &point,
                &cell,
            ));
        }
        if runs.pending() >= 1 << 16 {
            runs.flush()?;
            indexes.flush()?;
        }
    }
    runs.close()?;
    indexes.close()?;
    let manifest = Manifest {
        shard: shard.index,
        of: shard.count,
        suspviz_version: VERSION.to_string(),
        scenario_name: scenario.name.clone(),
        timeseries: timeseries_name(opts.timeseries).to_string(),
        decimate: opts.decimate,
        items: [range.start, range.end],
        runs: n_runs,
    };
    std::fs::write(
        dir.join(MANIFEST),
        serde_json::to_string_pretty(&manifest)? + "\n",
    )?;
    std::fs::write(dir.join("scenario.toml"), &scenario.source_text)?;
    Ok(())
}

/// Every shard of a recording folder, checked and put together.
pub struct Gathered {
    pub scenario: Scenario,
    pub work: MapWork,
    pub stats: SweepStats,
    pub timeseries: TimeSeries,
    pub decimate: usize,
    pub count: usize,
}

/// One shard's folder read back.
struct Read {
    label: String,
    manifest: Manifest,
    text: String,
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
    let scenario = scenario::parse(&dir.join("scenario.toml"), &agreed.text)
        .map_err(|e| UsageError(format!("the shards' scenario no longer validates: {e}")))?;
    let work = MapWork::of(&scenario)
        .ok_or_else(|| UsageError("the shards' scenario is not a map alone".into()))?;
    let stats = fill_stats(dir, &scenario, &work, &read, count)?;
    Ok(Gathered {
        scenario,
        work,
        stats,
        timeseries: agreed.timeseries,
        decimate: agreed.decimate,
        count,
    })
}

/// How a shard is named in messages: `shards/I-of-N`.
fn label(index: usize, count: usize) -> String {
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

/// Reads shard `i` of `count` from its folder `path`: its manifest, checked to be of this
/// version and this shard, and its runs with the scenario text they were run from.
fn read_shard(path: &Path, i: usize, count: usize) -> anyhow::Result<Read> {
    let lbl = label(i, count);
    let text = std::fs::read_to_string(path.join(MANIFEST)).map_err(|e| {
        UsageError(format!(
            "{}: no readable {MANIFEST} ({e}): not a shard written by `suspviz run --shard`",
            path.display()
        ))
    })?;
    let manifest: Manifest = serde_json::from_str(&text)
        .map_err(|e| UsageError(format!("{}: {e}", path.join(MANIFEST).display())))?;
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
    Ok(Read {
        label: lbl,
        manifest,
        text,
        rows: t.rows,
    })
}

/// What every shard must share: the scenario text and the options of the run.
struct Agreed {
    text: String,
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
                "{} comes from another scenario: its scenario text ({:?}) differs from {}'s ({:?}); rerun it from the same file",
                foreign.label,
                foreign.manifest.scenario_name,
                reference.label,
                reference.manifest.scenario_name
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
            timeseries,
            decimate: reference.manifest.decimate.max(1),
        })
    }
}

/// Every run's statistics from the shards' rows, each shard checked to hold its own items and
/// each run to be in exactly one shard.
fn fill_stats(
    dir: &Path,
    scenario: &Scenario,
    work: &MapWork,
    read: &[Read],
    count: usize,
) -> Result<SweepStats, UsageError> {
    let mut cover = Coverage::new(scenario, work.specs.len());
    for r in read {
        let expected = Shard {
            index: r.manifest.shard,
            count,
        }
        .items(work.items.len());
        if r.manifest.items != [expected.start, expected.end] {
            return Err(UsageError(format!(
                "{}: holds items {:?}, a shard {}/{count} of this map holds {expected:?}",
                r.label, r.manifest.items, r.manifest.shard
            )));
        }
        for row in &r.rows {
            cover.fill(scenario, &r.label, row)?;
        }
    }
    cover.finish(dir, scenario)
}

/// The statistics filled so far, and which runs (per speed and seed) they cover.
struct Coverage {
    stats: SweepStats,
    /// Per (speed, seed, run), speed-major.
    seen: Vec<bool>,
    n_runs: usize,
}

impl Coverage {
    fn new(scenario: &Scenario, n_runs: usize) -> Self {
        Self {
            stats: SweepStats::new(scenario, n_runs),
            seen: vec![false; n_runs * scenario.speeds_kmh.len() * scenario.seeds.len()],
            n_runs,
        }
    }

    /// One run's row of the shard `label`: of a speed, seed and point the map has, and not
    /// already in another shard.
    fn fill(&mut self, scenario: &Scenario, label: &str, row: &RunRow) -> Result<(), UsageError> {
        let speed = scenario
            .speeds_kmh
            .iter()
            .position(|&v| v.to_bits() == row.speed_kmh.to_bits());
        let seed = scenario.seeds.iter().position(|&v| v as i64 == row.seed);
        let run = RunIndex::new(row.point as usize, row.load).position();
        let (Some(speed), Some(seed)) = (speed, seed) else {
            return Err(UsageError(format!(
                "{label}: a run at {} km/h, seed {}, which the scenario does not have",
                row.speed_kmh, row.seed
            )));
        };
        if row.point < 0 || run >= self.n_runs {
            return Err(UsageError(format!(
                "{label}: map point {} does not exist",
                row.point
            )));
        }
        let slot = (speed * scenario.seeds.len() + seed) * self.n_runs + run;
        if std::mem::replace(&mut self.seen[slot], true) {
            return Err(UsageError(format!(
                "{label}: point {} {} at {} km/h seed {} is in two shards",
                row.point,
                row.load.as_str(),
                row.speed_kmh,
                row.seed
            )));
        }
        self.stats.set(speed, seed, RunIndex::at(run), row.stats());
        Ok(())
    }

    /// The statistics, once no run of the map is missing.
    fn finish(self, dir: &Path, scenario: &Scenario) -> Result<SweepStats, UsageError> {
        if let Some(slot) = self.seen.iter().position(|s| !s) {
            let (road, run) = (slot / self.n_runs, RunIndex::at(slot % self.n_runs));
            return Err(UsageError(format!(
                "{}: the shards lack point {} {} at {} km/h seed {}",
                dir.display(),
                run.point,
                run.load.as_str(),
                scenario.speeds_kmh[road / scenario.seeds.len()],
                scenario.seeds[road % scenario.seeds.len()]
            )));
        }
        Ok(self.stats)
    }
}
