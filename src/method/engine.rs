//! The engine: runs a scenario's plan stage by stage through the simulation, analyses each
//! stage into the result model ([`crate::method::outcome::analyse`]) and hands every result to the
//! [`Sink`]s in a fixed order, so outputs never depend on the thread count.

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

use crate::method::outcome::{self, Cell, Outcome, Point, StageResult};
use crate::method::plan::{self, Item, Options, Role, RunIndex, Stage, SweepStats, TimeSeries};
use crate::method::sink::{Sink, TraceGroup, TraceRun};
use crate::scenario::Scenario;
use crate::sim::{self, RunSpec, RunStats, Sim, TraceBlock};
use crate::units::Speed;
use crate::vehicle::{Load, Suspension};

/// Progress callback: runs done so far.
pub type Progress<'a> = &'a (dyn Fn(u64) + Sync);

/// Runs the scenario's plan through the sinks.
///
/// With `TimeSeries::Selected` the traces come from the sweeps themselves where they can: a
/// stage's starting point is traced during its sweep, and its chosen point is the next
/// stage's starting point (the same design on the same roads, so the same bits), traced
/// during that stage's sweep, whose batches holding it go first. A stage is therefore handed
/// to the sinks once the next stage's first batches are done; only the last stage's chosen
/// point (when it is not its start) is simulated once more. Either way each sink sees all
/// traces of a stage, then the stage, stage after stage.
pub fn run(
    scenario: &Scenario,
    opts: &Options,
    sinks: &mut [&mut dyn Sink],
    progress: Progress,
) -> anyhow::Result<Outcome> {
    let done = std::sync::atomic::AtomicU64::new(0);
    let tick = |n: u64| progress(done.fetch_add(n, Ordering::Relaxed) + n);
    let mut runner = Runner {
        scenario,
        opts,
        sinks,
        tick: &tick,
        pending: None,
        stages: Vec::new(),
    };
    let mut carried = plan::initial_design(scenario);
    for stage in plan::stages(scenario) {
        let grid = plan::stage_points(scenario, stage, &carried);
        // With selected time series `run_stage` hands the pending stage over itself, once
        // this stage's first batches have traced its chosen point.
        let swept = runner.run_stage(stage, &grid)?;
        carried = swept.result.chosen_point().suspension;
        if opts.timeseries == TimeSeries::Selected {
            runner.pending = Some(swept);
        } else {
            // Every trace of the stage is with the sinks already: the stage follows at once.
            runner.hand_over(swept, None)?;
        }
    }
    if let Some(last) = runner.pending.take() {
        runner.hand_over(last, None)?;
    }
    let Runner { stages, sinks, .. } = runner;
    let outcome = Outcome::new(stages).expect("every plan has a stage");
    for s in sinks.iter_mut() {
        s.finish(&outcome)?;
    }
    Ok(outcome)
}

/// One run of the plan through the sinks: what every stage's sweep needs, and the stages
/// handed over so far.
struct Runner<'r, 's> {
    scenario: &'r Scenario,
    opts: &'r Options,
    sinks: &'r mut [&'s mut dyn Sink],
    tick: &'r (dyn Fn(u64) + Sync),
    /// With selected time series: the last stage swept, handed over once the next stage's
    /// first batches have traced its chosen point.
    pending: Option<Swept>,
    /// The stages handed over, in order.
    stages: Vec<StageResult>,
}

impl Runner<'_, '_> {
    /// Hands a swept stage's traces and result to the sinks (see [`Swept::hand_over`]).
    fn hand_over(
        &mut self,
        swept: Swept,
        next: Option<(Suspension, &PointTraces)>,
    ) -> anyhow::Result<()> {
        let result = swept.hand_over(self.scenario, self.opts, self.sinks, next)?;
        self.stages.push(result);
        Ok(())
    }
}

/// The traces of one point (its empty and full run) at every speed and seed, in item order
/// (speed-major, then seed), block by block.
type PointTraces = Vec<Vec<TraceBlock>>;

/// A stage swept and analysed, not yet handed to the sinks.
struct Swept {
    result: StageResult,
    specs: Vec<RunSpec>,
    /// `TimeSeries::Selected`: the starting point's traces, made during the sweep.
    start_traces: Option<PointTraces>,
}

impl Swept {
    /// Hands the stage's traces, then the stage, to the sinks. `next` is the following stage's
    /// starting design and its traces, which are this stage's chosen point's when the designs
    /// are the same.
    fn hand_over(
        self,
        scenario: &Scenario,
        opts: &Options,
        sinks: &mut [&mut dyn Sink],
        next: Option<(Suspension, &PointTraces)>,
    ) -> anyhow::Result<StageResult> {
        let Swept {
            result,
            specs,
            start_traces,
        } = self;
        if let Some(start) = start_traces {
            let chosen = (result.chosen != result.start).then(|| {
                let design = result.chosen_point().suspension;
                match next {
                    Some((d, traces)) if d == design => traces.clone(),
                    _ => trace_point(scenario, &specs, result.chosen, opts),
                }
            });
            let mut runs = RunIndex::of_point(result.start).to_vec();
            if result.chosen != result.start {
                runs.extend(RunIndex::of_point(result.chosen));
            }
            let runs: Vec<TraceRun> = runs
                .iter()
                .map(|&r| TraceRun {
                    stage: result.stage,
                    point: r.point,
                    role: result.role(r.point),
                    suspension: specs[r.position()].suspension,
                    load: r.load,
                    axle: None,
                })
                .collect();
            let mut chosen = chosen.map(|c| c.into_iter());
            for (it, blocks) in plan::traced_roads(scenario).iter().zip(start) {
                let mut chosen_blocks = chosen
                    .as_mut()
                    .map(|c| c.next().expect("one traced batch per road").into_iter());
                for mut block in blocks {
                    if let Some(c) = chosen_blocks.as_mut() {
                        let other = c.next().expect("the same road, the same blocks");
                        debug_assert_eq!(other.t_s, block.t_s, "the same road, the same samples");
                        block.runs.extend(other.runs);
                    }
                    let block = Arc::new(block);
                    let group = TraceGroup {
                        speed_kmh: scenario.speeds_kmh[it.speed],
                        seed: scenario.seeds[it.seed],
                        runs: &runs,
                        block: &block,
                        corner: scenario.vehicle.corner,
                    };
                    for s in sinks.iter_mut() {
                        s.trace(&group)?;
                    }
                }
            }
        }
        for s in sinks.iter_mut() {
            s.stage(&result)?;
        }
        Ok(result)
    }
}

/// The traces of point `p` at every speed and seed, simulated once more.
fn trace_point(scenario: &Scenario, specs: &[RunSpec], p: usize, opts: &Options) -> PointTraces {
    let runs = RunIndex::of_point(p).map(|r| specs[r.position()]);
    plan::traced_roads(scenario)
        .par_iter()
        .map(|it| traced_blocks(scenario, it, &runs, &[0, 1], opts).1)
        .collect()
}

/// Simulates one batch of runs and keeps the time series of the runs at positions `lanes`,
/// all blocks in memory.
fn traced_blocks(
    scenario: &Scenario,
    it: &Item,
    runs: &[RunSpec],
    lanes: &[usize],
    opts: &Options,
) -> (Vec<RunStats>, Vec<TraceBlock>) {
    let mut blocks = Vec::new();
    let stats = sim_of(scenario, it, runs)
        .trace_lanes(opts.decimate, lanes, |b| {
            blocks.push(b.clone());
            Ok(())
        })
        .expect("collecting traces cannot fail");
    (stats, blocks)
}

/// Sweeps a stage and analyses it. With selected time series, the batches holding the
/// starting point are swept first, and the previous stage (`pending`) is handed over as soon
/// as they are done, so the sinks write it while the rest of this sweep runs.
impl Runner<'_, '_> {
    fn run_stage(&mut self, stage: Stage, grid: &plan::StagePoints) -> anyhow::Result<Swept> {
        let (scenario, opts, tick) = (self.scenario, self.opts, self.tick);
        let specs = plan::runs(&grid.points);
        let items = plan::items(scenario, specs.len());
        let mut stats = SweepStats::new(scenario, specs.len());
        // A map's runs are too many to trace them all: with `TimeSeries::All` it is traced as
        // with `Selected` (its reference and best points).
        let traced_all = opts.timeseries == TimeSeries::All && stage != Stage::Map;
        let selected = opts.timeseries == TimeSeries::Selected
            || (opts.timeseries == TimeSeries::All && stage == Stage::Map);
        let mut start_traces: Option<PointTraces> = selected.then(Vec::new);
        let results = if traced_all {
            // Every run traced; the statistics come from the same simulation. The roles are not
            // known before the analysis, so only the start is marked.
            self.trace_items(stage, &specs, &items, |p| Role::of(p == grid.start, false))?
        } else {
            // With selected time series, the batch holding the starting point's two runs is
            // traced (the statistics are the same bits either way), and those two kept.
            let start_runs = RunIndex::of_point(grid.start).map(RunIndex::position);
            let lanes_of = |it: &Item| -> Vec<usize> {
                if selected && plan::keeps_traces_of(scenario, it) {
                    start_runs
                        .iter()
                        .filter_map(|r| it.runs.iter().position(|i| i == r))
                        .collect()
                } else {
                    vec![]
                }
            };
            let sweep = |which: &[usize]| -> Vec<(usize, Vec<RunStats>, Option<Vec<TraceBlock>>)> {
                let untraced = |n: &usize| lanes_of(&items[*n]).is_empty();
                let tapes = Tapes::new(
                    scenario,
                    which.iter().filter(|n| untraced(n)).map(|&n| &items[n]),
                );
                let in_step = |n: &usize| untraced(n) && !tapes.slot(scenario, &items[*n]).record;
                tasks(&items, which, in_step)
                    .par_iter()
                    .flat_map_iter(|task| {
                        let n = task[0];
                        let it = &items[n];
                        let runs: Vec<RunSpec> = task
                            .iter()
                            .flat_map(|&m| items[m].runs.iter().map(|&i| specs[i]))
                            .collect();
                        let lanes = lanes_of(it);
                        let r = if lanes.is_empty() {
                            // One batch on its road's tape, or a road's batches in step on the
                            // road made once (`Sim::stats`), split back per batch.
                            let mut stats = match tapes.take(scenario, it) {
                                Some(tape) => sim_base(scenario, it, &runs).tape(&tape).stats(),
                                None => simulate(scenario, it, &runs),
                            }
                            .into_iter();
                            task.iter()
                                .map(|&m| {
                                    tapes.done(scenario, &items[m]);
                                    let k = items[m].runs.len();
                                    (m, stats.by_ref().take(k).collect(), None)
                                })
                                .collect()
                        } else {
                            let (stats, blocks) = traced_blocks(scenario, it, &runs, &lanes, opts);
                            vec![(n, stats, Some(blocks))]
                        };
                        tick(runs.len() as u64);
                        r
                    })
                    .collect()
            };
            let (first, rest): (Vec<usize>, Vec<usize>) =
                (0..items.len()).partition(|&n| !lanes_of(&items[n]).is_empty());
            let mut done = sweep(&first);
            if let Some(t) = start_traces.as_mut() {
                // Item order: speed-major, then seed, as the batches of one point are.
                done.sort_by_key(|d| d.0);
                t.extend(
                    done.iter_mut()
                        .map(|d| d.2.take().expect("start batches are traced")),
                );
                if let Some(prev) = self.pending.take() {
                    self.hand_over(prev, Some((grid.points[grid.start].1, t)))?;
                }
            }
            done.extend(sweep(&rest));
            done.sort_by_key(|d| d.0);
            done.into_iter().map(|d| d.1).collect()
        };
        for (it, r) in items.iter().zip(results) {
            for (&i, s) in it.runs.iter().zip(r) {
                stats.set(it.speed, it.seed, RunIndex::at(i), s);
            }
        }
        let result = analyse_swept(scenario, stage, grid, &stats, &self.stages);
        if let Some(t) = &start_traces {
            assert_eq!(
                t.len(),
                plan::traced_roads(scenario).len(),
                "one traced batch per traced road"
            );
        }
        Ok(Swept {
            result,
            specs,
            start_traces,
        })
    }
}

/// The tasks of a sweep over the items `which` (road-major): the items for which `in_step`
/// holds go in step with the next ones on the same road (the road made once for them, see
/// [`Sim::stats`]), up to [`sim::IN_STEP`] and as many as still leave every thread two tasks
/// or more; every other item is a task of its own.
fn tasks(items: &[Item], which: &[usize], in_step: impl Fn(&usize) -> bool) -> Vec<Vec<usize>> {
    let together = (which.len() / (2 * rayon::current_num_threads())).clamp(1, sim::IN_STEP);
    let road = |n: usize| (items[n].speed, items[n].seed);
    let mut tasks: Vec<Vec<usize>> = Vec::with_capacity(which.len());
    for &n in which {
        match tasks.last_mut() {
            Some(t)
                // `Sim::stats` cuts the task's runs into batches again: only the last may be
                // short.
                if t.len() < together
                    && in_step(&n)
                    && in_step(&t[0])
                    && road(t[0]) == road(n)
                    && t.last().is_some_and(|&m| items[m].runs.len() == sim::LANES) =>
            {
                t.push(n)
            }
            _ => tasks.push(vec![n]),
        }
    }
    tasks
}

/// A stage's points built from its runs' statistics and analysed: the one way from a sweep
/// to its result, for a run on one machine and for `suspviz merge` alike.
fn analyse_swept(
    scenario: &Scenario,
    stage: Stage,
    grid: &plan::StagePoints,
    stats: &SweepStats,
    previous: &[StageResult],
) -> StageResult {
    let points: Vec<Point> = grid
        .points
        .iter()
        .enumerate()
        .map(|(i, &(coefficient, suspension))| {
            Point::new(stage, i, coefficient, suspension, cells(scenario, stats, i))
        })
        .collect();
    match &grid.map {
        Some(map) => outcome::analyse_map(scenario, points, grid.start, map.clone(), previous),
        None => outcome::analyse(scenario, stage, points, grid.start, previous),
    }
}

/// A map-only scenario's one stage, the map: its grid, runs and work items, as
/// [`run`] sweeps them (the map starts from the initial design, there being no stage before).
pub struct MapWork {
    pub grid: plan::StagePoints,
    pub specs: Vec<RunSpec>,
    pub items: Vec<Item>,
}

impl MapWork {
    /// `None` unless the plan is the map alone.
    pub fn of(scenario: &Scenario) -> Option<Self> {
        if plan::stages(scenario) != [Stage::Map] {
            return None;
        }
        let grid = plan::stage_points(scenario, Stage::Map, &plan::initial_design(scenario));
        let specs = plan::runs(&grid.points);
        let items = plan::items(scenario, specs.len());
        Some(Self { grid, specs, items })
    }
}

/// Simulates the work items `which` of a map-only scenario (a shard's slice) with no sink and
/// no trace: each item's statistics, in item order, the same bits as in [`run`].
pub fn run_items(
    scenario: &Scenario,
    work: &MapWork,
    which: std::ops::Range<usize>,
    progress: Progress,
) -> Vec<Vec<RunStats>> {
    let done = std::sync::atomic::AtomicU64::new(0);
    // As in a sweep, a road that several of the slice's batches run on is generated once.
    let tapes = Tapes::new(scenario, work.items[which.clone()].iter());
    which
        .into_par_iter()
        .map(|n| {
            let it = &work.items[n];
            let runs: Vec<RunSpec> = it.runs.iter().map(|&i| work.specs[i]).collect();
            let r = match tapes.take(scenario, it) {
                Some(tape) => sim_base(scenario, it, &runs).tape(&tape).stats(),
                None => simulate(scenario, it, &runs),
            };
            tapes.done(scenario, it);
            progress(done.fetch_add(runs.len() as u64, Ordering::Relaxed) + runs.len() as u64);
            r
        })
        .collect()
}

/// Finishes a map-only scenario whose runs were swept elsewhere (the shards of `suspviz
/// merge`): analyses the map from every run's statistics as [`run`] does, traces its
/// reference and best points as [`run`] would (with selected time series, and with all,
/// which a map treats as selected), and hands everything to the sinks in [`run`]'s order.
pub fn run_swept(
    scenario: &Scenario,
    work: MapWork,
    stats: &SweepStats,
    opts: &Options,
    sinks: &mut [&mut dyn Sink],
) -> anyhow::Result<Outcome> {
    let result = analyse_swept(scenario, Stage::Map, &work.grid, stats, &[]);
    let start_traces = (opts.timeseries != TimeSeries::None)
        .then(|| trace_point(scenario, &work.specs, work.grid.start, opts));
    let stage = Swept {
        result,
        specs: work.specs,
        start_traces,
    }
    .hand_over(scenario, opts, sinks, None)?;
    let outcome = Outcome::new(vec![stage]).expect("the map is a stage");
    for s in sinks.iter_mut() {
        s.finish(&outcome)?;
    }
    Ok(outcome)
}

/// Batches on one road from which a sweep records the road once and replays it: below that,
/// generating the road in each batch is as fast (measured: on the paper's stages, with two
/// batches a road, a tape costs 3–6 %; on a map, with 211, it saves 7.5 %).
const TAPE_MIN_BATCHES: usize = 4;

/// The roads of one sweep that many batches run on, each recorded when its first batch
/// starts and dropped when its last one is done, so only the roads in flight are held (the
/// items are road-major, and each thread works through a run of them).
struct Tapes {
    /// Per road (speed-major, then seed).
    slots: Vec<TapeSlot>,
}

struct TapeSlot {
    tape: std::sync::Mutex<Option<Arc<sim::RoadTape>>>,
    /// Batches still to run on the road.
    left: AtomicUsize,
    /// Enough batches run on the road to record it.
    record: bool,
}

impl Tapes {
    fn new<'a>(scenario: &Scenario, items: impl Iterator<Item = &'a Item>) -> Self {
        let mut counts = vec![0usize; scenario.speeds_kmh.len() * scenario.seeds.len()];
        for it in items {
            counts[it.speed * scenario.seeds.len() + it.seed] += 1;
        }
        let slots = counts
            .into_iter()
            .map(|n| TapeSlot {
                tape: std::sync::Mutex::new(None),
                left: AtomicUsize::new(n),
                record: n >= TAPE_MIN_BATCHES,
            })
            .collect();
        Tapes { slots }
    }

    fn slot(&self, scenario: &Scenario, it: &Item) -> &TapeSlot {
        &self.slots[it.speed * scenario.seeds.len() + it.seed]
    }

    /// The road of `it`, recorded on first use; `None` when too few batches run on it.
    fn take(&self, scenario: &Scenario, it: &Item) -> Option<Arc<sim::RoadTape>> {
        let slot = self.slot(scenario, it);
        if !slot.record {
            return None;
        }
        let mut t = slot.tape.lock().expect("tape lock");
        let tape = t.get_or_insert_with(|| {
            Arc::new(sim::RoadTape::record(
                &scenario.road,
                Speed::from_kmh(scenario.speeds_kmh[it.speed]).m_s(),
                scenario.seeds[it.seed],
                &scenario.sim_at(it.speed),
            ))
        });
        Some(Arc::clone(tape))
    }

    /// `it` is done: the road's tape goes when no batch needs it any more.
    fn done(&self, scenario: &Scenario, it: &Item) {
        let slot = self.slot(scenario, it);
        if slot.left.fetch_sub(1, Ordering::AcqRel) == 1 {
            slot.tape.lock().expect("tape lock").take();
        }
    }
}

/// The simulation of `runs` at the speed of work item `it`, counting what `[damage]` asks,
/// its road not set yet.
fn sim_base<'a>(scenario: &'a Scenario, it: &Item, runs: &'a [RunSpec]) -> Sim<'a> {
    Sim::new(&scenario.vehicle, runs, &scenario.sim_at(it.speed))
        .count_damage(scenario.damage_at(it.speed))
}

/// The simulation of `runs` on the road, speed and seed of work item `it`.
fn sim_of<'a>(scenario: &'a Scenario, it: &Item, runs: &'a [RunSpec]) -> Sim<'a> {
    sim_base(scenario, it, runs).road(
        &scenario.road,
        Speed::from_kmh(scenario.speeds_kmh[it.speed]).m_s(),
        scenario.seeds[it.seed],
    )
}

fn simulate(scenario: &Scenario, it: &Item, runs: &[RunSpec]) -> Vec<RunStats> {
    sim_of(scenario, it, runs).stats()
}

/// The cells of point `p`: speed-major, then seed.
fn cells(scenario: &Scenario, stats: &SweepStats, p: usize) -> Vec<Cell> {
    let mut cells = Vec::with_capacity(scenario.speeds_kmh.len() * scenario.seeds.len());
    for (si, &speed_kmh) in scenario.speeds_kmh.iter().enumerate() {
        for (ei, &seed) in scenario.seeds.iter().enumerate() {
            cells.push(Cell::new(
                speed_kmh,
                seed,
                *stats.get(si, ei, RunIndex::new(p, Load::Empty)),
                *stats.get(si, ei, RunIndex::new(p, Load::Full)),
            ));
        }
    }
    cells
}

impl Runner<'_, '_> {
    /// Simulates work items with traces on `opts.jobs` threads and hands their blocks to the sinks
    /// in item order (a bounded channel per item keeps memory bounded). Returns each item's
    /// statistics, computed by the same simulation.
    fn trace_items(
        &mut self,
        stage: Stage,
        specs: &[RunSpec],
        items: &[Item],
        role: impl Fn(usize) -> Role,
    ) -> anyhow::Result<Vec<Vec<RunStats>>> {
        let (scenario, opts, tick) = (self.scenario, self.opts, self.tick);
        let sinks = &mut *self.sinks;
        use std::sync::Mutex;
        use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
        let next = AtomicUsize::new(0);
        let abort = std::sync::atomic::AtomicBool::new(false);
        let (senders, receivers): (Vec<SyncSender<Arc<TraceBlock>>>, Vec<Receiver<_>>) =
            items.iter().map(|_| sync_channel(2)).unzip();
        let senders: Vec<Mutex<Option<SyncSender<Arc<TraceBlock>>>>> =
            senders.into_iter().map(|s| Mutex::new(Some(s))).collect();
        let results: Vec<Mutex<Option<Vec<RunStats>>>> =
            items.iter().map(|_| Mutex::new(None)).collect();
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
                        let tx = senders[g]
                            .lock()
                            .expect("sender lock")
                            .take()
                            .expect("each item is taken once");
                        let r = sim_of(scenario, it, &runs).trace(opts.decimate, |b| {
                            tx.send(Arc::new(b.clone()))
                                .map_err(|_| anyhow::anyhow!("trace consumer stopped"))
                        });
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
                    .map(|&i| {
                        let run = RunIndex::at(i);
                        TraceRun {
                            stage,
                            point: run.point,
                            role: role(run.point),
                            suspension: specs[i].suspension,
                            load: run.load,
                            axle: None,
                        }
                    })
                    .collect();
                for block in rx.iter() {
                    let group = TraceGroup {
                        speed_kmh: scenario.speeds_kmh[it.speed],
                        seed: scenario.seeds[it.seed],
                        runs: &runs,
                        block: &block,
                        corner: scenario.vehicle.corner,
                    };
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
        Ok(results
            .into_iter()
            .map(|m| {
                m.into_inner()
                    .expect("result lock")
                    .expect("every item finished")
            })
            .collect())
    }
}
