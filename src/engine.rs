//! The engine: runs a scenario's plan stage by stage through the simulation, analyses each
//! stage into the result model ([`crate::model::analyse`]) and hands every result to the
//! [`Sink`]s in a fixed order, so outputs never depend on the thread count.

use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

use crate::corner::Corner;
use crate::model::{self, Cell, Outcome, Point, StageResult};
use crate::plan::{self, Item, Options, Role, Stage, TimeSeries};
use crate::scenario::Scenario;
use crate::sim::{self, RunSpec, RunStats, TraceBlock};
use crate::vehicle::{Load, Suspension};

/// Identifies a traced run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceRun {
    pub stage: Stage,
    pub point: usize,
    pub role: Role,
    pub suspension: Suspension,
    pub load: Load,
}

/// A block of time series of runs sharing a speed and seed.
pub struct TraceGroup<'a> {
    pub speed_kmh: f64,
    pub seed: u64,
    pub runs: &'a [TraceRun],
    pub block: &'a TraceBlock,
    /// The corner's elements (which force signals the block holds).
    pub corner: Corner,
}

/// Receives results in a fixed order: all traces of a stage (group by group), then the stage,
/// then, once, the whole outcome.
pub trait Sink {
    fn trace(&mut self, group: &TraceGroup) -> anyhow::Result<()>;
    fn stage(&mut self, scenario: &Scenario, stage: &StageResult) -> anyhow::Result<()>;
    fn finish(&mut self, scenario: &Scenario, outcome: &Outcome) -> anyhow::Result<()>;
}

/// Progress callback: runs done so far.
pub type Progress<'a> = &'a (dyn Fn(u64) + Sync);

/// Runs the scenario's plan through the sinks.
pub fn run(scenario: &Scenario, opts: &Options, sinks: &mut [&mut dyn Sink], progress: Progress) -> anyhow::Result<Outcome> {
    let done = std::sync::atomic::AtomicU64::new(0);
    let tick = |n: u64| progress(done.fetch_add(n, Ordering::Relaxed) + n);
    let mut stages = Vec::new();
    let mut carried = plan::initial_design(scenario);
    for &stage in plan::stages(scenario) {
        let grid = plan::stage_points(scenario, stage, &carried);
        let result = run_stage(scenario, stage, &grid, opts, sinks, &tick)?;
        carried = result.chosen_point().suspension;
        stages.push(result);
    }
    let outcome = Outcome::new(stages).expect("every plan has a stage");
    for s in sinks.iter_mut() {
        s.finish(scenario, &outcome)?;
    }
    Ok(outcome)
}

/// stats[speed][seed][run]
type Stats = Vec<Vec<Vec<RunStats>>>;

fn run_stage(
    scenario: &Scenario,
    stage: Stage,
    grid: &plan::StagePoints,
    opts: &Options,
    sinks: &mut [&mut dyn Sink],
    tick: &(dyn Fn(u64) + Sync),
) -> anyhow::Result<StageResult> {
    let specs = plan::runs(&grid.points);
    let items = plan::items(scenario, specs.len());
    let mut stats: Stats = vec![vec![vec![RunStats::default(); specs.len()]; scenario.seeds.len()]; scenario.speeds_kmh.len()];
    let traced_all = opts.timeseries == TimeSeries::All;
    let results = if traced_all {
        // Every run traced; the statistics come from the same simulation. The roles are not
        // known before the analysis, so only the start is marked.
        trace_items(scenario, stage, &specs, &items, opts, sinks, |p| Role::of(p == grid.start, false), tick)?
    } else {
        items
            .par_iter()
            .map(|it| {
                let runs: Vec<RunSpec> = it.runs.iter().map(|&i| specs[i]).collect();
                let r = simulate(scenario, it, &runs);
                tick(runs.len() as u64);
                r
            })
            .collect()
    };
    for (it, r) in items.iter().zip(results) {
        for (&i, s) in it.runs.iter().zip(r) {
            stats[it.speed][it.seed][i] = s;
        }
    }

    let points: Vec<Point> = grid
        .points
        .iter()
        .enumerate()
        .map(|(i, &(coefficient, suspension))| Point::new(stage, i, coefficient, suspension, cells(scenario, &stats, i)))
        .collect();
    let result = model::analyse(scenario, stage, points, grid.start);

    if opts.timeseries == TimeSeries::Selected {
        let mut selected = vec![result.start];
        if result.chosen != result.start {
            selected.push(result.chosen);
        }
        let runs: Vec<usize> = selected.iter().flat_map(|&p| [2 * p, 2 * p + 1]).collect();
        let items = plan::batches(scenario, &runs);
        trace_items(scenario, stage, &specs, &items, opts, sinks, |p| result.role(p), &|_| {})?;
    }
    for s in sinks.iter_mut() {
        s.stage(scenario, &result)?;
    }
    Ok(result)
}

fn simulate(scenario: &Scenario, it: &Item, runs: &[RunSpec]) -> Vec<RunStats> {
    sim::simulate(&scenario.vehicle, runs, &scenario.road, scenario.speeds_kmh[it.speed] / 3.6, scenario.seeds[it.seed], &scenario.sim)
}

/// The cells of point `p`: speed-major, then seed.
fn cells(scenario: &Scenario, stats: &Stats, p: usize) -> Vec<Cell> {
    let mut cells = Vec::with_capacity(scenario.speeds_kmh.len() * scenario.seeds.len());
    for (si, &speed_kmh) in scenario.speeds_kmh.iter().enumerate() {
        for (ei, &seed) in scenario.seeds.iter().enumerate() {
            cells.push(Cell::new(speed_kmh, seed, stats[si][ei][2 * p], stats[si][ei][2 * p + 1]));
        }
    }
    cells
}

/// Simulates work items with traces on `opts.jobs` threads and hands their blocks to the sinks
/// in item order (a bounded channel per item keeps memory bounded). Returns each item's
/// statistics, computed by the same simulation.
#[allow(clippy::too_many_arguments)]
fn trace_items(
    scenario: &Scenario,
    stage: Stage,
    specs: &[RunSpec],
    items: &[Item],
    opts: &Options,
    sinks: &mut [&mut dyn Sink],
    role: impl Fn(usize) -> Role,
    tick: &(dyn Fn(u64) + Sync),
) -> anyhow::Result<Vec<Vec<RunStats>>> {
    use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
    use std::sync::Mutex;
    let next = AtomicUsize::new(0);
    let abort = std::sync::atomic::AtomicBool::new(false);
    let channels: Vec<(SyncSender<TraceBlock>, Receiver<TraceBlock>)> = items.iter().map(|_| sync_channel(2)).collect();
    let (senders, receivers): (Vec<_>, Vec<_>) = channels.into_iter().unzip();
    let senders: Vec<Mutex<Option<SyncSender<TraceBlock>>>> = senders.into_iter().map(|s| Mutex::new(Some(s))).collect();
    let results: Vec<Mutex<Option<Vec<RunStats>>>> = items.iter().map(|_| Mutex::new(None)).collect();
    let mut outcome: anyhow::Result<()> = Ok(());
    std::thread::scope(|scope| {
        for _ in 0..opts.jobs.max(1).min(items.len().max(1)) {
            scope.spawn(|| {
                loop {
                    let g = next.fetch_add(1, Ordering::SeqCst);
                    if g >= items.len() || abort.load(Ordering::SeqCst) {
                        break;
                    }
                    let it = &items[g];
                    let runs: Vec<RunSpec> = it.runs.iter().map(|&i| specs[i]).collect();
                    let tx = senders[g].lock().expect("sender lock").take().expect("each item is taken once");
                    let r = sim::simulate_traced(
                        &scenario.vehicle,
                        &runs,
                        &scenario.road,
                        scenario.speeds_kmh[it.speed] / 3.6,
                        scenario.seeds[it.seed],
                        &scenario.sim,
                        opts.decimate,
                        |b| tx.send(b.clone()).map_err(|_| anyhow::anyhow!("trace consumer stopped")),
                    );
                    drop(tx);
                    tick(runs.len() as u64);
                    if let Ok(r) = r {
                        *results[g].lock().expect("result lock") = Some(r);
                    }
                }
            });
        }
        'items: for (g, rx) in receivers.iter().enumerate() {
            let it = &items[g];
            let runs: Vec<TraceRun> = it
                .runs
                .iter()
                .map(|&i| TraceRun { stage, point: i / 2, role: role(i / 2), suspension: specs[i].suspension, load: specs[i].load })
                .collect();
            for block in rx.iter() {
                let group = TraceGroup { speed_kmh: scenario.speeds_kmh[it.speed], seed: scenario.seeds[it.seed], runs: &runs, block: &block, corner: scenario.vehicle.corner };
                for s in sinks.iter_mut() {
                    if let Err(e) = s.trace(&group) {
                        outcome = Err(e);
                        abort.store(true, Ordering::SeqCst);
                        break 'items;
                    }
                }
            }
        }
        drop(receivers);
    });
    outcome?;
    Ok(results.into_iter().map(|m| m.into_inner().expect("result lock").expect("every item finished")).collect())
}
