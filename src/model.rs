//! The result model: what the engine decides, and what every output only draws (the method
//! of docs/model.md §5).
//!
//! Per stage, per sweep point: the inputs (coefficient, design), each cell's indexes (one
//! speed and seed), its margins to the limits and its verdict, the point's verdict and
//! objective, and the point's frequency-domain summary; per stage, the feasible ranges and
//! the choice. [`analyse`] is the one function that turns cells into that model: the engine
//! calls it on fresh simulation results, the report on the rows read back from
//! `indexes.parquet`, so the two cannot disagree. The feasibility rule is [`cell_margins`].

use crate::indexes::Indexes;
use crate::plan::{self, Stage};
use crate::scenario::Scenario;
use crate::sim::RunStats;
use crate::vehicle::{FrequencySummary, LinearCorner, Load, StationaryRms, Suspension, stationary_rms_on};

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
    /// The peak bump-stop force, either load, below `limits.bump_stop_force_n`.
    BumpStopForce,
    /// The time off the ground, either load, below `limits.time_off_ground_s`.
    TimeOffGround,
}

impl Limit {
    /// Every limit, in margin order.
    pub const ALL: [Limit; 5] = [Limit::Index4TopOut, Limit::Index5BumpStop, Limit::Index3TireLoad, Limit::BumpStopForce, Limit::TimeOffGround];

    pub fn describe(self) -> &'static str {
        match self {
            Limit::Index4TopOut => "Index4 < 0 (tops out, empty)",
            Limit::Index5BumpStop => "Index5 > -travel (bump stop, full)",
            Limit::Index3TireLoad => "Index3 < tire load cap",
            Limit::BumpStopForce => "peak bump-stop force < cap (either load)",
            Limit::TimeOffGround => "time off the ground < cap (either load)",
        }
    }

    /// A short name for legends: `Index5 (bump stop)`.
    pub fn short_name(self) -> &'static str {
        match self {
            Limit::Index4TopOut => "Index4 (tops out)",
            Limit::Index5BumpStop => "Index5 (bump stop)",
            Limit::Index3TireLoad => "Index3 (tire load cap)",
            Limit::BumpStopForce => "bump-stop force cap",
            Limit::TimeOffGround => "time off the ground cap",
        }
    }

    /// The index a limit bounds (0 for Index1 … 6 for Index7) and its bound in the units of
    /// the tables (Index4: 0 mm; Index5: −travel mm; Index3: the cap), for drawing; `None`
    /// for the limits that bound no index (the bump-stop force, the time off the ground).
    pub fn bound(self, scenario: &Scenario) -> Option<(usize, f64)> {
        match self {
            Limit::Index4TopOut => Some((3, 0.0)),
            Limit::Index5BumpStop => Some((4, -scenario.travel_limit_m * 1e3)),
            Limit::Index3TireLoad => Some((2, scenario.tire_load_cap.unwrap_or(f64::INFINITY))),
            Limit::BumpStopForce | Limit::TimeOffGround => None,
        }
    }

    /// The cap of a limit that bounds no index, in its unit (N, s).
    pub fn cap(self, scenario: &Scenario) -> Option<f64> {
        match self {
            Limit::BumpStopForce => scenario.bump_stop_force_cap,
            Limit::TimeOffGround => scenario.time_off_ground_cap,
            _ => None,
        }
    }

    /// The limit that bounds index `i` (0-based) in a scenario, if any.
    pub fn on_index(scenario: &Scenario, i: usize) -> Option<Limit> {
        Limit::of(scenario).into_iter().find(|l| l.bound(scenario).is_some_and(|b| b.0 == i))
    }

    /// The limits a scenario checks, in margin order.
    pub fn of(scenario: &Scenario) -> Vec<Limit> {
        Limit::ALL
            .into_iter()
            .filter(|l| match l {
                Limit::Index4TopOut | Limit::Index5BumpStop => true,
                Limit::Index3TireLoad => scenario.tire_load_cap.is_some(),
                Limit::BumpStopForce => scenario.bump_stop_force_cap.is_some(),
                Limit::TimeOffGround => scenario.time_off_ground_cap.is_some(),
            })
            .collect()
    }
}

/// Results of one design at one speed and seed.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    pub speed_kmh: f64,
    pub seed: u64,
    pub empty: RunStats,
    pub full: RunStats,
    pub indexes: Indexes,
    /// Either load diverged (NaN or inf): the cell is infeasible and has no indexes.
    pub diverged: bool,
    /// Normalised margin per limit, in [`Limit::of`] order (> 0 means met); set by [`analyse`].
    pub margins: Vec<f64>,
    /// This speed and seed meets every limit; set by [`analyse`].
    pub feasible: bool,
}

impl Cell {
    /// A cell from the two runs' statistics.
    pub fn new(speed_kmh: f64, seed: u64, empty: RunStats, full: RunStats) -> Self {
        Self::with_indexes(speed_kmh, seed, empty, full, Indexes::new(&empty, &full), empty.diverged || full.diverged)
    }

    /// A cell with given indexes (as read back from a table).
    pub fn with_indexes(speed_kmh: f64, seed: u64, empty: RunStats, full: RunStats, indexes: Indexes, diverged: bool) -> Self {
        Self { speed_kmh, seed, empty, full, indexes, diverged, margins: Vec::new(), feasible: false }
    }

    /// The statistics of one load.
    pub fn stats(&self, load: Load) -> &RunStats {
        match load {
            Load::Empty => &self.empty,
            Load::Full => &self.full,
        }
    }
}

/// Frequency-domain summary of a design: per load the partial and modal frequencies and
/// damping ratios, and per speed the stationary (Lyapunov) RMS on the road's random part.
#[derive(Debug, Clone, PartialEq)]
pub struct Frequency {
    /// Empty, full.
    pub loads: [FrequencySummary; 2],
    /// Per speed of the scenario: empty, full (`None` on deterministic roads).
    pub lyapunov: Vec<[Option<StationaryRms>; 2]>,
}

impl Frequency {
    /// The one place a design's frequency summary is computed.
    pub fn of(scenario: &Scenario, s: &Suspension) -> Self {
        let corners = Load::BOTH.map(|l| LinearCorner::new(&scenario.vehicle, s, l));
        Self {
            loads: corners.map(|c| c.summary()),
            lyapunov: scenario.speeds_kmh.iter().map(|&v| corners.map(|c| stationary_rms_on(&scenario.road, &c, v / 3.6))).collect(),
        }
    }

    pub fn load(&self, load: Load) -> &FrequencySummary {
        &self.loads[load as usize]
    }
}

/// One sweep point: the design, its cells (speed-major, then seed), and its verdict.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    pub index: usize,
    /// The coefficient as given in the file (a, b or r; for a design 1).
    pub coefficient: f64,
    /// The swept value in the stage's unit.
    pub value: f64,
    pub suspension: Suspension,
    pub cells: Vec<Cell>,
    /// Feasible at every speed and every seed; set by [`analyse`].
    pub feasible: bool,
    /// Feasible at every speed, per seed (in the scenario's seed order); set by [`analyse`].
    pub feasible_per_seed: Vec<bool>,
    /// Normalised margin per limit (min over cells; > 0 means met); set by [`analyse`].
    pub margins: Vec<(Limit, f64)>,
    /// Weighted, normalised Index1–3 (the objective; lower is better); set by [`analyse`].
    pub objective: f64,
    /// Set by [`analyse`].
    pub frequency: Option<Frequency>,
}

impl Point {
    /// A point of `stage` before analysis.
    pub fn new(stage: Stage, index: usize, coefficient: f64, suspension: Suspension, cells: Vec<Cell>) -> Self {
        Self {
            index,
            coefficient,
            value: stage.value(&suspension),
            suspension,
            cells,
            feasible: false,
            feasible_per_seed: vec![],
            margins: vec![],
            objective: 0.0,
            frequency: None,
        }
    }

    /// The frequency summary ([`analyse`] always sets it).
    pub fn frequency(&self) -> &Frequency {
        self.frequency.as_ref().expect("analysed points carry their frequency summary")
    }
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

    pub fn chosen_point(&self) -> &Point {
        &self.points[self.chosen]
    }

    pub fn start_point(&self) -> &Point {
        &self.points[self.start]
    }

    /// What point `p` is to the stage.
    pub fn role(&self, p: usize) -> plan::Role {
        plan::Role::of(p == self.start, p == self.chosen)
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

impl Outcome {
    /// The outcome of analysed stages: the design is the last stage's choice.
    pub fn new(stages: Vec<StageResult>) -> Option<Self> {
        let design = stages.last()?.chosen_point().suspension;
        Some(Self { stages, design })
    }
}

/// Margins, verdicts, objective, frequency summary, ranges and choice of a stage from its
/// points' cells. The engine and the report both come through here.
pub fn analyse(scenario: &Scenario, stage: Stage, mut pts: Vec<Point>, start: usize) -> StageResult {
    evaluate(scenario, &mut pts, start, plan::weights(scenario));
    for p in &mut pts {
        p.frequency = Some(Frequency::of(scenario, &p.suspension));
    }
    summarise(scenario, stage, pts, start)
}

/// The feasibility rule: normalised margins of one cell, in [`Limit::of`] order, each > 0
/// when its limit is met. A diverged cell meets none.
pub fn cell_margins(scenario: &Scenario, cell: &Cell) -> Vec<f64> {
    let (indexes, diverged) = (&cell.indexes, cell.diverged);
    let travel = scenario.travel_limit_m;
    // Either load: the worse of empty and full (a missing value counts as 0).
    let worst = |f: fn(&RunStats) -> Option<f64>| f(&cell.empty).unwrap_or(0.0).max(f(&cell.full).unwrap_or(0.0));
    Limit::of(scenario)
        .iter()
        .map(|l| {
            if diverged {
                return -f64::INFINITY;
            }
            match l {
                Limit::Index4TopOut => -indexes.index4 / travel,
                Limit::Index5BumpStop => (indexes.index5 + travel) / travel,
                Limit::Index3TireLoad => {
                    let cap = scenario.tire_load_cap.expect("the cap is set when its limit is checked");
                    (cap - indexes.index3) / cap
                }
                Limit::BumpStopForce => {
                    let cap = scenario.bump_stop_force_cap.expect("the cap is set when its limit is checked");
                    (cap - worst(|s| s.peak_bump_stop_force_n)) / cap
                }
                Limit::TimeOffGround => {
                    let cap = scenario.time_off_ground_cap.expect("the cap is set when its limit is checked");
                    (cap - worst(|s| Some(s.time_off_ground_s))) / cap
                }
            }
        })
        .collect()
}

/// Feasibility, margins and objective of every cell and point.
fn evaluate(scenario: &Scenario, pts: &mut [Point], start: usize, weights: [f64; 3]) {
    let n_seeds = scenario.seeds.len();
    let limits = Limit::of(scenario);
    let reference: Vec<[f64; 3]> = pts[start].cells.iter().map(|c| [c.indexes.index1, c.indexes.index2, c.indexes.index3]).collect();
    let wsum: f64 = weights.iter().sum();
    for p in pts.iter_mut() {
        let mut margins: Vec<(Limit, f64)> = limits.iter().map(|&l| (l, f64::INFINITY)).collect();
        let mut per_seed = vec![true; n_seeds];
        let mut objective = 0.0;
        let mut n = 0.0;
        for (ci, c) in p.cells.iter_mut().enumerate() {
            c.margins = cell_margins(scenario, c);
            c.feasible = !c.margins.iter().any(|&v| v <= 0.0);
            for (slot, v) in margins.iter_mut().zip(&c.margins) {
                slot.1 = slot.1.min(*v);
            }
            if !c.feasible {
                per_seed[ci % n_seeds] = false;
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
    let ranges = feasible_ranges(&pts, |p| p.feasible, |p, li| p.margins[li].1);
    let n_seeds = scenario.seeds.len();
    let ranges_per_seed = scenario
        .seeds
        .iter()
        .enumerate()
        .map(|(si, &seed)| {
            let margin_seed = |p: &Point, li: usize| -> f64 {
                p.cells.iter().enumerate().filter(|(ci, _)| ci % n_seeds == si).map(|(_, c)| c.margins[li]).fold(f64::INFINITY, f64::min)
            };
            (seed, feasible_ranges(&pts, |p| p.feasible_per_seed[si], margin_seed))
        })
        .collect();
    StageResult { stage, points: pts, start, chosen, any_feasible, ranges, ranges_per_seed, binding }
}

/// Contiguous feasible runs of grid points, with edges interpolated where the binding limit's
/// margin crosses zero between the last infeasible and the first feasible point. `margin`
/// gives a point's margin to the limit at position `li` of [`Limit::of`].
fn feasible_ranges(pts: &[Point], feasible: impl Fn(&Point) -> bool, margin: impl Fn(&Point, usize) -> f64) -> Vec<Range> {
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
fn edge(bad: &Point, good: &Point, margin: &impl Fn(&Point, usize) -> f64) -> (f64, Option<Limit>) {
    let mut best: Option<(f64, Limit)> = None;
    for (li, &(limit, _)) in bad.margins.iter().enumerate() {
        let (mb, mg) = (margin(bad, li), margin(good, li));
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
