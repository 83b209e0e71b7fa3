//! The three-stage graphical matching of docs/model.md §5: stiffness, then damping, then the
//! tension/compression ratio, for empty and full load at every speed and seed.
//!
//! Feasibility, the interpolated edges of the feasible ranges and the choice are pure
//! functions of the index table; [`run`] drives the simulation and hands every result to a
//! [`Sink`] in a fixed order, so outputs never depend on the thread count.

use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

use crate::indexes::Indexes;
use crate::scenario::{Plan, Scenario};
use crate::sim::{self, LANES, RunSpec, RunStats, TraceBlock};
use crate::vehicle::{Load, Suspension};

/// The swept parameter of a stage.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Stage {
    Stiffness,
    Damping,
    Ratio,
    Design,
}

impl Stage {
    pub fn as_str(self) -> &'static str {
        match self {
            Stage::Stiffness => "stiffness",
            Stage::Damping => "damping",
            Stage::Ratio => "ratio",
            Stage::Design => "design",
        }
    }
    /// Unit of the swept value as reported.
    pub fn unit(self) -> &'static str {
        match self {
            Stage::Stiffness | Stage::Design => "N/mm",
            Stage::Damping => "N·s/mm",
            Stage::Ratio => "-",
        }
    }
    /// The swept value of a design in the stage's unit.
    pub fn value(self, s: &Suspension) -> f64 {
        match self {
            Stage::Stiffness | Stage::Design => s.stiffness_n_per_m / 1e3,
            Stage::Damping => (s.tension_damping_ns_per_m * s.compression_damping_ns_per_m).sqrt() / 1e3,
            Stage::Ratio => s.ratio(),
        }
    }
}

/// A design requirement.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Limit {
    /// Index4 < 0: the suspension must not top out when empty.
    Index4TopOut,
    /// Index5 > −travel: the suspension must not reach the bump stop when full.
    Index5BumpStop,
    /// Index3 below the cap.
    Index3TireLoad,
}

impl Limit {
    pub fn describe(self) -> &'static str {
        match self {
            Limit::Index4TopOut => "Index4 < 0 (tops out, empty)",
            Limit::Index5BumpStop => "Index5 > -travel (bump stop, full)",
            Limit::Index3TireLoad => "Index3 < tire load cap",
        }
    }
}

/// Results of one design at one speed and seed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    pub speed_kmh: f64,
    pub seed: u64,
    pub empty: RunStats,
    pub full: RunStats,
    pub indexes: Indexes,
    /// Either load diverged (NaN or inf): the cell is infeasible and has no indexes.
    pub diverged: bool,
}

/// One sweep point: the design and its cells, speed-major then seed.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    pub index: usize,
    /// The coefficient as given in the file (a, b or r; for a design 1).
    pub coefficient: f64,
    /// The swept value in the stage's unit.
    pub value: f64,
    pub suspension: Suspension,
    pub cells: Vec<Cell>,
    /// Feasible at every speed and every seed.
    pub feasible: bool,
    /// Feasible at every speed, per seed (in the scenario's seed order).
    pub feasible_per_seed: Vec<bool>,
    /// Normalised margin per limit (min over cells; > 0 means met).
    pub margins: Vec<(Limit, f64)>,
    /// Weighted, normalised Index1–3 (the objective; lower is better).
    pub objective: f64,
}

/// A feasible interval of the swept value with the limit that binds at each edge
/// (`None`: the edge is the grid's end).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Range {
    pub low: f64,
    pub high: f64,
    pub low_limit: Option<Limit>,
    pub high_limit: Option<Limit>,
}

/// One finished stage.
#[derive(Debug, Clone, PartialEq)]
pub struct StageResult {
    pub stage: Stage,
    pub points: Vec<Point>,
    /// The reference point the objective is normalised by (coefficient nearest 1).
    pub start: usize,
    /// The chosen point (feasible with the lowest objective, else the least violating).
    pub chosen: usize,
    /// True when at least one point is feasible for every seed.
    pub any_feasible: bool,
    /// Feasible ranges for all seeds together.
    pub ranges: Vec<Range>,
    /// Feasible ranges per seed.
    pub ranges_per_seed: Vec<(u64, Vec<Range>)>,
    /// When nothing is feasible: the limit that binds at the chosen (least violating) point.
    pub binding: Option<Limit>,
}

impl StageResult {
    /// Cells whose simulation diverged (NaN or inf), with their point.
    pub fn diverged(&self) -> impl Iterator<Item = (&Point, &Cell)> {
        self.points.iter().flat_map(|p| p.cells.iter().filter(|c| c.diverged).map(move |c| (p, c)))
    }
}

/// One line naming a diverged run's parameters.
pub fn describe_diverged(stage: Stage, p: &Point, c: &Cell) -> String {
    let s = &p.suspension;
    format!(
        "stage {} point {} (stiffness {:.1} N/mm, tension {:.2} N·s/mm, compression {:.2} N·s/mm) at {} km/h, seed {}: the simulation diverged; the point counts as infeasible and its indexes are null",
        stage.as_str(),
        p.index,
        s.stiffness_n_per_m / 1e3,
        s.tension_damping_ns_per_m / 1e3,
        s.compression_damping_ns_per_m / 1e3,
        c.speed_kmh,
        c.seed
    )
}

/// The whole method's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    pub stages: Vec<StageResult>,
    pub design: Suspension,
}

/// Which runs get time series.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TimeSeries {
    /// Each stage's starting and chosen point, every speed, seed and load.
    Selected,
    /// Every run.
    All,
    /// None.
    None,
}

/// Identifies a traced run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceRun {
    pub stage: Stage,
    pub point: usize,
    /// "start", "chosen", "start+chosen" or "" (other points with `--timeseries all`).
    pub role: &'static str,
    pub suspension: Suspension,
    pub load: Load,
}

/// A block of time series of runs sharing a speed and seed.
pub struct TraceGroup<'a> {
    pub speed_kmh: f64,
    pub seed: u64,
    pub runs: &'a [TraceRun],
    pub block: &'a TraceBlock,
}

/// Receives results in a fixed order: all traces of a stage (group by group), then the stage.
pub trait Sink {
    fn trace(&mut self, group: &TraceGroup) -> anyhow::Result<()>;
    fn stage(&mut self, scenario: &Scenario, stage: &StageResult) -> anyhow::Result<()>;
    fn finish(&mut self, scenario: &Scenario, outcome: &Outcome) -> anyhow::Result<()>;
}

/// Options of a run.
#[derive(Debug, Clone, Copy)]
pub struct Options {
    pub timeseries: TimeSeries,
    /// Keep every n-th sample of the time series.
    pub decimate: usize,
    /// Threads for traced runs (the index sweep uses rayon's pool).
    pub jobs: usize,
}

/// Progress callback: runs done so far.
pub type Progress<'a> = &'a (dyn Fn(u64) + Sync);

/// Runs the scenario's plan through the sinks.
pub fn run(scenario: &Scenario, opts: &Options, sinks: &mut [&mut dyn Sink], progress: Progress) -> anyhow::Result<Outcome> {
    let done = std::sync::atomic::AtomicU64::new(0);
    let tick = |n: u64| progress(done.fetch_add(n, Ordering::Relaxed) + n);
    let mut stages = Vec::new();
    let design = match &scenario.plan {
        Plan::Design(d) => {
            let st = run_stage(scenario, Stage::Design, &[(1.0, *d)], 0, opts, sinks, &tick)?;
            stages.push(st);
            *d
        }
        Plan::Matching { stiffness_coefficients, damping_coefficients, ratios, .. } => {
            let (k0, c0) = (scenario.initial.stiffness_n_per_m, scenario.initial.damping_ns_per_m);
            let pts: Vec<_> = stiffness_coefficients.iter().map(|&a| (a, Suspension::symmetric(k0 * a, c0))).collect();
            let s1 = run_stage(scenario, Stage::Stiffness, &pts, nearest(stiffness_coefficients, 1.0), opts, sinks, &tick)?;
            let k = s1.points[s1.chosen].suspension.stiffness_n_per_m;
            stages.push(s1);
            let pts: Vec<_> = damping_coefficients.iter().map(|&b| (b, Suspension::symmetric(k, c0 * b))).collect();
            let s2 = run_stage(scenario, Stage::Damping, &pts, nearest(damping_coefficients, 1.0), opts, sinks, &tick)?;
            let c = s2.points[s2.chosen].suspension.equivalent_damping_ns_per_m();
            stages.push(s2);
            let pts: Vec<_> = ratios.iter().map(|&r| (r, Suspension::with_ratio(k, c, r))).collect();
            let s3 = run_stage(scenario, Stage::Ratio, &pts, nearest(ratios, 1.0), opts, sinks, &tick)?;
            let d = s3.points[s3.chosen].suspension;
            stages.push(s3);
            d
        }
    };
    let outcome = Outcome { stages, design };
    for s in sinks.iter_mut() {
        s.finish(scenario, &outcome)?;
    }
    Ok(outcome)
}

fn nearest(values: &[f64], target: f64) -> usize {
    (0..values.len()).min_by(|&a, &b| (values[a] - target).abs().total_cmp(&(values[b] - target).abs())).unwrap_or(0)
}

/// Work item of the sweep: one speed, one seed, one batch of runs.
struct Item {
    speed: usize,
    seed: usize,
    runs: Vec<RunSpec>,
    first: usize,
}

#[allow(clippy::too_many_arguments)]
fn run_stage(
    scenario: &Scenario,
    stage: Stage,
    points: &[(f64, Suspension)],
    start: usize,
    opts: &Options,
    sinks: &mut [&mut dyn Sink],
    tick: &(dyn Fn(u64) + Sync),
) -> anyhow::Result<StageResult> {
    // Runs of the stage: point-major, empty then full.
    let specs: Vec<RunSpec> =
        points.iter().flat_map(|&(_, s)| Load::BOTH.map(|load| RunSpec { suspension: s, load })).collect();
    let n_speeds = scenario.speeds_kmh.len();
    let n_seeds = scenario.seeds.len();
    let mut items = Vec::new();
    for speed in 0..n_speeds {
        for seed in 0..n_seeds {
            for (b, chunk) in specs.chunks(LANES).enumerate() {
                items.push(Item { speed, seed, runs: chunk.to_vec(), first: b * LANES });
            }
        }
    }
    // stats[speed][seed][run]
    let mut stats = vec![vec![vec![RunStats::default(); specs.len()]; n_seeds]; n_speeds];
    let traced_all = opts.timeseries == TimeSeries::All;
    if !traced_all {
        let results: Vec<Vec<RunStats>> = items
            .par_iter()
            .map(|it| {
                let r = sim::simulate(
                    &scenario.vehicle,
                    &it.runs,
                    &scenario.road,
                    scenario.speeds_kmh[it.speed] / 3.6,
                    scenario.seeds[it.seed],
                    &scenario.sim,
                );
                tick(it.runs.len() as u64);
                r
            })
            .collect();
        for (it, r) in items.iter().zip(results) {
            stats[it.speed][it.seed][it.first..it.first + r.len()].copy_from_slice(&r);
        }
    }

    // Every point's indexes, feasibility and objective.
    let cells_of = |p: usize, stats: &Vec<Vec<Vec<RunStats>>>| -> Vec<Cell> {
        let mut cells = Vec::new();
        for (si, &speed_kmh) in scenario.speeds_kmh.iter().enumerate() {
            for (ei, &seed) in scenario.seeds.iter().enumerate() {
                let (empty, full) = (stats[si][ei][2 * p], stats[si][ei][2 * p + 1]);
                cells.push(Cell {
                    speed_kmh,
                    seed,
                    empty,
                    full,
                    indexes: Indexes::new(&empty, &full),
                    diverged: empty.diverged || full.diverged,
                });
            }
        }
        cells
    };

    let role = |p: usize, chosen: usize| match (p == start, p == chosen) {
        (true, true) => "start+chosen",
        (true, false) => "start",
        (false, true) => "chosen",
        _ => "",
    };

    if traced_all {
        // Every run traced; the statistics come from the same simulation.
        let groups: Vec<(usize, usize, Vec<usize>)> = items
            .iter()
            .map(|it| (it.speed, it.seed, (it.first..it.first + it.runs.len()).collect()))
            .collect();
        let res = trace_groups(scenario, stage, &specs, &groups, opts, sinks, |p| role(p, usize::MAX), tick)?;
        for ((speed, seed, idx), r) in groups.iter().zip(res) {
            for (j, &i) in idx.iter().enumerate() {
                stats[*speed][*seed][i] = r[j];
            }
        }
    }

    let pts: Vec<Point> = points
        .iter()
        .enumerate()
        .map(|(i, &(coefficient, suspension))| {
            let cells = cells_of(i, &stats);
            Point {
                index: i,
                coefficient,
                value: stage.value(&suspension),
                suspension,
                cells,
                feasible: false,
                feasible_per_seed: vec![],
                margins: vec![],
                objective: 0.0,
            }
        })
        .collect();
    let result = analyse(scenario, stage, pts, start);

    if opts.timeseries == TimeSeries::Selected {
        let mut chosen_pts = vec![result.start];
        if result.chosen != result.start {
            chosen_pts.push(result.chosen);
        }
        let idx: Vec<usize> = chosen_pts.iter().flat_map(|&p| [2 * p, 2 * p + 1]).collect();
        let mut groups = Vec::new();
        for si in 0..n_speeds {
            for ei in 0..n_seeds {
                for chunk in idx.chunks(LANES) {
                    groups.push((si, ei, chunk.to_vec()));
                }
            }
        }
        trace_groups(scenario, stage, &specs, &groups, opts, sinks, |p| role(p, result.chosen), &|_| {})?;
    }
    for s in sinks.iter_mut() {
        s.stage(scenario, &result)?;
    }
    Ok(result)
}

/// Simulates groups of traced runs on `opts.jobs` threads and hands their blocks to the sinks
/// in group order (a bounded channel per group keeps memory bounded).
#[allow(clippy::too_many_arguments)]
fn trace_groups(
    scenario: &Scenario,
    stage: Stage,
    specs: &[RunSpec],
    groups: &[(usize, usize, Vec<usize>)],
    opts: &Options,
    sinks: &mut [&mut dyn Sink],
    role: impl Fn(usize) -> &'static str,
    tick: &(dyn Fn(u64) + Sync),
) -> anyhow::Result<Vec<Vec<RunStats>>> {
    use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
    let next = AtomicUsize::new(0);
    let abort = std::sync::atomic::AtomicBool::new(false);
    let channels: Vec<(SyncSender<TraceBlock>, Receiver<TraceBlock>)> = groups.iter().map(|_| sync_channel(2)).collect();
    let (senders, receivers): (Vec<_>, Vec<_>) = channels.into_iter().unzip();
    let senders: Vec<std::sync::Mutex<Option<SyncSender<TraceBlock>>>> = senders.into_iter().map(|s| std::sync::Mutex::new(Some(s))).collect();
    let results: Vec<std::sync::Mutex<Option<Vec<RunStats>>>> = groups.iter().map(|_| std::sync::Mutex::new(None)).collect();
    let mut outcome: anyhow::Result<()> = Ok(());
    std::thread::scope(|scope| {
        for _ in 0..opts.jobs.max(1).min(groups.len().max(1)) {
            scope.spawn(|| {
                loop {
                    let g = next.fetch_add(1, Ordering::SeqCst);
                    if g >= groups.len() || abort.load(Ordering::SeqCst) {
                        break;
                    }
                    let (si, ei, idx) = &groups[g];
                    let runs: Vec<RunSpec> = idx.iter().map(|&i| specs[i]).collect();
                    let tx = senders[g].lock().expect("sender lock").take().expect("each group is taken once");
                    let r = sim::simulate_traced(
                        &scenario.vehicle,
                        &runs,
                        &scenario.road,
                        scenario.speeds_kmh[*si] / 3.6,
                        scenario.seeds[*ei],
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
        'groups: for (g, rx) in receivers.iter().enumerate() {
            let (si, ei, idx) = &groups[g];
            let runs: Vec<TraceRun> = idx
                .iter()
                .map(|&i| TraceRun { stage, point: i / 2, role: role(i / 2), suspension: specs[i].suspension, load: specs[i].load })
                .collect();
            for block in rx.iter() {
                let group = TraceGroup { speed_kmh: scenario.speeds_kmh[*si], seed: scenario.seeds[*ei], runs: &runs, block: &block };
                for s in sinks.iter_mut() {
                    if let Err(e) = s.trace(&group) {
                        outcome = Err(e);
                        abort.store(true, Ordering::SeqCst);
                        break 'groups;
                    }
                }
            }
        }
        drop(receivers);
    });
    outcome?;
    Ok(results.into_iter().map(|m| m.into_inner().expect("result lock").expect("every group finished")).collect())
}

/// Feasibility, objective, ranges and choice of a stage from its points' cells (the points'
/// `feasible`, `margins` and `objective` are filled in). The report calls this on the rows
/// read back from `indexes.parquet`, so it always agrees with the run.
pub fn analyse(scenario: &Scenario, stage: Stage, mut pts: Vec<Point>, start: usize) -> StageResult {
    let weights = match &scenario.plan {
        Plan::Matching { weights, .. } => *weights,
        Plan::Design(_) => [1.0, 1.0, 1.0],
    };
    evaluate(scenario, &mut pts, start, weights);
    summarise(scenario, stage, pts, start)
}

/// Feasibility, margins and objective of every point.
fn evaluate(scenario: &Scenario, pts: &mut [Point], start: usize, weights: [f64; 3]) {
    let travel = scenario.travel_limit_m;
    let n_seeds = scenario.seeds.len();
    let reference: Vec<[f64; 3]> = pts[start].cells.iter().map(|c| [c.indexes.index1, c.indexes.index2, c.indexes.index3]).collect();
    let wsum: f64 = weights.iter().sum();
    for p in pts.iter_mut() {
        let mut margins = vec![(Limit::Index4TopOut, f64::INFINITY), (Limit::Index5BumpStop, f64::INFINITY)];
        if scenario.tire_load_cap.is_some() {
            margins.push((Limit::Index3TireLoad, f64::INFINITY));
        }
        let mut per_seed = vec![true; n_seeds];
        let mut objective = 0.0;
        let mut n = 0.0;
        for (ci, c) in p.cells.iter().enumerate() {
            let seed_i = ci % n_seeds;
            let m = cell_margins(c, travel, scenario.tire_load_cap);
            for (slot, v) in margins.iter_mut().zip(m.iter()) {
                slot.1 = slot.1.min(*v);
            }
            if m.iter().any(|&v| v <= 0.0) {
                per_seed[seed_i] = false;
            }
            if !c.diverged {
                let r = reference[ci];
                let ix = [c.indexes.index1, c.indexes.index2, c.indexes.index3];
                objective += (0..3).map(|j| weights[j] * if r[j] > 0.0 { ix[j] / r[j] } else { 0.0 }).sum::<f64>() / wsum;
                n += 1.0;
            }
        }
        p.objective = if n > 0.0 { objective / n } else { f64::INFINITY };
        p.feasible = per_seed.iter().all(|&f| f);
        p.feasible_per_seed = per_seed;
        p.margins = margins;
    }
}

/// Normalised margins of one cell, in the order Index4, Index5, [Index3]: > 0 when met.
fn cell_margins(c: &Cell, travel: f64, cap: Option<f64>) -> Vec<f64> {
    if c.diverged {
        return vec![-f64::INFINITY; 2 + cap.is_some() as usize];
    }
    let mut m = vec![-c.indexes.index4 / travel, (c.indexes.index5 + travel) / travel];
    if let Some(cap) = cap {
        m.push((cap - c.indexes.index3) / cap);
    }
    m
}

fn summarise(scenario: &Scenario, stage: Stage, pts: Vec<Point>, start: usize) -> StageResult {
    let any_feasible = pts.iter().any(|p| p.feasible);
    let min_margin = |p: &Point| p.margins.iter().map(|m| m.1).fold(f64::INFINITY, f64::min);
    let (chosen, binding) = if any_feasible {
        let c = (0..pts.len())
            .filter(|&i| pts[i].feasible)
            .min_by(|&a, &b| pts[a].objective.total_cmp(&pts[b].objective))
            .expect("a feasible point exists");
        (c, None)
    } else {
        let c = (0..pts.len()).max_by(|&a, &b| min_margin(&pts[a]).total_cmp(&min_margin(&pts[b]))).unwrap_or(0);
        let bind = pts[c].margins.iter().min_by(|a, b| a.1.total_cmp(&b.1)).map(|m| m.0);
        (c, bind)
    };
    let ranges = feasible_ranges(&pts, |p| p.feasible, |p, l| margin_all(p, l));
    let ranges_per_seed = scenario
        .seeds
        .iter()
        .enumerate()
        .map(|(si, &seed)| {
            let n_seeds = scenario.seeds.len();
            let margin_seed = |p: &Point, l: Limit| -> f64 {
                let li = p.margins.iter().position(|m| m.0 == l).expect("limit present");
                p.cells
                    .iter()
                    .enumerate()
                    .filter(|(ci, _)| ci % n_seeds == si)
                    .map(|(_, c)| cell_margins(c, scenario.travel_limit_m, scenario.tire_load_cap)[li])
                    .fold(f64::INFINITY, f64::min)
            };
            (seed, feasible_ranges(&pts, |p| p.feasible_per_seed[si], margin_seed))
        })
        .collect();
    StageResult { stage, points: pts, start, chosen, any_feasible, ranges, ranges_per_seed, binding }
}

fn margin_all(p: &Point, l: Limit) -> f64 {
    p.margins.iter().find(|m| m.0 == l).map_or(f64::INFINITY, |m| m.1)
}

/// Contiguous feasible runs of grid points, with edges interpolated where the binding limit's
/// margin crosses zero between the last infeasible and the first feasible point.
fn feasible_ranges(pts: &[Point], feasible: impl Fn(&Point) -> bool, margin: impl Fn(&Point, Limit) -> f64) -> Vec<Range> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < pts.len() {
        if !feasible(&pts[i]) {
            i += 1;
            continue;
        }
        let lo = i;
        while i + 1 < pts.len() && feasible(&pts[i + 1]) {
            i += 1;
        }
        let hi = i;
        let (low, low_limit) = if lo == 0 { (pts[0].value, None) } else { edge(&pts[lo - 1], &pts[lo], &margin) };
        let (high, high_limit) =
            if hi + 1 == pts.len() { (pts[hi].value, None) } else { edge(&pts[hi + 1], &pts[hi], &margin) };
        out.push(Range { low, high, low_limit, high_limit });
        i += 1;
    }
    out
}

/// Where the limits violated at `bad` are all met again on the way to `good`: the crossing
/// nearest to `good` among the violated limits, by linear interpolation of their margins.
fn edge(bad: &Point, good: &Point, margin: &impl Fn(&Point, Limit) -> f64) -> (f64, Option<Limit>) {
    let mut best: Option<(f64, Limit)> = None;
    for &(limit, _) in &bad.margins {
        let (mb, mg) = (margin(bad, limit), margin(good, limit));
        if mb > 0.0 {
            continue;
        }
        let t = if mb.is_finite() && mg.is_finite() && mg > mb { mb / (mb - mg) } else { 1.0 };
        let x = bad.value + t.clamp(0.0, 1.0) * (good.value - bad.value);
        let nearer = match best {
            None => true,
            Some((bx, _)) => (x - good.value).abs() < (bx - good.value).abs(),
        };
        if nearer {
            best = Some((x, limit));
        }
    }
    match best {
        Some((x, l)) => (x, Some(l)),
        None => (0.5 * (bad.value + good.value), None),
    }
}
