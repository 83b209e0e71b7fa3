//! `suspviz merge OUT/NAME`: the shards of a map put together into the folder an unsharded
//! `run` writes.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;

use super::output_dir::{self, Guard};
use super::road_copy;
use super::run::{jobs_of, print_outcome};
use crate::method::engine::{self, MapWork};
use crate::method::outcome::Outcome;
use crate::method::plan::{Options, SweepStats, TimeSeries};
use crate::method::shard::SHARDS_DIR;
use crate::method::sink::Sink;
use crate::output::parquet::ParquetSink;
use crate::output::rerun::RerunSink;
use crate::output::shard::{self, Gathered, GatheredLayout, GatheredQuarter};
use crate::scenario::Scenario;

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

/// `suspviz merge OUT/NAME`: checks the shards, analyses the map from every run's statistics
/// as `run` does, traces its reference and best points, and writes exactly the folder an
/// unsharded `run` writes (keeping `shards/` in it), through a temporary folder beside it.
pub fn merge(args: &MergeArgs) -> anyhow::Result<()> {
    let guard = Guard::install()?;
    let start = Instant::now();
    let dir = args.dir.components().as_path().to_owned();
    // Shards a killed merge had taken into its temporary folder go back before they are read.
    output_dir::tidy(&dir, Some(SHARDS_DIR));
    let Gathered {
        layout,
        timeseries,
        decimate,
        count,
    } = shard::gather(&dir)?;
    let opts = Options {
        timeseries,
        decimate,
        jobs: jobs_of(args.jobs),
    };
    dir.file_name()
        .with_context(|| format!("{}: not a recording folder", dir.display()))?;
    let staging = guard.start(&dir, Some(SHARDS_DIR))?;
    match layout {
        GatheredLayout::Quarter(q) => {
            let GatheredQuarter {
                scenario,
                work,
                stats,
            } = *q;
            let result = merge_into(&scenario, work, &stats, &opts, &staging.tmp);
            let outcome = guard.finish(&staging, result)?;
            if !args.quiet {
                let headline = format!(
                    "{}: merged {count} shards ({} runs), analysed and written in {:.2} s",
                    scenario.name,
                    scenario.total_runs(),
                    start.elapsed().as_secs_f64()
                );
                print_outcome(&headline, &outcome, &dir);
            }
        }
        GatheredLayout::TwoAxle(g) => {
            let (name, runs) = (g.scenario.name.clone(), g.scenario.total_runs());
            let result = super::vehicle::merge_into(*g, &opts, &staging.tmp);
            let (outcome, report_txt) = guard.finish(&staging, result)?;
            if !args.quiet {
                println!(
                    "{name}: merged {count} shards ({runs} runs of a two-axle vehicle), analysed and written in {:.2} s",
                    start.elapsed().as_secs_f64()
                );
            }
            super::vehicle::finish_outcome(&outcome, &dir, &report_txt, args.quiet);
        }
    }
    Ok(())
}

/// The map analysed from the gathered statistics, its reference and best points traced, all
/// written into the temporary folder `tmp` (with the road file, on a profile road).
fn merge_into(
    scenario: &Scenario,
    work: MapWork,
    stats: &SweepStats,
    opts: &Options,
    tmp: &Path,
) -> anyhow::Result<Outcome> {
    let in_tmp = || {
        format!(
            "cannot write the merged results into {} (nothing was kept)",
            tmp.display()
        )
    };
    let with_ts = opts.timeseries != TimeSeries::None;
    road_copy::keep(scenario.road_summary.as_ref(), tmp)?;
    let mut parquet = ParquetSink::create(tmp, scenario, with_ts).with_context(in_tmp)?;
    let mut rerun =
        RerunSink::create_streaming(tmp, scenario, with_ts, None).with_context(in_tmp)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.jobs)
        .build()?;
    let outcome = pool
        .install(|| {
            // Rerun's first: its `finish` writes the last chunks and waits for its writers while
            // the time-series table's thread still encodes (the other way round, one waited
            // for the other with a core idle).
            let mut sinks: [&mut dyn Sink; 2] = [&mut rerun, &mut parquet];
            engine::run_swept(scenario, work, stats, opts, &mut sinks)
        })
        .with_context(in_tmp)?;
    std::fs::write(tmp.join("scenario.toml"), &scenario.source_text).with_context(in_tmp)?;
    Ok(outcome)
}
