//! `suspviz run`: a scenario simulated and written as one recording folder `OUT/NAME/`, or
//! (`--shard I/N`) one shard of a map as `OUT/NAME/shards/I-of-N/`.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;

use super::output_dir::{self, Guard};
use super::{road_copy, viewer};
use crate::error::UsageError;
use crate::method::engine;
use crate::method::outcome::{self, Outcome};
use crate::method::plan::{Options, TimeSeries};
use crate::method::shard::{self, Shard, ShardArg};
use crate::method::sink::Sink;
use crate::output::parquet::ParquetSink;
use crate::output::rerun::RerunSink;
use crate::scenario::{self, Scenario};

/// What `run` is asked to do (the command line's `run` arguments).
#[derive(Debug, Clone)]
pub struct RunArgs {
    /// Scenario file (TOML).
    pub file: PathBuf,
    /// Folder the recording folder `<name>/` is written into.
    pub out: PathBuf,
    /// Worker threads (default: all cores).
    pub jobs: Option<usize>,
    /// Which runs get time series.
    pub timeseries: TimeSeries,
    /// Keep every N-th time-series sample.
    pub decimate: u32,
    /// Also stream the recordings to a Rerun viewer.
    pub spawn: bool,
    /// No progress bar and no summary.
    pub quiet: bool,
    /// Replace an existing recording folder of the same name (with a shard: that shard's folder,
    /// and a shard is then also written beside a run of another scenario).
    pub force: bool,
    /// Which shard of a map to run (`--shard I/N`, `off`, or from a job array's environment).
    pub shard: ShardArg,
    /// The shard count when the shard number is `JOB_COMPLETION_INDEX` (Kubernetes).
    pub shard_count: Option<usize>,
}

impl RunArgs {
    fn options(&self, jobs: usize) -> Options {
        Options {
            timeseries: self.timeseries,
            decimate: self.decimate as usize,
            jobs,
        }
    }
}

/// The worker threads asked for, or all cores.
pub(super) fn jobs_of(jobs: Option<usize>) -> usize {
    jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1)
}

/// A decimation that keeps at least one sample of every traced run: beyond the shortest
/// run's steps the time series would be empty tables and plots, so it is refused (exit 2).
pub(super) fn check_decimate(
    args: &RunArgs,
    speeds: usize,
    sim_at: impl Fn(usize) -> crate::sim::SimConfig,
) -> anyhow::Result<()> {
    if args.timeseries == TimeSeries::None {
        return Ok(());
    }
    let Some(shortest) = (0..speeds).map(sim_at).min_by_key(|c| c.steps()) else {
        return Ok(());
    };
    if u64::from(args.decimate) > shortest.steps() {
        return Err(UsageError(format!(
            "--decimate {}: keeps no time-series sample of the shortest run ({} steps: {} s at dt = {} s); give at most {}, or --timeseries none",
            args.decimate,
            shortest.steps(),
            shortest.duration_s,
            shortest.dt_s,
            shortest.steps()
        ))
        .into());
    }
    Ok(())
}

/// `suspviz run`.
pub fn run(args: &RunArgs) -> anyhow::Result<()> {
    // First thing: from here on, SIGINT/SIGTERM leave nothing behind.
    let guard = Guard::install()?;
    let scenario = match scenario::load_any(&args.file).map_err(|e| UsageError(e.to_string()))? {
        scenario::AnyScenario::Quarter(s) => *s,
        scenario::AnyScenario::TwoAxle(s) => {
            check_decimate(args, s.speeds_kmh.len(), |i| s.sim_at(i))?;
            return super::vehicle::run(args, &s, jobs_of(args.jobs), &guard);
        }
    };
    check_decimate(args, scenario.speeds_kmh.len(), |i| scenario.sim_at(i))?;
    let jobs = jobs_of(args.jobs);
    if let Some(sh) = shard::resolve(args.shard, args.shard_count, &scenario, &args.file)? {
        return run_shard(args, &scenario, sh, jobs, &guard);
    }
    let dest = args.out.join(&scenario.name);
    let staging = start_fresh(
        &guard,
        &dest,
        args.force,
        ", or --out DIR to write elsewhere",
    )?;
    let result = run_into(&scenario, args, jobs, &staging.tmp);
    let (outcome, elapsed) = guard.finish(&staging, result)?;
    for stage in &outcome.stages {
        for (p, c) in stage.diverged() {
            eprintln!("warning: {}", outcome::describe_diverged(stage.stage, p, c));
        }
    }
    if !args.quiet {
        print_summary(&scenario, &outcome, &dest, elapsed);
    }
    Ok(())
}

/// The whole method into the temporary folder `tmp`: the Parquet tables, the Rerun
/// recordings, the scenario text and, on a profile road, the road file.
fn run_into(
    scenario: &Scenario,
    args: &RunArgs,
    jobs: usize,
    tmp: &Path,
) -> anyhow::Result<(Outcome, f64)> {
    let with_ts = args.timeseries != TimeSeries::None;
    let in_tmp = || {
        format!(
            "cannot write the results into {} (nothing was kept)",
            tmp.display()
        )
    };
    // First the road file, as it was read, so a file changed since fails before the work.
    road_copy::keep(scenario.road_summary.as_ref(), tmp)?;
    let mut parquet = ParquetSink::create(tmp, scenario, with_ts).with_context(in_tmp)?;
    let viewer = if args.spawn { viewer::start() } else { None };
    let mut rerun = RerunSink::create_streaming(tmp, scenario, with_ts, viewer.as_ref())
        .with_context(in_tmp)?;
    let opts = args.options(jobs);
    let bar = progress_bar(args.quiet, scenario.total_runs());
    let start = Instant::now();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs).build()?;
    let progress = |done: u64| {
        if let Some(b) = &bar {
            b.set_position(done);
        }
    };
    let outcome = pool
        .install(|| {
            // Rerun's first: its `finish` writes the last chunks and waits for its writers while
            // the time-series table's thread still encodes (the other way round, one waited
            // for the other with a core idle).
            let mut sinks: [&mut dyn Sink; 2] = [&mut rerun, &mut parquet];
            engine::run(scenario, &opts, &mut sinks, &progress)
        })
        .with_context(in_tmp)?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    std::fs::write(tmp.join("scenario.toml"), &scenario.source_text).with_context(in_tmp)?;
    Ok((outcome, start.elapsed().as_secs_f64()))
}

/// `run --shard`: simulates the shard's slice of the map and writes `OUT/NAME/shards/I-of-N/`
/// (through a temporary folder beside it).
fn run_shard(
    args: &RunArgs,
    scenario: &Scenario,
    sh: Shard,
    jobs: usize,
    guard: &Guard,
) -> anyhow::Result<()> {
    let work = engine::MapWork::of(scenario).expect("resolve admits a map alone");
    if args.spawn {
        eprintln!(
            "warning: --spawn: a shard records no time series and no sweeps (the merge does); open the merged folder with `suspviz replay`"
        );
    }
    let range = shard::items_of(&work, sh, &args.file)?;
    let recording = args.out.join(&scenario.name);
    beside_whole_run(&recording, &scenario.source_text, &args.file, args.force)?;
    let dest = shard::dir_of(&recording, sh);
    let staging = start_fresh(guard, &dest, args.force, "")?;
    let start = Instant::now();
    let result = shard_into(args, scenario, &work, sh, range.clone(), jobs, &staging.tmp);
    let n_runs = guard.finish(&staging, result)?;
    if !args.quiet {
        println!(
            "{}: shard {}/{}: {n_runs} of {} runs (work items {}..{}) simulated and written in {:.2} s",
            scenario.name,
            sh.index,
            sh.count,
            scenario.total_runs(),
            range.start,
            range.end,
            start.elapsed().as_secs_f64()
        );
        println!(
            "outputs in {}/; once every shard is done: suspviz merge {}",
            dest.display(),
            recording.display()
        );
    }
    Ok(())
}

/// A shard's work items simulated and written into the temporary folder `tmp`; returns the
/// number of runs.
fn shard_into(
    args: &RunArgs,
    scenario: &Scenario,
    work: &engine::MapWork,
    sh: Shard,
    range: std::ops::Range<usize>,
    jobs: usize,
    tmp: &Path,
) -> anyhow::Result<u64> {
    let n_runs: u64 = work.items[range.clone()]
        .iter()
        .map(|it| it.runs.len() as u64)
        .sum();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs).build()?;
    let bar = progress_bar(args.quiet, n_runs);
    let progress = |done: u64| {
        if let Some(b) = &bar {
            b.set_position(done);
        }
    };
    let stats = pool.install(|| engine::run_items(scenario, work, range.clone(), &progress));
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    crate::output::shard::quarter::write(tmp, scenario, work, sh, &stats, &args.options(jobs))
        .with_context(|| {
            format!(
                "cannot write the shard into {} (nothing was kept)",
                tmp.display()
            )
        })?;
    Ok(n_runs)
}

/// A progress bar on a terminal, unless `quiet`.
pub(super) fn progress_bar(quiet: bool, total: u64) -> Option<indicatif::ProgressBar> {
    (!quiet && std::io::stderr().is_terminal()).then(|| {
        let b = indicatif::ProgressBar::new(total);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} runs  {per_sec}  eta {eta}",
            )
            .expect("valid template"),
        );
        b
    })
}

fn print_summary(scenario: &Scenario, outcome: &Outcome, dest: &Path, elapsed: f64) {
    let steps = scenario.total_run_steps() as f64;
    print_outcome(
        &format!(
            "{}: {} runs, {:.3e} run-steps, simulated and written in {:.2} s",
            scenario.name,
            scenario.total_runs(),
            steps,
            elapsed
        ),
        outcome,
        dest,
    );
}

/// The summary after `run` and `merge`: each stage's choice and feasible ranges (a map's best
/// point and feasible share), and the design.
pub(super) fn print_outcome(headline: &str, outcome: &Outcome, dest: &Path) {
    println!("{headline}");
    println!("outputs in {}/", dest.display());
    for stage in &outcome.stages {
        let p = &stage.points[stage.chosen];
        if let Some(m) = &stage.map {
            // Two parameters: the best point and the region's share of the grid.
            let g = &m.grid;
            println!(
                "  {:<9} {} {} × {} {}: {:.1} % of the grid feasible; {} {} {:.3} {}, {} {:.3} {}",
                stage.stage.as_str(),
                g.nx(),
                g.x.as_str(),
                g.ny(),
                g.y.as_str(),
                100.0 * m.feasible_fraction,
                if stage.any_feasible {
                    "best"
                } else {
                    "least violating"
                },
                g.x.as_str(),
                g.x.value(&p.suspension),
                g.x.unit(),
                g.y.as_str(),
                g.y.value(&p.suspension),
                g.y.unit(),
            );
            continue;
        }
        let ranges: Vec<String> = stage
            .ranges
            .iter()
            .map(|r| format!("{:.2}–{:.2}", r.low, r.high))
            .collect();
        println!(
            "  {:<9} chosen {:>9.3} {:<6}  feasible: {}",
            stage.stage.as_str(),
            p.value,
            stage.stage.unit(),
            if ranges.is_empty() {
                format!(
                    "none (binding: {})",
                    stage.binding.map_or("-", |b| b.describe())
                )
            } else {
                ranges.join(", ")
            }
        );
    }
    let d = &outcome.design;
    println!(
        "  design    stiffness {:.1} N/mm, tension {:.2} N·s/mm, compression {:.2} N·s/mm, ratio {:.3}",
        d.stiffness_n_per_m / 1e3,
        d.tension_damping_ns_per_m / 1e3,
        d.compression_damping_ns_per_m / 1e3,
        d.ratio()
    );
}

/// A shard goes into `OUT/NAME/shards/`, and its merge replaces the tables of `OUT/NAME/`.
/// Where that folder holds a run of another scenario (its `scenario.toml` differs from
/// `text`, the file's), the shard is refused without `--force`: no merge then replaces a run
/// that nobody asked to replace. A run of the same scenario is what the merge writes again.
pub(super) fn beside_whole_run(
    recording: &Path,
    text: &str,
    file: &Path,
    force: bool,
) -> anyhow::Result<()> {
    let Ok(stored) = std::fs::read_to_string(recording.join("scenario.toml")) else {
        return Ok(());
    };
    if force || stored == text {
        return Ok(());
    }
    Err(UsageError(format!(
        "{} holds a run of another scenario: its scenario.toml differs from {} {}, and the merge of this map's shards would replace its tables; pass --force to add the shard all the same, or give the shards another --out",
        recording.display(),
        file.display(),
        crate::output::shard::first_difference(&stored, text)
    ))
    .into())
}

/// The staging folder of `dest`, after what killed runs left there is put right: an existing
/// `dest` is refused without `force` (`hint` says where else to write).
pub(super) fn start_fresh(
    guard: &Guard,
    dest: &Path,
    force: bool,
    hint: &str,
) -> anyhow::Result<output_dir::Staging> {
    output_dir::tidy(dest, None);
    if dest.exists() && !force {
        return Err(UsageError(format!(
            "{} already exists: pass --force to replace it{hint}",
            dest.display()
        ))
        .into());
    }
    guard.start(dest, None)
}
