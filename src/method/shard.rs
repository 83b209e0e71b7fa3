//! Sharded sweeps: `suspviz run FILE --shard I/N` simulates a deterministic slice of a
//! map-only scenario's work items, and `suspviz merge OUT/NAME` puts the slices back
//! together into exactly the folder one machine writes.
//!
//! A slice is a contiguous range of the map's work items ([`crate::method::plan::items`]: one speed,
//! one seed, a batch of up to 16 runs holding whole points, both loads), so no run and no
//! cell is split. This module says which shard a run is (the flag or a job array's
//! environment) and which items it takes; [`crate::output::shard`] writes a shard's folder and
//! gathers them back.
//!
//! A two-axle map is split over its points instead: each shard simulates a contiguous slice
//! of them at every speed, seed and load.
//!
//! Only the map can be sharded: the stages of `[matching]` are sequential (each sweeps
//! around the previous one's choice) and `[design]` is one point.

use std::ops::Range;
use std::path::{Path, PathBuf};

use crate::error::UsageError;
use crate::method::engine::MapWork;
use crate::scenario::two_axle::{VehiclePlan, VehicleScenario};
use crate::scenario::{self, Scenario};

/// The folder of the shards inside a recording folder.
pub const SHARDS_DIR: &str = "shards";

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
    /// A job array's environment that names no shard: the variable, its value and why.
    #[error("{0}")]
    Environment(String),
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

    pub(crate) fn parse_dir_name(name: &str) -> Option<(usize, usize)> {
        let (i, n) = name.split_once("-of-")?;
        let all_digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
        (all_digits(i) && all_digits(n))
            .then(|| Some((i.parse().ok()?, n.parse().ok()?)))
            .flatten()
            // Only the name `run` gives it: `00-of-3` beside `0-of-3` is a copy, not a shard.
            .filter(|&(i, n): &(usize, usize)| name == format!("{i}-of-{n}"))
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
) -> Result<Option<(Shard, &'static str)>, ShardError> {
    let env = ShardError::Environment;
    let num = |var: &str| -> Result<Option<usize>, ShardError> {
        match get(var) {
            None => Ok(None),
            Some(v) => v
                .trim()
                .parse::<usize>()
                .map(Some)
                .map_err(|_| env(format!("{var}={v:?} is not a whole number ≥ 0"))),
        }
    };
    if let Some(count) = shard_count {
        let Some(index) = num("JOB_COMPLETION_INDEX")? else {
            return Err(env(format!(
                "--shard-count {count} takes the shard number from JOB_COMPLETION_INDEX (a Kubernetes Indexed Job), which is not set: elsewhere give --shard I/{count}"
            )));
        };
        let shard = Shard::new(index, count).map_err(|e| env(format!("JOB_COMPLETION_INDEX={index} with --shard-count {count}: {e} (give the Job's completions as --shard-count)")))?;
        return Ok(Some((shard, "JOB_COMPLETION_INDEX")));
    }
    if let Some(id) = num("SLURM_ARRAY_TASK_ID")? {
        let count = num("SLURM_ARRAY_TASK_COUNT")?.ok_or_else(|| env("SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not (is this a Slurm job array?)".into()))?;
        let min = num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
        let step = num("SLURM_ARRAY_TASK_STEP")?.unwrap_or(1).max(1);
        let context = || {
            format!(
                "SLURM_ARRAY_TASK_ID={id} with SLURM_ARRAY_TASK_MIN={min}, SLURM_ARRAY_TASK_STEP={step} and SLURM_ARRAY_TASK_COUNT={count}"
            )
        };
        if id < min || (id - min) % step != 0 {
            return Err(env(format!(
                "{}: the task is not one of the array's (submit the array as --array=0-{})",
                context(),
                count.saturating_sub(1)
            )));
        }
        let shard = Shard::new((id - min) / step, count).map_err(|e| {
            env(format!(
                "{}: {e} (submit the array without gaps, as --array=0-{})",
                context(),
                count.saturating_sub(1)
            ))
        })?;
        return Ok(Some((shard, "SLURM_ARRAY_TASK_ID")));
    }
    if let Some(index) = num("AWS_BATCH_JOB_ARRAY_INDEX")? {
        let count = num("AWS_BATCH_JOB_ARRAY_SIZE")?.ok_or_else(|| {
            env("AWS_BATCH_JOB_ARRAY_INDEX is set but AWS_BATCH_JOB_ARRAY_SIZE is not".into())
        })?;
        let shard = Shard::new(index, count).map_err(|e| {
            env(format!(
                "AWS_BATCH_JOB_ARRAY_INDEX={index} with AWS_BATCH_JOB_ARRAY_SIZE={count}: {e}"
            ))
        })?;
        return Ok(Some((shard, "AWS_BATCH_JOB_ARRAY_INDEX")));
    }
    if let Some(index) = get("JOB_COMPLETION_INDEX") {
        return Err(env(format!(
            "JOB_COMPLETION_INDEX={index} is set (a Kubernetes Indexed Job) but not --shard-count: give the Job's completions, e.g. --shard-count 4 (or --shard off to run the whole scenario)"
        )));
    }
    Ok(None)
}

/// The shard a `run` is asked to be, if any (the flag, else the environment), with where
/// that came from, before the scenario is asked whether it can be split.
fn requested(
    arg: ShardArg,
    shard_count: Option<usize>,
) -> Result<Option<(Shard, String)>, UsageError> {
    match arg {
        ShardArg::Off if shard_count.is_some() => Err(UsageError(
            "--shard off and --shard-count contradict each other: give one".into(),
        )),
        ShardArg::Off => Ok(None),
        ShardArg::Of(_) if shard_count.is_some() => Err(UsageError(
            "give --shard I/N or --shard-count N (with JOB_COMPLETION_INDEX), not both".into(),
        )),
        ShardArg::Of(s) => Ok(Some((s, "--shard".to_string()))),
        ShardArg::Auto => Ok(from_env(&|v| std::env::var(v).ok(), shard_count)
            .map_err(|e| UsageError(e.to_string()))?
            .map(|(s, var)| (s, format!("{var} (the job array's environment)")))),
    }
}

/// The refusal of a shard of a scenario that is not a map alone: `what` says why.
/// `fixed` says how the scenario of the map alone sets the parameters it does not map.
fn refuse(
    file: &Path,
    shard: Shard,
    from: &str,
    what: &str,
    has_map: bool,
    fixed: &str,
) -> UsageError {
    let also = if has_map {
        format!(
            "; put the [map] in a scenario of its own (without [matching] or [design], {fixed}) to shard it"
        )
    } else {
        String::new()
    };
    UsageError(format!(
        "{}: cannot run shard {}/{} (from {from}): only a map alone ([map] without [matching] or [design]) can be sharded, and {what}{also}; run it whole, in one job{}",
        file.display(),
        shard.index,
        shard.count,
        if from.starts_with("--shard") {
            ""
        } else {
            " (or pass --shard off inside the array)"
        }
    ))
}

const SEQUENTIAL: &str = "its [matching] stages are sequential (each sweeps around the previous stage's choice), so they cannot be split over a job array";
const ONE_POINT: &str = "its [design] is one point, with nothing to split";

/// The shard this `run` of a quarter car is, if any: the flag, else the environment. A
/// scenario other than a map alone is refused with a shard, with the reason.
pub fn resolve(
    arg: ShardArg,
    shard_count: Option<usize>,
    scenario: &Scenario,
    file: &Path,
) -> Result<Option<Shard>, UsageError> {
    let Some((shard, from)) = requested(arg, shard_count)? else {
        return Ok(None);
    };
    if MapWork::of(scenario).is_none() {
        let what = match scenario.plan {
            scenario::Plan::Matching { .. } => SEQUENTIAL,
            scenario::Plan::Design(_) => ONE_POINT,
            scenario::Plan::MapOnly { .. } => "it has no map",
        };
        return Err(refuse(
            file,
            shard,
            &from,
            what,
            scenario.map.is_some(),
            "the parameter it does not map set to the stages' choice, e.g. ratio = 1.5",
        ));
    }
    Ok(Some(shard))
}

/// [`resolve`] for a two-axle scenario: only its map alone (`[map]` without `[matching]`)
/// can be split, over its points.
pub fn resolve_vehicle(
    arg: ShardArg,
    shard_count: Option<usize>,
    scenario: &VehicleScenario,
    file: &Path,
) -> Result<Option<Shard>, UsageError> {
    let Some((shard, from)) = requested(arg, shard_count)? else {
        return Ok(None);
    };
    let what = match (&scenario.plan, &scenario.map) {
        (VehiclePlan::MapOnly, Some(_)) => return Ok(Some(shard)),
        (VehiclePlan::Matching(_), _) => SEQUENTIAL,
        _ => ONE_POINT,
    };
    Err(refuse(
        file,
        shard,
        &from,
        what,
        scenario.map.is_some(),
        "the parameters it does not map set to the stages' choice as its coefficients, e.g. front_ratio = 1.2",
    ))
}

/// A shard's folder under a recording folder.
pub fn dir_of(recording: &Path, shard: Shard) -> PathBuf {
    recording.join(SHARDS_DIR).join(shard.dir_name())
}

/// The work items of a shard, checked against the map's size.
pub fn items_of(work: &MapWork, shard: Shard, file: &Path) -> Result<Range<usize>, UsageError> {
    slice_of(
        work.items.len(),
        "work items (one speed, one seed, up to 16 runs each)",
        shard,
        file,
    )
}

/// The slice of `n` things (`what` names them) a shard takes, refused where there are more
/// shards than things.
pub fn slice_of(
    n: usize,
    what: &str,
    shard: Shard,
    file: &Path,
) -> Result<Range<usize>, UsageError> {
    if shard.count > n {
        return Err(UsageError(format!(
            "{}: {} shards for a map of {n} {what}: give at most {n}",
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
