//! The result model: what the engine decides, and what every output only draws (the method
//! of docs/model.md §5).
//!
//! Per stage, per sweep point: the inputs (coefficient, design), each cell's indexes (one
//! speed and seed), its margins to the limits and its verdict, the point's verdict and
//! objective, and the point's frequency-domain summary; per stage, the feasible ranges and
//! the choice. [`analyse`] is the one function that turns cells into that model: the engine
//! calls it on fresh simulation results, the report on the rows read back from
//! `indexes.parquet`, so the two cannot disagree. The feasibility rule is [`cell_margins`].

use crate::method::indexes::Indexes;
use crate::method::plan::{self, Stage};
use crate::scenario::Scenario;
use crate::sim::RunStats;
use crate::vehicle::{
    FrequencySummary, LinearCorner, Load, StationaryRms, Suspension, stationary_rms_on,
};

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
    pub const ALL: [Limit; 5] = [
        Limit::Index4TopOut,
        Limit::Index5BumpStop,
        Limit::Index3TireLoad,
        Limit::BumpStopForce,
        Limit::TimeOffGround,
    ];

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
        Limit::of(scenario)
            .into_iter()
            .find(|l| l.bound(scenario).is_some_and(|b| b.0 == i))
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
        Self::with_indexes(
            speed_kmh,
            seed,
            empty,
            full,
            Indexes::new(&empty, &full),
            empty.diverged || full.diverged,
        )
    }

    /// A cell with given indexes (as read back from a table).
    pub fn with_indexes(
        speed_kmh: f64,
        seed: u64,
        empty: RunStats,
        full: RunStats,
        indexes: Indexes,
        diverged: bool,
    ) -> Self {
        Self {
            speed_kmh,
            seed,
            empty,
            full,
            indexes,
            diverged,
            margins: Vec::new(),
            feasible: false,
        }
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
            lyapunov: scenario
                .speeds_kmh
                .iter()
                .map(|&v| corners.map(|c| stationary_rms_on(&scenario.road, &c, v / 3.6)))
                .collect(),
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
    /// The coefficient as given in the file (a, b or r; for a design 1; a map's x).
    pub coefficient: f64,
    /// A map's y coefficient.
    pub y_coefficient: Option<f64>,
    /// The swept value in the stage's unit (a map's x).
    pub value: f64,
    pub suspension: Suspension,
    pub cells: Vec<Cell>,
    /// Feasible at every speed and every seed; set by [`analyse`].
    pub feasible: bool,
    /// Feasible at every speed, per seed (in the scenario's seed order); set by [`analyse`].
    pub feasible_per_seed: Vec<bool>,
    /// The share of seeds that meet every limit, at the speed where it is lowest; feasible
    /// when at least the scenario's `feasible_share`. Set by [`analyse`].
    pub share: f64,
    /// Index1–3 normalised by the reference point, each averaged over the cells (the parts
    /// of the objective, and a map's comfort and road holding); set by [`analyse`].
    pub normalised: [f64; 3],
    /// Normalised margin per limit (min over cells; > 0 means met); set by [`analyse`].
    pub margins: Vec<(Limit, f64)>,
    /// Weighted, normalised Index1–3 (the objective; lower is better); set by [`analyse`].
    pub objective: f64,
    /// Set by [`analyse`].
    pub frequency: Option<Frequency>,
}

impl Point {
    /// A point of `stage` before analysis.
    pub fn new(
        stage: Stage,
        index: usize,
        coefficient: f64,
        suspension: Suspension,
        cells: Vec<Cell>,
    ) -> Self {
        Self {
            index,
            coefficient,
            y_coefficient: None,
            value: stage.value(&suspension),
            suspension,
            cells,
            feasible: false,
            feasible_per_seed: vec![],
            share: 0.0,
            normalised: [0.0; 3],
            margins: vec![],
            objective: 0.0,
            frequency: None,
        }
    }

    /// The frequency summary ([`analyse`] always sets it).
    pub fn frequency(&self) -> &Frequency {
        self.frequency
            .as_ref()
            .expect("analysed points carry their frequency summary")
    }

    /// Ride comfort on a map's Pareto front: the mean of normalised Index1 and Index2.
    pub fn comfort(&self) -> f64 {
        0.5 * (self.normalised[0] + self.normalised[1])
    }

    /// Road holding on a map's Pareto front: normalised Index3.
    pub fn road_holding(&self) -> f64 {
        self.normalised[2]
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
    /// Per range of `ranges`: the spread of its edges over the seeds (each seed's own range
    /// that overlaps it); empty with one seed.
    pub edge_spread: Vec<EdgeSpread>,
    /// The map's region, front and comparison (stage `map` only).
    pub map: Option<MapResult>,
}

/// Minimum, median and maximum of one edge over the seeds.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Spread {
    pub min: f64,
    pub median: f64,
    pub max: f64,
    /// Seeds with a range there.
    pub seeds: usize,
}

impl Spread {
    /// The spread of the finite values of `v` (`None` when there is none): the one place the
    /// report's edge spreads and the figures' seed bands are computed.
    pub fn of(v: impl IntoIterator<Item = f64>) -> Option<Spread> {
        let mut v: Vec<f64> = v.into_iter().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 {
            v[n / 2]
        } else {
            0.5 * (v[n / 2 - 1] + v[n / 2])
        };
        Some(Spread {
            min: v[0],
            median,
            max: v[n - 1],
            seeds: n,
        })
    }
}

/// The spread over the seeds of one feasible range's edges.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct EdgeSpread {
    pub low: Option<Spread>,
    pub high: Option<Spread>,
}

/// What a map adds to its stage (docs/model.md §9): the points are x-major over `grid`.
#[derive(Debug, Clone, PartialEq)]
pub struct MapResult {
    pub grid: plan::MapGrid,
    /// Share of the grid's points that are feasible.
    pub feasible_fraction: f64,
    /// Per x value: the feasible y intervals, edges interpolated, with the limit binding at
    /// each edge.
    pub columns: Vec<Vec<Range>>,
    /// The feasible points no other feasible point beats in both ride comfort and road
    /// holding, by ascending comfort.
    pub pareto: Vec<usize>,
    /// With `[matching]`: the stages' path and choice on the map.
    pub sequential: Option<Sequential>,
    /// Per limit of [`Limit::of`]: where its margin crosses zero, as segments in the axes'
    /// units (marching squares between the points).
    pub contours: Vec<(Limit, Vec<Segment>)>,
    /// The feasible region's outline: the cell edges (halfway between grid values) between a
    /// feasible and an infeasible point, or the grid's border.
    pub outline: Vec<Segment>,
}

/// A line segment in a map's axes' units.
pub type Segment = [(f64, f64); 2];

/// Where `m` (per point, x-major over `g`) crosses zero: marching squares, linear between
/// neighbouring points; a saddle is resolved by the mean of its four corners.
fn contour(g: &plan::MapGrid, m: &[f64]) -> Vec<Segment> {
    let (nx, ny) = (g.nx(), g.ny());
    let v = |i: usize, j: usize| m[g.point(i, j)].clamp(-1e6, 1e6);
    let at = |i: usize, j: usize| (g.x_values[i], g.y_values[j]);
    let cross = |a: (usize, usize), b: (usize, usize)| {
        let (va, vb) = (v(a.0, a.1), v(b.0, b.1));
        let t = if va != vb { va / (va - vb) } else { 0.5 };
        let (pa, pb) = (at(a.0, a.1), at(b.0, b.1));
        (pa.0 + t * (pb.0 - pa.0), pa.1 + t * (pb.1 - pa.1))
    };
    let mut segments = Vec::new();
    for i in 0..nx.saturating_sub(1) {
        for j in 0..ny.saturating_sub(1) {
            let corners = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            let inside: Vec<bool> = corners.iter().map(|&(a, b)| v(a, b) > 0.0).collect();
            let e: Vec<(f64, f64)> = (0..4)
                .filter(|&k| inside[k] != inside[(k + 1) % 4])
                .map(|k| cross(corners[k], corners[(k + 1) % 4]))
                .collect();
            match e.len() {
                2 => segments.push([e[0], e[1]]),
                4 => {
                    let centre = corners.iter().map(|&(a, b)| v(a, b)).sum::<f64>() > 0.0;
                    if centre == inside[0] {
                        segments.extend([[e[0], e[3]], [e[1], e[2]]]);
                    } else {
                        segments.extend([[e[0], e[1]], [e[2], e[3]]]);
                    }
                }
                _ => {}
            }
        }
    }
    segments
}

/// The cell boundaries of a grid's values: halfway between neighbours, half a step beyond the
/// ends.
pub(crate) fn cell_edges(v: &[f64]) -> Vec<f64> {
    let n = v.len();
    if n == 1 {
        let d = v[0].abs().max(1e-9) * 0.05;
        return vec![v[0] - d, v[0] + d];
    }
    let mut e = vec![v[0] - 0.5 * (v[1] - v[0])];
    e.extend(v.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    e.push(v[n - 1] + 0.5 * (v[n - 1] - v[n - 2]));
    e
}

/// The feasible region's outline (see [`MapResult::outline`]).
fn outline(g: &plan::MapGrid, feasible: &[bool]) -> Vec<Segment> {
    let (nx, ny) = (g.nx(), g.ny());
    let (ex, ey) = (cell_edges(&g.x_values), cell_edges(&g.y_values));
    let f = |i: isize, j: isize| {
        i >= 0
            && j >= 0
            && (i as usize) < nx
            && (j as usize) < ny
            && feasible[g.point(i as usize, j as usize)]
    };
    let mut s = Vec::new();
    for i in 0..nx {
        for j in 0..ny {
            let (ii, jj) = (i as isize, j as isize);
            if !f(ii, jj) {
                continue;
            }
            let (x0, x1, y0, y1) = (ex[i], ex[i + 1], ey[j], ey[j + 1]);
            if !f(ii - 1, jj) {
                s.push([(x0, y0), (x0, y1)]);
            }
            if !f(ii + 1, jj) {
                s.push([(x1, y0), (x1, y1)]);
            }
            if !f(ii, jj - 1) {
                s.push([(x0, y0), (x1, y0)]);
            }
            if !f(ii, jj + 1) {
                s.push([(x0, y1), (x1, y1)]);
            }
        }
    }
    s
}

/// The sequential (three-stage) choice seen on a map.
#[derive(Debug, Clone, PartialEq)]
pub struct Sequential {
    /// (x, y) of the initial design and of each stage's choice, in the axes' units.
    pub path: Vec<(f64, f64)>,
    pub design: Suspension,
    /// Its objective normalised by the map's reference point, as the map's points are.
    pub objective: f64,
    pub feasible: bool,
}

impl StageResult {
    /// Cells whose simulation diverged (NaN or inf), with their point.
    pub fn diverged(&self) -> impl Iterator<Item = (&Point, &Cell)> {
        self.points
            .iter()
            .flat_map(|p| p.cells.iter().filter(|c| c.diverged).map(move |c| (p, c)))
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
    /// The outcome of analysed stages: the design is the last stage's choice (the map's best
    /// point only when the map runs alone; after the stages it is their choice, which the map
    /// compares with its best).
    pub fn new(stages: Vec<StageResult>) -> Option<Self> {
        let design = Self::designing(&stages)?.chosen_point().suspension;
        Some(Self { stages, design })
    }

    /// The stage whose choice is the design.
    pub fn design_stage(&self) -> &StageResult {
        Self::designing(&self.stages).expect("an outcome has at least one stage")
    }

    fn designing(stages: &[StageResult]) -> Option<&StageResult> {
        stages
            .iter()
            .rev()
            .find(|s| s.stage != Stage::Map)
            .or(stages.last())
    }
}

/// Margins, verdicts, objective, frequency summary, ranges and choice of a stage from its
/// points' cells. The engine and the report both come through here.
pub fn analyse(
    scenario: &Scenario,
    stage: Stage,
    mut pts: Vec<Point>,
    start: usize,
) -> StageResult {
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
    let worst = |f: fn(&RunStats) -> Option<f64>| {
        f(&cell.empty)
            .unwrap_or(0.0)
            .max(f(&cell.full).unwrap_or(0.0))
    };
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
                    let cap = scenario
                        .tire_load_cap
                        .expect("the cap is set when its limit is checked");
                    (cap - indexes.index3) / cap
                }
                Limit::BumpStopForce => {
                    let cap = scenario
                        .bump_stop_force_cap
                        .expect("the cap is set when its limit is checked");
                    (cap - worst(|s| s.peak_bump_stop_force_n)) / cap
                }
                Limit::TimeOffGround => {
                    let cap = scenario
                        .time_off_ground_cap
                        .expect("the cap is set when its limit is checked");
                    (cap - worst(|s| Some(s.time_off_ground_s))) / cap
                }
            }
        })
        .collect()
}

/// Seeds that must meet every limit at each speed for a point to be feasible: the scenario's
/// `feasible_share` of them, rounded up (every seed at the default share of 1).
pub fn seeds_needed(scenario: &Scenario) -> usize {
    let n = scenario.seeds.len();
    ((scenario.feasible_share * n as f64 - 1e-9).ceil() as usize).clamp(1, n)
}

/// Feasibility, share, margins and objective of every cell and point.
///
/// A point is feasible when at every speed at least [`seeds_needed`] seeds meet every limit.
/// Its margin to a limit is, at each speed, the margin that many seeds reach (the lowest of
/// all seeds when every seed must meet the limits), and then the lowest over the speeds, so
/// an edge interpolated on margins crosses zero where the share is met.
fn evaluate(scenario: &Scenario, pts: &mut [Point], start: usize, weights: [f64; 3]) {
    let n_seeds = scenario.seeds.len();
    let need = seeds_needed(scenario);
    let limits = Limit::of(scenario);
    let pts_reference: Vec<Cell> = pts[start].cells.clone();
    let wsum: f64 = weights.iter().sum();
    for p in pts.iter_mut() {
        let mut margins: Vec<(Limit, f64)> = limits.iter().map(|&l| (l, f64::INFINITY)).collect();
        let mut per_seed = vec![true; n_seeds];
        let mut objective = 0.0;
        let mut normalised = [0.0; 3];
        let mut n = 0.0;
        for (ci, c) in p.cells.iter_mut().enumerate() {
            c.margins = cell_margins(scenario, c);
            c.feasible = !c.margins.iter().any(|&v| v <= 0.0);
            if need == n_seeds {
                for (slot, v) in margins.iter_mut().zip(&c.margins) {
                    slot.1 = slot.1.min(*v);
                }
            }
            if !c.feasible {
                per_seed[ci % n_seeds] = false;
            }
            if !c.diverged {
                let part = parts(c, &pts_reference[ci]);
                objective += weighted(part, weights, wsum);
                for (v, p) in normalised.iter_mut().zip(part) {
                    *v += p;
                }
                n += 1.0;
            }
        }
        let speeds: Vec<&[Cell]> = p.cells.chunks(n_seeds).collect();
        if need < n_seeds {
            for (li, slot) in margins.iter_mut().enumerate() {
                for cells in &speeds {
                    let mut m: Vec<f64> = cells.iter().map(|c| c.margins[li]).collect();
                    m.sort_by(|a, b| b.total_cmp(a));
                    slot.1 = slot.1.min(m[need - 1]);
                }
            }
        }
        let met: Vec<usize> = speeds
            .iter()
            .map(|cells| cells.iter().filter(|c| c.feasible).count())
            .collect();
        p.share = met
            .iter()
            .map(|&k| k as f64 / n_seeds as f64)
            .fold(1.0, f64::min);
        p.feasible = met.iter().all(|&k| k >= need);
        p.objective = if n > 0.0 {
            objective / n
        } else {
            f64::INFINITY
        };
        p.normalised = if n > 0.0 {
            normalised.map(|v| v / n)
        } else {
            [f64::INFINITY; 3]
        };
        p.feasible_per_seed = per_seed;
        p.margins = margins;
    }
}

/// Index1–3 of `c` normalised by the same cell of the reference point (a part whose
/// reference is not > 0 counts 0): the parts of the objective (docs/model.md §5.4).
fn parts(c: &Cell, reference: &Cell) -> [f64; 3] {
    let r = [
        reference.indexes.index1,
        reference.indexes.index2,
        reference.indexes.index3,
    ];
    let ix = [c.indexes.index1, c.indexes.index2, c.indexes.index3];
    std::array::from_fn(|j| if r[j] > 0.0 { ix[j] / r[j] } else { 0.0 })
}

/// One cell's term of the objective: its weighted parts over the sum of the weights.
fn weighted(parts: [f64; 3], weights: [f64; 3], wsum: f64) -> f64 {
    (0..3).map(|j| weights[j] * parts[j]).sum::<f64>() / wsum
}

/// The objective of cells on the same roads as `reference`'s, as [`evaluate`] computes a
/// point's: the weighted, normalised Index1–3, averaged over the cells that did not diverge.
fn objective_against(cells: &[Cell], reference: &[Cell], weights: [f64; 3]) -> f64 {
    let wsum: f64 = weights.iter().sum();
    let (mut objective, mut n) = (0.0, 0.0);
    for (c, r) in cells.iter().zip(reference).filter(|(c, _)| !c.diverged) {
        objective += weighted(parts(c, r), weights, wsum);
        n += 1.0;
    }
    if n > 0.0 {
        objective / n
    } else {
        f64::INFINITY
    }
}

/// The chosen point (feasible with the lowest objective, else the least violating) and, when
/// nothing is feasible, the limit binding there.
fn choose(pts: &[Point]) -> (usize, Option<Limit>) {
    let min_margin = |p: &Point| p.margins.iter().map(|m| m.1).fold(f64::INFINITY, f64::min);
    if pts.iter().any(|p| p.feasible) {
        let c = (0..pts.len())
            .filter(|&i| pts[i].feasible)
            .min_by(|&a, &b| pts[a].objective.total_cmp(&pts[b].objective))
            .expect("a feasible point exists");
        (c, None)
    } else {
        let c = (0..pts.len())
            .max_by(|&a, &b| min_margin(&pts[a]).total_cmp(&min_margin(&pts[b])))
            .unwrap_or(0);
        let bind = pts[c]
            .margins
            .iter()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|m| m.0);
        (c, bind)
    }
}

/// The margin of point `p` to the limit at `li` over the cells of seed `si` alone.
fn seed_margin(n_seeds: usize, si: usize) -> impl Fn(&Point, usize) -> f64 {
    move |p: &Point, li: usize| {
        p.cells
            .iter()
            .enumerate()
            .filter(|(ci, _)| ci % n_seeds == si)
            .map(|(_, c)| c.margins[li])
            .fold(f64::INFINITY, f64::min)
    }
}

/// Per joint range, the spread over the seeds of their own ranges' edges: each seed's
/// ranges that overlap the joint one, taken together.
fn edge_spread(ranges: &[Range], per_seed: &[(u64, Vec<Range>)]) -> Vec<EdgeSpread> {
    if per_seed.len() < 2 {
        return vec![];
    }
    ranges
        .iter()
        .map(|r| {
            let (mut lows, mut highs) = (Vec::new(), Vec::new());
            for (_, own) in per_seed {
                let over: Vec<&Range> = own
                    .iter()
                    .filter(|o| o.low <= r.high && o.high >= r.low)
                    .collect();
                if let (Some(first), Some(last)) = (over.first(), over.last()) {
                    lows.push(first.low);
                    highs.push(last.high);
                }
            }
            EdgeSpread {
                low: Spread::of(lows),
                high: Spread::of(highs),
            }
        })
        .collect()
}

fn summarise(scenario: &Scenario, stage: Stage, pts: Vec<Point>, start: usize) -> StageResult {
    let any_feasible = pts.iter().any(|p| p.feasible);
    let (chosen, binding) = choose(&pts);
    let values: Vec<f64> = pts.iter().map(|p| p.value).collect();
    let ranges = feasible_ranges(&pts, &values, |p| p.feasible, |p, li| p.margins[li].1);
    let n_seeds = scenario.seeds.len();
    let ranges_per_seed: Vec<(u64, Vec<Range>)> = scenario
        .seeds
        .iter()
        .enumerate()
        .map(|(si, &seed)| {
            (
                seed,
                feasible_ranges(
                    &pts,
                    &values,
                    |p| p.feasible_per_seed[si],
                    seed_margin(n_seeds, si),
                ),
            )
        })
        .collect();
    let edge_spread = edge_spread(&ranges, &ranges_per_seed);
    StageResult {
        stage,
        points: pts,
        start,
        chosen,
        any_feasible,
        ranges,
        ranges_per_seed,
        binding,
        edge_spread,
        map: None,
    }
}

/// A map's stage from its points' cells (x-major over `grid`): verdicts as [`analyse`] gives
/// them, then the feasible region column by column, the Pareto front of the feasible points
/// and, after the stages (`previous`), their path and choice against the map's best point.
pub fn analyse_map(
    scenario: &Scenario,
    mut pts: Vec<Point>,
    start: usize,
    grid: plan::MapGrid,
    previous: &[StageResult],
) -> StageResult {
    let weights = plan::weights(scenario);
    evaluate(scenario, &mut pts, start, weights);
    for (p, pt) in pts.iter_mut().enumerate() {
        let (i, j) = grid.xy(p);
        pt.value = grid.x_values[i];
        pt.y_coefficient = Some(grid.y_coefficients[j]);
        pt.frequency = Some(Frequency::of(scenario, &pt.suspension));
    }
    let (chosen, binding) = choose(&pts);
    let ny = grid.ny();
    let columns = pts
        .chunks(ny)
        .map(|column| {
            feasible_ranges(
                column,
                &grid.y_values,
                |p| p.feasible,
                |p, li| p.margins[li].1,
            )
        })
        .collect();
    let feasible: Vec<usize> = (0..pts.len()).filter(|&i| pts[i].feasible).collect();
    let mut pareto: Vec<usize> = feasible
        .iter()
        .copied()
        .filter(|&i| {
            let (a, b) = (pts[i].comfort(), pts[i].road_holding());
            !feasible.iter().any(|&k| {
                let (c, d) = (pts[k].comfort(), pts[k].road_holding());
                c <= a && d <= b && (c < a || d < b)
            })
        })
        .collect();
    pareto.sort_by(|&a, &b| {
        pts[a]
            .comfort()
            .total_cmp(&pts[b].comfort())
            .then(a.cmp(&b))
    });
    let sequential = previous
        .last()
        .filter(|_| matches!(scenario.plan, crate::scenario::Plan::Matching { .. }))
        .map(|last| {
            let on_map = |s: &Suspension| (grid.x.value(s), grid.y.value(s));
            let mut path = vec![on_map(&previous[0].start_point().suspension)];
            path.extend(
                previous
                    .iter()
                    .map(|st| on_map(&st.chosen_point().suspension)),
            );
            let choice = last.chosen_point();
            Sequential {
                path,
                design: choice.suspension,
                objective: objective_against(&choice.cells, &pts[start].cells, weights),
                feasible: choice.feasible,
            }
        });
    let contours = Limit::of(scenario)
        .into_iter()
        .enumerate()
        .map(|(li, l)| {
            (
                l,
                contour(
                    &grid,
                    &pts.iter().map(|p| p.margins[li].1).collect::<Vec<_>>(),
                ),
            )
        })
        .collect();
    let outline = outline(&grid, &pts.iter().map(|p| p.feasible).collect::<Vec<_>>());
    let map = MapResult {
        feasible_fraction: feasible.len() as f64 / pts.len() as f64,
        grid,
        columns,
        pareto,
        sequential,
        contours,
        outline,
    };
    StageResult {
        stage: Stage::Map,
        any_feasible: !feasible.is_empty(),
        points: pts,
        start,
        chosen,
        ranges: vec![],
        ranges_per_seed: vec![],
        binding,
        edge_spread: vec![],
        map: Some(map),
    }
}

/// Contiguous feasible runs of grid points, with edges interpolated where the binding limit's
/// margin crosses zero between the last infeasible and the first feasible point. `margin`
/// gives a point's margin to the limit at position `li` of [`Limit::of`].
fn feasible_ranges(
    pts: &[Point],
    values: &[f64],
    feasible: impl Fn(&Point) -> bool,
    margin: impl Fn(&Point, usize) -> f64,
) -> Vec<Range> {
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
        let (low, low_limit) = if lo == 0 {
            (values[0], None)
        } else {
            edge(
                (&pts[lo - 1], values[lo - 1]),
                (&pts[lo], values[lo]),
                &margin,
            )
        };
        let (high, high_limit) = if hi + 1 == pts.len() {
            (values[hi], None)
        } else {
            edge(
                (&pts[hi + 1], values[hi + 1]),
                (&pts[hi], values[hi]),
                &margin,
            )
        };
        out.push(Range {
            low,
            high,
            low_limit,
            high_limit,
        });
        i += 1;
    }
    out
}

/// Where the limits violated at `bad` are all met again on the way to `good` (each with its
/// value along the axis): the crossing
/// nearest to `good` among the violated limits, by linear interpolation of their margins.
fn edge(
    (bad, bad_value): (&Point, f64),
    (good, good_value): (&Point, f64),
    margin: &impl Fn(&Point, usize) -> f64,
) -> (f64, Option<Limit>) {
    let mut best: Option<(f64, Limit)> = None;
    for (li, &(limit, _)) in bad.margins.iter().enumerate() {
        let (mb, mg) = (margin(bad, li), margin(good, li));
        if mb > 0.0 {
            continue;
        }
        let t = if mb.is_finite() && mg.is_finite() && mg > mb {
            mb / (mb - mg)
        } else {
            1.0
        };
        let x = bad_value + t.clamp(0.0, 1.0) * (good_value - bad_value);
        let nearer = match best {
            None => true,
            Some((bx, _)) => (x - good_value).abs() < (bx - good_value).abs(),
        };
        if nearer {
            best = Some((x, limit));
        }
    }
    match best {
        Some((x, l)) => (x, Some(l)),
        None => (0.5 * (bad_value + good_value), None),
    }
}
