//! Sharded sweeps: `suspviz run FILE --shard I/N` simulates a deterministic slice of a
//! map-only scenario's work items, and `suspviz merge OUT/NAME` puts the slices back
//! together into exactly the folder one machine writes.
//!
//! A slice is a contiguous range of the map's work items ([`crate::method::plan::items`]: one speed,
//! one seed, a batch of up to 16 runs holding whole points, both loads), so no run and no
//! cell is split. A shard's folder `OUT/NAME/shards/I-of-N/` holds
//! - `runs.parquet`: every run's statistics in SI units at full precision
//!   ([`crate::output::table::RunRow`]), which the merge rebuilds the cells from, so the merged
//!   analysis is the unsharded one bit for bit;
//! - `indexes.parquet`: its cells as rows of the final table, readable before any merge
//!   (`OUT/NAME/shards/*/indexes.parquet`); the columns that need the whole map are not known
//!   yet: `point_feasible` and `chosen` false, `objective` null, `seed_share` null;
//! - `shard.json`: which shard of how many, the suspviz version and the run's options.
//!
//! Only the map can be sharded: the stages of `[matching]` are sequential (each sweeps
//! around the previous one's choice) and `[design]` is one point.

use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Path, PathBuf};

use crate::error::UsageError;
use crate::method::engine::MapWork;
use crate::method::outcome::{self, Cell, Point};
use crate::method::plan::{RunIndex, Stage, SweepStats, TimeSeries};
use crate::output::table::{self, INDEX_COLUMNS, RUN_COLUMNS, RunRow, Writer};
use crate::output::{VERSION, file_metadata};
use crate::scenario::{self, Scenario};
use crate::sim::RunStats;

/// The folder of the shards inside a recording folder.
pub const SHARDS_DIR: &str = "shards";
const MANIFEST: &str = "shard.json";
const RUNS: &str = "runs.parquet";

/// Shard `index` of `count`, from 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

/// How `run` is told which shard it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ShardArg {
    /// From the environment of a job array, if any (else the whole run).
    #[default]
    Auto,
    /// The whole run, whatever the environment says (`--shard off`).
    Off,
    /// `--shard I/N`.
    Of(Shard),
}

/// A shard that cannot be: `--shard` written wrong, or a shard that does not exist.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ShardError {
    #[error("{0:?} is not I/N (e.g. 0/4: the first of 4 shards) or off")]
    NotAShard(String),
    #[error("{0:?} is not I/N with whole numbers (e.g. 0/4: the first of 4 shards)")]
    NotWholeNumbers(String),
    #[error("the shard count must be at least 1")]
    NoShards,
    #[error("shard {index} of {count} does not exist: shards are numbered 0 to {}", count - 1)]
    NoSuchShard { index: usize, count: usize },
}

impl ShardArg {
    /// `I/N` or `off`.
    pub fn parse(s: &str) -> Result<Self, ShardError> {
        if s == "off" {
            return Ok(ShardArg::Off);
        }
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| ShardError::NotAShard(s.to_owned()))?;
        let (i, n) = (i.trim().parse::<usize>(), n.trim().parse::<usize>());
        match (i, n) {
            (Ok(index), Ok(count)) => Shard::new(index, count).map(ShardArg::Of),
            _ => Err(ShardError::NotWholeNumbers(s.to_owned())),
        }
    }
}

impl Shard {
    pub fn new(index: usize, count: usize) -> Result<Self, ShardError> {
        if count == 0 {
            return Err(ShardError::NoShards);
        }
        if index >= count {
            return Err(ShardError::NoSuchShard { index, count });
        }
        Ok(Self { index, count })
    }

    /// The shard's folder name, `I-of-N`.
    pub fn dir_name(&self) -> String {
        format!("{}-of-{}", self.index, self.count)
    }

    fn parse_dir_name(name: &str) -> Option<(usize, usize)> {
        let (i, n) = name.split_once("-of-")?;
        let all_digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
        (all_digits(i) && all_digits(n))
            .then(|| Some((i.parse().ok()?, n.parse().ok()?)))
            .flatten()
    }

    /// The work items of this shard among `n_items`: a contiguous slice, the slices of all
    /// shards in order covering every item once.
    pub fn items(&self, n_items: usize) -> Range<usize> {
        self.index * n_items / self.count..(self.index + 1) * n_items / self.count
    }
}

/// The shard a job array's task is, from its environment (`get` reads a variable):
/// Slurm's `SLURM_ARRAY_TASK_ID` (offset by `SLURM_ARRAY_TASK_MIN`, divided by
/// `SLURM_ARRAY_TASK_STEP`) of `SLURM_ARRAY_TASK_COUNT`; Kubernetes' `JOB_COMPLETION_INDEX`
/// of `--shard-count`; AWS Batch's `AWS_BATCH_JOB_ARRAY_INDEX` of `AWS_BATCH_JOB_ARRAY_SIZE`.
/// Returns the shard and the variable it came from; `None` outside a job array.
pub fn from_env(
    get: &dyn Fn(&str) -> Option<String>,
    shard_count: Option<usize>,
) -> Result<Option<(Shard, &'static str)>, String> {
    let num = |var: &str| -> Result<Option<usize>, String> {
        match get(var) {
            None => Ok(None),
            Some(v) => v
                .trim()
                .parse::<usize>()
                .map(Some)
                .map_err(|_| format!("{var}={v:?} is not a whole number ≥ 0")),
        }
    };
    if let Some(count) = shard_count {
        let Some(index) = num("JOB_COMPLETION_INDEX")? else {
            return Err(format!(
                "--shard-count {count} takes the shard number from JOB_COMPLETION_INDEX (a Kubernetes Indexed Job), which is not set: elsewhere give --shard I/{count}"
            ));
        };
        let shard = Shard::new(index, count).map_err(|e| format!("JOB_COMPLETION_INDEX={index} with --shard-count {count}: {e} (give the Job's completions as --shard-count)"))?;
        return Ok(Some((shard, "JOB_COMPLETION_INDEX")));
    }
    if let Some(id) = num("SLURM_ARRAY_TASK_ID")? {
        let count = num("SLURM_ARRAY_TASK_COUNT")?.ok_or("SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not (is this a Slurm job array?)")?;
        let min = num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
        let step = num("SLURM_ARRAY_TASK_STEP")?.unwrap_or(1).max(1);
        let context = || {
            format!(
                "SLURM_ARRAY_TASK_ID={id} with SLURM_ARRAY_TASK_MIN={min}, SLURM_ARRAY_TASK_STEP={step} and SLURM_ARRAY_TASK_COUNT={count}"
            )
        };
        if id < min || (id - min) % step != 0 {
            return Err(format!(
                "{}: the task is not one of the array's (submit the array as --array=0-{})",
                context(),
                count.saturating_sub(1)
            ));
        }
        let shard = Shard::new((id - min) / step, count).map_err(|e| {
            format!(
                "{}: {e} (submit the array without gaps, as --array=0-{})",
                context(),
                count.saturating_sub(1)
            )
        })?;
        return Ok(Some((shard, "SLURM_ARRAY_TASK_ID")));
    }
    if let Some(index) = num("AWS_BATCH_JOB_ARRAY_INDEX")? {
        let count = num("AWS_BATCH_JOB_ARRAY_SIZE")?
            .ok_or("AWS_BATCH_JOB_ARRAY_INDEX is set but AWS_BATCH_JOB_ARRAY_SIZE is not")?;
        let shard = Shard::new(index, count).map_err(|e| {
            format!("AWS_BATCH_JOB_ARRAY_INDEX={index} with AWS_BATCH_JOB_ARRAY_SIZE={count}: {e}")
        })?;
        return Ok(Some((shard, "AWS_BATCH_JOB_ARRAY_INDEX")));
    }
    if let Some(index) = get("JOB_COMPLETION_INDEX") {
        return Err(format!(
            "JOB_COMPLETION_INDEX={index} is set (a Kubernetes Indexed Job) but not --shard-count: give the Job's completions, e.g. --shard-count 4 (or --shard off to run the whole scenario)"
        ));
    }
    Ok(None)
}

/// The shard this `run` is, if any: the flag, else the environment. A scenario other than a
/// map alone is refused with a shard, with the reason.
pub fn resolve(
    arg: ShardArg,
    shard_count: Option<usize>,
    scenario: &Scenario,
    file: &Path,
) -> Result<Option<Shard>, UsageError> {
    let (shard, from) = match arg {
        ShardArg::Off if shard_count.is_some() => {
            return Err(UsageError(
                "--shard off and --shard-count contradict each other: give one".into(),
            ));
        }
        ShardArg::Off => return Ok(None),
        ShardArg::Of(_) if shard_count.is_some() => {
            return Err(UsageError(
                "give --shard I/N or --shard-count N (with JOB_COMPLETION_INDEX), not both".into(),
            ));
        }
        ShardArg::Of(s) => (s, "--shard".to_string()),
        ShardArg::Auto => {
            match from_env(&|v| std::env::var(v).ok(), shard_count).map_err(UsageError)? {
                Some((s, var)) => (s, format!("{var} (the job array's environment)")),
                None => return Ok(None),
            }
        }
    };
    if MapWork::of(scenario).is_none() {
        let what = match scenario.plan {
            scenario::Plan::Matching { .. } => {
                "its [matching] stages are sequential (each sweeps around the previous stage's choice), so they cannot be split over a job array"
            }
            scenario::Plan::Design(_) => "its [design] is one point, with nothing to split",
            scenario::Plan::MapOnly { .. } => "it has no map",
        };
        let also = if scenario.map.is_some() {
            "; put the [map] in a scenario of its own (without [matching] or [design], the parameter it does not map set to the stages' choice, e.g. ratio = 1.5) to shard it"
        } else {
            ""
        };
        return Err(UsageError(format!(
            "{}: cannot run shard {}/{} (from {from}): only a map alone ([map] without [matching] or [design]) can be sharded, and {what}{also}; run it whole, in one job{}",
            file.display(),
            shard.index,
            shard.count,
            if from.starts_with("--shard") {
                ""
            } else {
                " (or pass --shard off inside the array)"
            }
        )));
    }
    Ok(Some(shard))
}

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
            indexes.push(crate::output::parquet::row_of(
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

/// A shard's folder under a recording folder.
pub fn dir_of(recording: &Path, shard: Shard) -> PathBuf {
    recording.join(SHARDS_DIR).join(shard.dir_name())
}

/// The work items of a shard, checked against the map's size.
pub fn items_of(work: &MapWork, shard: Shard, file: &Path) -> Result<Range<usize>, UsageError> {
    let n = work.items.len();
    if shard.count > n {
        return Err(UsageError(format!(
            "{}: {} shards for a map of {n} work items (one speed, one seed, up to 16 runs each): give at most {n}",
            file.display(),
            shard.count
        )));
    }
    Ok(shard.items(n))
}

// A batch holds whole points (both loads of a point side by side), so a slice of items never
// splits a cell.
const _: () = assert!(
    crate::sim::LANES.is_multiple_of(2),
    "a batch holds whole points"
);
