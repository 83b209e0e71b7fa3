//! The commands behind the CLI. Errors are typed enough for `main` to pick the exit code:
//! [`UsageError`] (bad input, exit 2), anything else exit 1. SIGINT and SIGTERM during `run`
//! are handled by its signal thread, which removes the temporary folder and exits 130 / 143.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use anyhow::{Context, bail};

use crate::error::UsageError;
use crate::method::engine;
use crate::method::outcome::{self, Frequency, Outcome};
use crate::method::plan::{self, Options, TimeSeries};
use crate::method::shard;
pub use crate::method::shard::{Shard, ShardArg, ShardError, from_env as shard_from_env};
use crate::output::Sink;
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
    /// Replace an existing recording folder of the same name (with a shard: that shard's folder).
    pub force: bool,
    /// Which shard of a map to run (`--shard I/N`, `off`, or from a job array's environment).
    pub shard: ShardArg,
    /// The shard count when the shard number is `JOB_COMPLETION_INDEX` (Kubernetes).
    pub shard_count: Option<usize>,
}

/// What `merge` is asked to do.
#[derive(Debug, Clone)]
pub struct MergeArgs {
    /// The recording folder `OUT/NAME` whose `shards/` to merge.
    pub dir: PathBuf,
    /// Worker threads (default: all cores).
    pub jobs: Option<usize>,
    /// No summary.
    pub quiet: bool,
}

/// What `replay` is asked to do.
#[derive(Debug, Clone)]
pub struct ReplayArgs {
    /// A recording folder or one .rrd file.
    pub path: PathBuf,
    /// Re-simulate and confirm identical indexes.
    pub verify: bool,
}

/// What `check` is asked to do.
#[derive(Debug, Clone)]
pub struct CheckArgs {
    pub files: Vec<PathBuf>,
}

/// Run-steps per second per core assumed by `check` for its time estimate: the whole method
/// without outputs (`cargo bench --bench step`, 375 M on two threads), rounded down.
pub const ESTIMATED_RUN_STEPS_PER_S_PER_CORE: f64 = 1.8e8;

fn load(path: &Path) -> anyhow::Result<Scenario> {
    scenario::load(path).map_err(|e| UsageError(e.to_string()).into())
}

/// What the signal handler must undo.
#[derive(Debug, Clone, PartialEq)]
enum Phase {
    /// Nothing written yet: a signal just exits.
    Preparing,
    /// Results go into this temporary folder: a signal removes it, then exits.
    Writing(PathBuf),
    /// Results are in place: a signal is left to end the process normally.
    Done,
}

/// `suspviz run`.
pub fn run(args: &RunArgs) -> anyhow::Result<()> {
    // First thing: from here on, SIGINT/SIGTERM leave nothing behind.
    let phase = Arc::new(Mutex::new(Phase::Preparing));
    install_signal_handler(phase.clone())?;
    let scenario = load(&args.file)?;
    let jobs = jobs_of(args.jobs);
    if let Some(sh) = shard::resolve(args.shard, args.shard_count, &scenario, &args.file)? {
        return run_shard(args, &scenario, sh, jobs, &phase);
    }
    let dest = args.out.join(&scenario.name);
    if dest.exists() && !args.force {
        return Err(UsageError(format!(
            "{} already exists: pass --force to replace it, or --out DIR to write elsewhere",
            dest.display()
        ))
        .into());
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create the output folder {}", args.out.display()))?;
    clean_stale(&args.out, &scenario.name);
    let tmp = args
        .out
        .join(format!(".{}.tmp-{}", scenario.name, std::process::id()));
    start_writing(&phase, &tmp)?;
    let result = run_into(&scenario, args, jobs, &tmp);
    match finish_writing(&phase, &tmp, &dest, None, result) {
        Ok((outcome, elapsed)) => {
            for st in &outcome.stages {
                for (p, c) in st.diverged() {
                    eprintln!("warning: {}", outcome::describe_diverged(st.stage, p, c));
                }
            }
            if !args.quiet {
                print_summary(&scenario, &outcome, &dest, elapsed);
            }
            Ok(())
        }
        Err(e) => Err(e),
    }
}

fn jobs_of(jobs: Option<usize>) -> usize {
    jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1)
}

/// Creates the temporary folder `tmp` under the signal guard: from here a signal removes it.
fn start_writing(phase: &Mutex<Phase>, tmp: &Path) -> anyhow::Result<()> {
    let mut p = phase.lock().expect("signal guard");
    std::fs::create_dir(tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
    *p = Phase::Writing(tmp.to_owned());
    Ok(())
}

/// Moves `tmp` into place as `dest` (keeping `keep` of the old `dest`, if any), or removes it
/// when `result` failed; either way the signal guard is done.
fn finish_writing<T>(
    phase: &Mutex<Phase>,
    tmp: &Path,
    dest: &Path,
    keep: Option<&str>,
    result: anyhow::Result<T>,
) -> anyhow::Result<T> {
    let _p = phase.lock().map(|mut p| {
        *p = Phase::Done;
        p
    });
    let value = match result {
        Ok(v) => v,
        Err(e) => {
            let _ = std::fs::remove_dir_all(tmp);
            return Err(e);
        }
    };
    if let Err(e) = commit(tmp, dest, keep) {
        let _ = std::fs::remove_dir_all(tmp);
        return Err(e);
    }
    Ok(value)
}

/// `run --shard`: simulates the shard's slice of the map and writes `OUT/NAME/shards/I-of-N/`
/// (through a temporary folder beside it).
fn run_shard(
    args: &RunArgs,
    scenario: &Scenario,
    sh: Shard,
    jobs: usize,
    phase: &Mutex<Phase>,
) -> anyhow::Result<()> {
    let work = engine::MapWork::of(scenario).expect("resolve admits a map alone");
    if args.spawn {
        eprintln!(
            "warning: --spawn: a shard records no time series and no sweeps (the merge does); open the merged folder with `suspviz replay`"
        );
    }
    let range = shard::items_of(&work, sh, &args.file)?;
    let recording = args.out.join(&scenario.name);
    let dest = shard::dir_of(&recording, sh);
    if dest.exists() && !args.force {
        return Err(UsageError(format!(
            "{} already exists: pass --force to replace it",
            dest.display()
        ))
        .into());
    }
    let parent = dest.parent().expect("a shard folder has a parent");
    std::fs::create_dir_all(parent)
        .with_context(|| format!("cannot create the output folder {}", parent.display()))?;
    let name = sh.dir_name();
    clean_stale(parent, &name);
    let tmp = parent.join(format!(".{name}.tmp-{}", std::process::id()));
    start_writing(phase, &tmp)?;
    let n_runs: u64 = work.items[range.clone()]
        .iter()
        .map(|it| it.runs.len() as u64)
        .sum();
    let start = Instant::now();
    let result = (|| -> anyhow::Result<()> {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs).build()?;
        let bar = progress_bar(args.quiet, n_runs);
        let progress = |done: u64| {
            if let Some(b) = &bar {
                b.set_position(done);
            }
        };
        let stats = pool.install(|| engine::run_items(scenario, &work, range.clone(), &progress));
        if let Some(b) = bar {
            b.finish_and_clear();
        }
        let opts = Options {
            timeseries: args.timeseries,
            decimate: args.decimate as usize,
            jobs,
        };
        shard::write(&tmp, scenario, &work, sh, &stats, &opts).with_context(|| {
            format!(
                "cannot write the shard into {} (nothing was kept)",
                tmp.display()
            )
        })
    })();
    finish_writing(phase, &tmp, &dest, None, result)?;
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

/// `suspviz merge OUT/NAME`: checks the shards, analyses the map from every run's statistics
/// as `run` does, traces its reference and best points, and writes exactly the folder an
/// unsharded `run` writes (keeping `shards/` in it), through a temporary folder beside it.
pub fn merge(args: &MergeArgs) -> anyhow::Result<()> {
    let phase = Arc::new(Mutex::new(Phase::Preparing));
    install_signal_handler(phase.clone())?;
    let start = Instant::now();
    let dir = args.dir.components().as_path().to_owned();
    let g = shard::gather(&dir)?;
    let jobs = jobs_of(args.jobs);
    let name = dir
        .file_name()
        .with_context(|| format!("{}: not a recording folder", dir.display()))?
        .to_string_lossy()
        .into_owned();
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_owned(),
        _ => PathBuf::from("."),
    };
    clean_stale(&parent, &name);
    let tmp = parent.join(format!(".{name}.tmp-{}", std::process::id()));
    start_writing(&phase, &tmp)?;
    let sc = &g.scenario;
    let result = (|| -> anyhow::Result<Outcome> {
        let in_tmp = || {
            format!(
                "cannot write the merged results into {} (nothing was kept)",
                tmp.display()
            )
        };
        let with_ts = g.timeseries != TimeSeries::None;
        let mut parquet = ParquetSink::create(&tmp, sc, with_ts).with_context(in_tmp)?;
        let mut rerun =
            RerunSink::create_streaming(&tmp, sc, with_ts, None).with_context(in_tmp)?;
        let opts = Options {
            timeseries: g.timeseries,
            decimate: g.decimate,
            jobs,
        };
        let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs).build()?;
        let outcome = pool
            .install(|| {
                let mut sinks: [&mut dyn Sink; 2] = [&mut parquet, &mut rerun];
                engine::run_swept(sc, g.work, &g.stats, &opts, &mut sinks)
            })
            .with_context(in_tmp)?;
        std::fs::write(tmp.join("scenario.toml"), &sc.source_text).with_context(in_tmp)?;
        Ok(outcome)
    })();
    let outcome = finish_writing(&phase, &tmp, &dir, Some(shard::SHARDS_DIR), result)?;
    if !args.quiet {
        let headline = format!(
            "{}: merged {} shards ({} runs), analysed and written in {:.2} s",
            sc.name,
            g.count,
            sc.total_runs(),
            start.elapsed().as_secs_f64()
        );
        print_outcome(&headline, &outcome, &dir);
    }
    Ok(())
}

fn progress_bar(quiet: bool, total: u64) -> Option<indicatif::ProgressBar> {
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
    let mut parquet = ParquetSink::create(tmp, scenario, with_ts).with_context(in_tmp)?;
    let viewer = if args.spawn { start_viewer() } else { None };
    let mut rerun = RerunSink::create_streaming(tmp, scenario, with_ts, viewer.as_ref())
        .with_context(in_tmp)?;
    let opts = Options {
        timeseries: args.timeseries,
        decimate: args.decimate as usize,
        jobs,
    };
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
            let mut sinks: [&mut dyn Sink; 2] = [&mut parquet, &mut rerun];
            engine::run(scenario, &opts, &mut sinks, &progress)
        })
        .with_context(in_tmp)?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    std::fs::write(tmp.join("scenario.toml"), &scenario.source_text).with_context(in_tmp)?;
    Ok((outcome, start.elapsed().as_secs_f64()))
}

/// Moves the finished temporary folder into place; an existing recording (with `--force`,
/// or the one `merge` completes) is moved aside first and removed only once the new one is
/// in place, after its entry `keep` (the shards of a merge) is moved into the new one.
fn commit(tmp: &Path, dest: &Path, keep: Option<&str>) -> anyhow::Result<()> {
    let old = dest.with_file_name(format!(
        ".{}.old-{}",
        dest.file_name().unwrap_or_default().to_string_lossy(),
        std::process::id()
    ));
    let had_old = dest.exists();
    if had_old {
        std::fs::rename(dest, &old)
            .with_context(|| format!("cannot move the old {} aside", dest.display()))?;
    }
    if let Err(e) = std::fs::rename(tmp, dest) {
        if had_old {
            let _ = std::fs::rename(&old, dest);
        }
        return Err(e).with_context(|| format!("cannot move the results into {}", dest.display()));
    }
    if had_old {
        if let Some(k) = keep.filter(|k| old.join(k).exists()) {
            std::fs::rename(old.join(k), dest.join(k)).with_context(|| {
                format!(
                    "cannot move {} into {}",
                    old.join(k).display(),
                    dest.display()
                )
            })?;
        }
        let _ = std::fs::remove_dir_all(&old);
    }
    Ok(())
}

/// Tidies up after killed runs of this scenario (their process is gone): removes their
/// temporary folders, and puts back a previous recording that a run killed mid-commit had
/// moved aside (when the destination is missing), so no complete recording is ever lost.
fn clean_stale(out: &Path, name: &str) {
    let Ok(entries) = std::fs::read_dir(out) else {
        return;
    };
    let dead = |file: &str, prefix: &str| {
        file.strip_prefix(prefix)
            .and_then(|p| p.parse::<u32>().ok())
            .is_some_and(|pid| {
                pid != std::process::id() && !Path::new(&format!("/proc/{pid}")).exists()
            })
    };
    let dest = out.join(name);
    for e in entries.flatten() {
        let file = e.file_name().to_string_lossy().to_string();
        if dead(&file, &format!(".{name}.tmp-")) {
            let _ = std::fs::remove_dir_all(e.path());
        } else if dead(&file, &format!(".{name}.old-")) {
            if dest.exists() {
                let _ = std::fs::remove_dir_all(e.path());
            } else {
                let _ = std::fs::rename(e.path(), &dest);
            }
        }
    }
}

fn install_signal_handler(phase: Arc<Mutex<Phase>>) -> anyhow::Result<()> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM])?;
    std::thread::spawn(move || {
        for sig in signals.forever() {
            // Holding the lock: the main thread is not in the middle of moving results.
            let p = phase.lock().unwrap_or_else(|p| p.into_inner());
            match &*p {
                Phase::Done => continue, // results are in place: finish normally
                Phase::Writing(tmp) => {
                    let _ = std::fs::remove_dir_all(tmp);
                }
                Phase::Preparing => {}
            }
            eprintln!(
                "suspviz: interrupted: nothing was written (the previous recording, if any, is untouched)"
            );
            std::process::exit(128 + sig);
        }
    });
    Ok(())
}

fn print_summary(s: &Scenario, o: &Outcome, dest: &Path, elapsed: f64) {
    let steps = s.total_run_steps() as f64;
    print_outcome(
        &format!(
            "{}: {} runs, {:.3e} run-steps, simulated and written in {:.2} s",
            s.name,
            s.total_runs(),
            steps,
            elapsed
        ),
        o,
        dest,
    );
}

fn print_outcome(headline: &str, o: &Outcome, dest: &Path) {
    println!("{headline}");
    println!("outputs in {}/", dest.display());
    for st in &o.stages {
        let p = &st.points[st.chosen];
        if let Some(m) = &st.map {
            // Two parameters: the best point and the region's share of the grid.
            let g = &m.grid;
            println!(
                "  {:<9} {} {} × {} {}: {:.1} % of the grid feasible; {} {} {:.3} {}, {} {:.3} {}",
                st.stage.as_str(),
                g.nx(),
                g.x.as_str(),
                g.ny(),
                g.y.as_str(),
                100.0 * m.feasible_fraction,
                if st.any_feasible {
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
        let ranges: Vec<String> = st
            .ranges
            .iter()
            .map(|r| format!("{:.2}–{:.2}", r.low, r.high))
            .collect();
        println!(
            "  {:<9} chosen {:>9.3} {:<6}  feasible: {}",
            st.stage.as_str(),
            p.value,
            st.stage.unit(),
            if ranges.is_empty() {
                format!(
                    "none (binding: {})",
                    st.binding.map_or("-", |b| b.describe())
                )
            } else {
                ranges.join(", ")
            }
        );
    }
    let d = &o.design;
    println!(
        "  design    stiffness {:.1} N/mm, tension {:.2} N·s/mm, compression {:.2} N·s/mm, ratio {:.3}",
        d.stiffness_n_per_m / 1e3,
        d.tension_damping_ns_per_m / 1e3,
        d.compression_damping_ns_per_m / 1e3,
        d.ratio()
    );
}

fn rrd_files(path: &Path) -> anyhow::Result<Vec<PathBuf>> {
    if path.is_file() {
        return Ok(vec![path.to_owned()]);
    }
    let mut files: Vec<PathBuf> = std::fs::read_dir(path)
        .with_context(|| format!("cannot read {}", path.display()))?
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "rrd"))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(UsageError(format!(
            "{}: no .rrd files here (is it a folder written by `suspviz run`?)",
            path.display()
        ))
        .into());
    }
    Ok(files)
}

fn find_rerun() -> Option<PathBuf> {
    std::env::var_os("PATH")?
        .to_str()?
        .split(':')
        .map(|d| Path::new(d).join("rerun"))
        .find(|p| p.is_file())
}

/// Starts a Rerun viewer for `run --spawn` and returns its address; without a viewer on
/// PATH the run goes on writing files only, and says how to get one.
fn start_viewer() -> Option<crate::output::rerun::ViewerUri> {
    let Some(exe) = find_rerun() else {
        eprintln!(
            "warning: no `rerun` viewer on PATH, writing the files only: install it with `pip install rerun-sdk==0.36.3`"
        );
        return None;
    };
    let opts = rerun::SpawnOptions {
        executable_path: Some(exe.to_string_lossy().into_owned()),
        ..Default::default()
    };
    match rerun::spawn(&opts) {
        Ok(info) => format!("rerun+http://127.0.0.1:{}/proxy", info.port)
            .parse()
            .ok(),
        Err(e) => {
            eprintln!("warning: cannot start the rerun viewer ({e}), writing the files only");
            None
        }
    }
}

fn spawn_viewer(path: &Path) -> anyhow::Result<()> {
    let files = rrd_files(path)?;
    let Some(rerun) = find_rerun() else {
        bail!(
            "no `rerun` viewer on PATH: install it with `pip install rerun-sdk==0.36.3`, then run `rerun {}`",
            path.display()
        );
    };
    std::process::Command::new(rerun)
        .args(&files)
        .spawn()
        .context("cannot start the rerun viewer")?;
    Ok(())
}

/// `suspviz replay`.
pub fn replay(args: &ReplayArgs) -> anyhow::Result<()> {
    if !args.verify {
        return spawn_viewer(&args.path);
    }
    let dir = if args.path.is_file() {
        args.path.parent().unwrap_or(Path::new(".")).to_owned()
    } else {
        args.path.clone()
    };
    let stored = crate::report::load(&dir)?;
    // A profile road: the very file the run read, unchanged.
    let files = match stored.road.as_ref().and_then(|r| r.source.as_ref()) {
        None => scenario::RoadFiles::Relative,
        Some(src) => {
            let now = crate::road::file::sha256_file(&src.path).map_err(|e| {
                UsageError(format!(
                    "{}: the road file {} the run read ({}) cannot be read: {e}",
                    dir.display(),
                    src.file,
                    src.path.display()
                ))
            })?;
            if now != src.sha256 {
                return Err(UsageError(format!(
                    "{}: the road file {} ({}) has changed since the run: its SHA-256 was {}, it is now {}; re-run the scenario",
                    dir.display(),
                    src.file,
                    src.path.display(),
                    src.sha256,
                    now
                ))
                .into());
            }
            scenario::RoadFiles::At(src.path.clone())
        }
    };
    let scenario = scenario::parse_with(&dir.join("scenario.toml"), &stored.scenario_text, &files)
        .map_err(|e| UsageError(e.to_string()))?;
    let opts = Options {
        timeseries: TimeSeries::None,
        decimate: 1,
        jobs: 1,
    };
    let fresh = engine::run(&scenario, &opts, &mut [], &|_| {})?;
    let stored_cells = stored.indexes_by_cell();
    let mut mismatches = 0;
    let mut compared = 0;
    for st in &fresh.stages {
        for p in &st.points {
            for c in &p.cells {
                compared += 1;
                let mine = crate::method::indexes::engineering_units(&c.indexes);
                let theirs = stored_cells.get(&(
                    st.stage,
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
                        st.stage.as_str(),
                        p.index,
                        c.speed_kmh,
                        c.seed
                    );
                }
            }
        }
    }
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

/// `suspviz check`.
pub fn check(args: &CheckArgs) -> anyhow::Result<()> {
    let mut failed = Vec::new();
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get()) as f64;
    for f in &args.files {
        match scenario::load(f) {
            Ok(s) => {
                println!(
                    "{}: ok — scenario {:?}, road {}, {} at dt {} s",
                    f.display(),
                    s.name,
                    s.road.name(),
                    durations_text(&s),
                    s.sim.dt_s
                );
                if let Some(r) = &s.road_summary {
                    println!("  road {:.1} m, {}", r.length_m, r.describe());
                }
                for (stage, n) in s.stage_sizes() {
                    println!(
                        "  stage {stage:<9} {n:>4} points × {} speeds × {} seeds × 2 loads = {} runs",
                        s.speeds_kmh.len(),
                        s.seeds.len(),
                        n * s.speeds_kmh.len() * s.seeds.len() * 2
                    );
                }
                quick_estimate(&s);
                let steps = s.total_run_steps() as f64;
                println!(
                    "  total {} runs, {:.3e} run-steps, about {:.1} s on {} cores",
                    s.total_runs(),
                    steps,
                    steps / (ESTIMATED_RUN_STEPS_PER_S_PER_CORE * cores),
                    cores
                );
            }
            Err(e) if args.files.len() == 1 => return Err(UsageError(e.to_string()).into()),
            Err(e) => {
                eprintln!("error: {e}");
                failed.push(f.display().to_string());
            }
        }
    }
    if !failed.is_empty() {
        return Err(UsageError(format!(
            "{} of {} scenario files are invalid",
            failed.len(),
            args.files.len()
        ))
        .into());
    }
    Ok(())
}

/// "120 s", or on a profile "18 s at 20 km/h, 9 s at 40 km/h".
fn durations_text(s: &Scenario) -> String {
    let round = |d: f64| (d * 1e6).round() / 1e6;
    if s.durations_s.iter().all(|&d| d == s.sim.duration_s) {
        return format!("{} s", round(s.sim.duration_s));
    }
    s.speeds_kmh
        .iter()
        .zip(&s.durations_s)
        .map(|(v, d)| format!("{} s at {v} km/h", round(*d)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The frequency-domain picture of the initial design, no time simulation: partial and modal
/// frequencies, and on random roads the stationary RMS indexes from the Lyapunov equation.
fn quick_estimate(s: &Scenario) {
    use crate::vehicle::Load;
    let d = plan::initial_design(s);
    let freq = Frequency::of(s, &d);
    let (se, sf) = (freq.load(Load::Empty), freq.load(Load::Full));
    println!(
        "  {} design {:.1} N/mm, {:.2}/{:.2} N·s/mm: partial {:.2}/{:.2} Hz, ζ {:.3}/{:.3}; body {:.2}/{:.2} Hz; wheel hop {:.2}/{:.2} Hz (empty/full)",
        if matches!(s.plan, scenario::Plan::Design(_)) {
            "the"
        } else {
            "initial"
        },
        d.stiffness_n_per_m / 1e3,
        d.tension_damping_ns_per_m / 1e3,
        d.compression_damping_ns_per_m / 1e3,
        se.partial_frequency_hz,
        sf.partial_frequency_hz,
        se.partial_damping_ratio,
        sf.partial_damping_ratio,
        se.modes.body.frequency_hz,
        sf.modes.body.frequency_hz,
        se.modes.wheel_hop.frequency_hz,
        sf.modes.wheel_hop.frequency_hz
    );
    for (&v, ly) in s.speeds_kmh.iter().zip(&freq.lyapunov) {
        if let [Some(re), Some(rf)] = ly {
            println!(
                "    {v} km/h, stationary (Lyapunov) estimate: Index1 {:.3} m/s², Index2 {:.3} m/s², Index3 {:.3}, Index6 {:.2} mm, Index7 {:.2} mm",
                re.sprung_acceleration_m_s2,
                rf.sprung_acceleration_m_s2,
                re.tire_load_coefficient,
                re.workspace_m * 1e3,
                rf.workspace_m * 1e3
            );
        }
    }
}

/// `suspviz report DIR [-o FILE]`: to stdout, or written whole to FILE (through a temporary
/// file beside it, so a reader never sees half a report and a failed write leaves nothing).
pub fn report(
    dir: &Path,
    format: crate::report::Format,
    output: Option<&Path>,
) -> anyhow::Result<()> {
    let text = crate::report::report(dir, format)?;
    let Some(path) = output else {
        print!("{text}");
        return Ok(());
    };
    let name = path.file_name().with_context(|| {
        format!(
            "cannot write the report to {}: not a file name",
            path.display()
        )
    })?;
    let tmp = path.with_file_name(format!(
        ".{}.tmp-{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = std::fs::write(&tmp, text).and_then(|()| std::fs::rename(&tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.with_context(|| format!("cannot write the report to {}", path.display()))
}

/// `suspviz schema`.
pub fn schema() -> anyhow::Result<()> {
    let schema = schemars::schema_for!(crate::scenario::raw::RawScenario);
    println!("{}", serde_json::to_string_pretty(&schema)?);
    Ok(())
}

/// What `road` is asked to do.
#[derive(Debug, Clone)]
pub struct RoadArgs {
    /// A profile file (.csv, .parquet, .crg) or a scenario (.toml).
    pub file: PathBuf,
    /// .crg: the long section at this lateral offset, m.
    pub lateral_m: Option<f64>,
    /// The speed a generated road is sampled at (default the scenario's first); for a
    /// profile file, the speed of the RMS road velocity.
    pub speed_kmh: Option<f64>,
    pub json: bool,
    /// Write `road.parquet`, `road_psd.parquet` and `road.rrd` into this folder.
    pub out: Option<PathBuf>,
}

/// The road a scenario drives, or a profile file, described (see [`crate::road::roughness`]).
pub fn describe_road(args: &RoadArgs) -> anyhow::Result<crate::road::roughness::Described> {
    use crate::road::roughness::{Described, SpeedRms, Summary};
    let usage = |m: String| -> anyhow::Error { UsageError(m).into() };
    if let Some(v) = args.speed_kmh
        && !(v.is_finite() && v > 0.0)
    {
        return Err(usage(format!(
            "--speed-kmh {v} is not allowed: must be > 0"
        )));
    }
    if let Some(l) = args.lateral_m
        && !l.is_finite()
    {
        return Err(usage(format!("--lateral-m {l} is not a finite number")));
    }
    let is_scenario = args
        .file
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("toml"));
    if !is_scenario {
        let given = args.file.display().to_string();
        let p = crate::road::profile::read(
            &args.file,
            &given,
            &crate::road::file::Columns::default(),
            args.lateral_m.unwrap_or(0.0),
        )
        .map_err(|e| usage(e.to_string()))?;
        let (summary, psd, fit) = Summary::of(
            Some(p.source.clone()),
            &p.z_m,
            p.dx_m,
            p.mean_m,
            p.grade,
            0.0,
        );
        let mut d = Described::new(
            given,
            summary,
            p.z_m.clone(),
            p.z_m.clone(),
            p.dx_m,
            psd,
            fit,
        );
        if let Some(v) = args.speed_kmh {
            let road = crate::road::profile::ProfileRoad::new(Arc::new(p), 0.0);
            d.speeds.push(SpeedRms {
                speed_kmh: v,
                rms_road_velocity_m_s: profile_velocity_rms(&road, v / 3.6),
            });
        }
        return Ok(d);
    }
    if args.lateral_m.is_some() {
        return Err(usage(format!(
            "--lateral-m is for a .crg file; {} sets road.lateral_m itself",
            args.file.display()
        )));
    }
    let s = load(&args.file)?;
    match &s.road.kind {
        crate::road::RoadKind::Profile(road) => {
            let p = &road.profile;
            let summary = s
                .road_summary
                .clone()
                .expect("a profile road is described when loaded");
            let psd = crate::road::roughness::psd(&p.z_m, p.dx_m);
            let fit = psd
                .as_ref()
                .and_then(|q| crate::road::roughness::fit(q, p.dx_m));
            let title = format!("{} (scenario {})", p.source.file, s.name);
            let mut d = Described::new(
                title,
                summary,
                p.z_m.clone(),
                road.sampled(),
                p.dx_m,
                psd,
                fit,
            );
            let speeds: Vec<f64> = args
                .speed_kmh
                .map_or_else(|| s.speeds_kmh.clone(), |v| vec![v]);
            d.speeds = speeds
                .iter()
                .map(|&v| SpeedRms {
                    speed_kmh: v,
                    rms_road_velocity_m_s: profile_velocity_rms(road, v / 3.6),
                })
                .collect();
            for (v, laps) in s.speeds_kmh.iter().zip(s.road_laps()) {
                if laps > 1.0 + 1e-9 {
                    d.notes.push(format!(
                        "at {v} km/h the run covers the profile {laps:.2} times: it is repeated"
                    ));
                }
            }
            Ok(d)
        }
        kind => {
            let v_kmh = args.speed_kmh.unwrap_or(s.speeds_kmh[0]);
            let seed = s.seeds[0];
            let speed_index = s.speeds_kmh.iter().position(|&x| x == v_kmh);
            let duration = speed_index.map_or(s.sim.duration_s, |i| s.durations_s[i]);
            // The road as generated (what is classified), and as the tire sees it (with a
            // contact length, its envelope).
            let raw: crate::road::Road = kind.clone().into();
            let (z, _) = generated_road(&raw, v_kmh / 3.6, s.sim.dt_s, seed, duration);
            let (mut under, _) = generated_road(&s.road, v_kmh / 3.6, s.sim.dt_s, seed, duration);
            let dx = v_kmh / 3.6 * s.sim.dt_s;
            let mut z = z;
            let (mean, grade) = crate::road::profile::detrend(&mut z, dx);
            for (i, u) in under.iter_mut().enumerate() {
                *u -= mean + grade * (i as f64 * dx - 0.5 * (z.len() - 1) as f64 * dx);
            }
            let (summary, psd, fit) =
                Summary::of(None, &z, dx, mean, grade, s.road.contact_length_m);
            let title = format!(
                "generated {} road of scenario {} at {v_kmh} km/h, seed {seed}, {duration} s",
                kind.name(),
                s.name
            );
            let mut d = Described::new(title, summary, z, under, dx, psd, fit);
            let speeds: Vec<f64> = args
                .speed_kmh
                .map_or_else(|| s.speeds_kmh.clone(), |v| vec![v]);
            d.speeds = speeds
                .iter()
                .map(|&v| {
                    let i = s.speeds_kmh.iter().position(|&x| x == v);
                    let (_, zd) = generated_road(
                        &s.road,
                        v / 3.6,
                        s.sim.dt_s,
                        seed,
                        i.map_or(s.sim.duration_s, |i| s.durations_s[i]),
                    );
                    SpeedRms {
                        speed_kmh: v,
                        rms_road_velocity_m_s: (zd.iter().map(|x| x * x).sum::<f64>()
                            / zd.len() as f64)
                            .sqrt(),
                    }
                })
                .collect();
            if s.road.contact_length_m == 0.0
                && matches!(
                    kind,
                    crate::road::RoadKind::Random { .. }
                        | crate::road::RoadKind::Hybrid { .. }
                        | crate::road::RoadKind::RandomPulse { .. }
                )
            {
                d.notes.push(format!(
                    "the generated road's velocity is white noise held over a step: its RMS grows as dt = {} s shrinks",
                    s.sim.dt_s
                ));
            }
            Ok(d)
        }
    }
}

/// A generated road's displacement at every step end (from 0 at the start) and its velocity
/// at every step start, as the simulation sees them.
fn generated_road(
    road: &crate::road::Road,
    v: f64,
    dt: f64,
    seed: u64,
    duration: f64,
) -> (Vec<f64>, Vec<f64>) {
    let steps = (duration / dt).round() as usize;
    let mut road_gen = crate::road::RoadGen::new(road.clone(), v, dt, seed);
    let mut buf = vec![crate::road::RoadStep::default(); steps];
    road_gen.fill(&mut buf);
    let mut z = Vec::with_capacity(steps + 1);
    z.push(0.0);
    z.extend(buf.iter().map(|s| s.z_end));
    (z, buf.iter().map(|s| s.zd[0]).collect())
}

/// RMS of `zr'` over one length of a profile at speed `v` (the slope is constant between
/// samples, so its value at each midpoint is exact).
fn profile_velocity_rms(road: &crate::road::profile::ProfileRoad, v: f64) -> f64 {
    let dx = road.profile.dx_m;
    let n = road.profile.z_m.len() - 1;
    let ms = (0..n)
        .map(|i| road.at((i as f64 + 0.5) * dx).1.powi(2))
        .sum::<f64>()
        / n as f64;
    v * ms.sqrt()
}

/// `suspviz road`.
pub fn road(args: &RoadArgs) -> anyhow::Result<()> {
    let d = describe_road(args)?;
    if let Some(out) = &args.out {
        std::fs::create_dir_all(out)
            .with_context(|| format!("cannot create the output folder {}", out.display()))?;
        let tmp = out.join(format!(".road.tmp-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&tmp);
        std::fs::create_dir(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
        let written = crate::output::parquet::write_road(&tmp, &d)
            .and_then(|()| crate::output::rerun::write_road(&tmp.join("road.rrd"), &d))
            .and_then(|()| {
                for f in ["road.parquet", "road_psd.parquet", "road.rrd"] {
                    std::fs::rename(tmp.join(f), out.join(f))
                        .with_context(|| format!("cannot move {f} into {}", out.display()))?;
                }
                Ok(())
            });
        let _ = std::fs::remove_dir_all(&tmp);
        written.with_context(|| format!("cannot write the road files into {}", out.display()))?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&d.json())?);
    } else {
        print!("{}", d.text());
    }
    Ok(())
}
