//! What runs: the stages of a scenario, the sweep points of each stage, and the work items
//! (one speed, one seed, one batch of up to [`LANES`] runs) the engine hands to the kernel.
//!
//! A stage's grid depends on the stages before it (the damping stage sweeps around the chosen
//! stiffness), so [`stage_points`] takes the design carried in from the previous stage.

use crate::scenario::{Plan, Scenario};
use crate::sim::{LANES, RunSpec, RunStats};
use crate::vehicle::{Load, Param, Suspension};

/// The swept parameter of a stage.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Stage {
    #[default]
    Stiffness,
    Damping,
    Ratio,
    Design,
    /// The design-space map (after the stages, if any).
    Map,
}

impl Stage {
    /// Every stage, in the order they run and are reported.
    pub const ALL: [Stage; 5] = [
        Stage::Stiffness,
        Stage::Damping,
        Stage::Ratio,
        Stage::Design,
        Stage::Map,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            Stage::Stiffness => "stiffness",
            Stage::Damping => "damping",
            Stage::Ratio => "ratio",
            Stage::Design => "design",
            Stage::Map => "map",
        }
    }

    /// The stage named `s` (as written in the tables).
    pub fn parse(s: &str) -> Option<Stage> {
        Stage::ALL.into_iter().find(|st| st.as_str() == s)
    }

    /// The parameter the stage sweeps (a design's and a map's x: stiffness, as drawn).
    pub fn param(self) -> Param {
        match self {
            Stage::Stiffness | Stage::Design | Stage::Map => Param::Stiffness,
            Stage::Damping => Param::Damping,
            Stage::Ratio => Param::Ratio,
        }
    }

    /// Unit of the swept value as reported.
    pub fn unit(self) -> &'static str {
        self.param().unit()
    }

    /// The swept quantity in words.
    pub fn parameter(self) -> &'static str {
        self.param().words()
    }

    /// The swept value of a design in the stage's unit.
    pub fn value(self, s: &Suspension) -> f64 {
        self.param().value(s)
    }
}

/// What a traced run is to its stage.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub enum Role {
    /// Another point (traced with `TimeSeries::All`).
    #[default]
    Other,
    /// The stage's starting (reference) point.
    Start,
    /// The stage's chosen point.
    Chosen,
    /// Both at once.
    StartChosen,
}

impl Role {
    pub const ALL: [Role; 4] = [Role::Other, Role::Start, Role::Chosen, Role::StartChosen];

    pub fn of(is_start: bool, is_chosen: bool) -> Role {
        match (is_start, is_chosen) {
            (true, true) => Role::StartChosen,
            (true, false) => Role::Start,
            (false, true) => Role::Chosen,
            (false, false) => Role::Other,
        }
    }

    /// As written in the tables: `start`, `chosen`, `start+chosen`, or empty.
    pub fn as_str(self) -> &'static str {
        match self {
            Role::Other => "",
            Role::Start => "start",
            Role::Chosen => "chosen",
            Role::StartChosen => "start+chosen",
        }
    }

    pub fn parse(s: &str) -> Option<Role> {
        Role::ALL.into_iter().find(|r| r.as_str() == s)
    }

    pub fn is_start(self) -> bool {
        matches!(self, Role::Start | Role::StartChosen)
    }

    pub fn is_chosen(self) -> bool {
        matches!(self, Role::Chosen | Role::StartChosen)
    }
}

/// Which runs get time series.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TimeSeries {
    /// Each stage's starting and chosen point, every speed, seed and load.
    Selected,
    /// Every run.
    All,
    /// None.
    None,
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

/// The stages a scenario runs, in order (the map last).
pub fn stages(scenario: &Scenario) -> Vec<Stage> {
    let stages: &[Stage] = match scenario.plan {
        Plan::Matching { .. } => &[Stage::Stiffness, Stage::Damping, Stage::Ratio],
        Plan::Design(_) => &[Stage::Design],
        Plan::MapOnly { .. } => &[],
    };
    stages
        .iter()
        .copied()
        .chain(scenario.map.as_ref().map(|_| Stage::Map))
        .collect()
}

/// The grid of one stage: (coefficient as in the file, design) per point, and the starting
/// point (the coefficient nearest 1). `carried` is the design the previous stage chose (for
/// the first stage, the initial selection).
pub struct StagePoints {
    pub points: Vec<(f64, Suspension)>,
    pub start: usize,
    /// A map's axes (its points are x-major: point `i·ny + j` is x `i`, y `j`).
    pub map: Option<MapGrid>,
}

/// The grid of a map: its axes' coefficients and values, and the parameter held fixed.
#[derive(Debug, Clone, PartialEq)]
pub struct MapGrid {
    pub x: Param,
    pub y: Param,
    pub x_coefficients: Vec<f64>,
    pub y_coefficients: Vec<f64>,
    /// In the parameter's unit.
    pub x_values: Vec<f64>,
    pub y_values: Vec<f64>,
    /// The parameter not mapped and its value, in its unit.
    pub fixed: (Param, f64),
}

impl MapGrid {
    pub fn nx(&self) -> usize {
        self.x_values.len()
    }

    pub fn ny(&self) -> usize {
        self.y_values.len()
    }

    /// Point number of x `i`, y `j`.
    pub fn point(&self, i: usize, j: usize) -> usize {
        i * self.ny() + j
    }

    /// (x, y) of point `p`.
    pub fn xy(&self, p: usize) -> (usize, usize) {
        (p / self.ny(), p % self.ny())
    }
}

pub fn stage_points(scenario: &Scenario, stage: Stage, carried: &Suspension) -> StagePoints {
    let (c0, r0) = (scenario.initial.damping_ns_per_m, scenario.initial.ratio);
    // The start point: the coefficient nearest 1 (the design carried in), the ratio nearest
    // the one carried in (1 in the paper, a measured damper's own).
    let grid = |coefficients: &[f64], design: &dyn Fn(f64) -> Suspension, at: f64| StagePoints {
        points: coefficients.iter().map(|&x| (x, design(x))).collect(),
        start: nearest(coefficients, at),
        map: None,
    };
    match (&scenario.plan, stage) {
        (_, Stage::Map) => map_points(scenario, carried),
        (Plan::Design(d), _) => StagePoints {
            points: vec![(1.0, *d)],
            start: 0,
            map: None,
        },
        (
            Plan::Matching {
                stiffness_coefficients,
                ..
            },
            Stage::Stiffness,
        ) => {
            let k0 = scenario.initial.stiffness_n_per_m;
            grid(
                stiffness_coefficients,
                &|a| Suspension::with_ratio(k0 * a, c0, r0),
                1.0,
            )
        }
        (
            Plan::Matching {
                damping_coefficients,
                ..
            },
            Stage::Damping,
        ) => {
            let k = carried.stiffness_n_per_m;
            grid(
                damping_coefficients,
                &|b| Suspension::with_ratio(k, c0 * b, r0),
                1.0,
            )
        }
        (Plan::Matching { ratios, .. }, Stage::Ratio | Stage::Design) => {
            // The ratio moves rebound against compression at their geometric mean (which is
            // the arithmetic one of the paper's symmetric start).
            let (k, c) = (carried.stiffness_n_per_m, carried.mean_damping_ns_per_m());
            grid(
                ratios,
                &|r| Suspension::with_ratio(k, c, r),
                carried.ratio(),
            )
        }
        (Plan::MapOnly { .. }, _) => unreachable!("a map-only plan has no stage but the map"),
    }
}

/// The map's grid: every (x, y) pair, the parameter not mapped at its given value, else at
/// the design carried in (the stages' choice, or `k0`, `c0` and ratio 1). Its starting
/// (reference) point is the one nearest the initial selection: coefficients nearest 1, a
/// ratio nearest the initial one (1, or a measured damper's own), as a stage's is.
fn map_points(scenario: &Scenario, carried: &Suspension) -> StagePoints {
    let m = scenario
        .map
        .as_ref()
        .expect("the map stage runs only with a [map]");
    let fixed_param = m.fixed_param();
    let fixed = match m.fixed {
        Some(v) => scenario.initial.value_of(fixed_param, v),
        None => fixed_param.value(carried),
    };
    let grid = MapGrid {
        x: m.x,
        y: m.y,
        x_coefficients: m.x_coefficients.clone(),
        y_coefficients: m.y_coefficients.clone(),
        x_values: m
            .x_coefficients
            .iter()
            .map(|&a| scenario.initial.value_of(m.x, a))
            .collect(),
        y_values: m
            .y_coefficients
            .iter()
            .map(|&a| scenario.initial.value_of(m.y, a))
            .collect(),
        fixed: (fixed_param, fixed),
    };
    let mut points = Vec::with_capacity(m.points());
    for (i, &xa) in m.x_coefficients.iter().enumerate() {
        for (j, _) in m.y_coefficients.iter().enumerate() {
            let mut v = [0.0; 3];
            v[grid.x as usize] = grid.x_values[i];
            v[grid.y as usize] = grid.y_values[j];
            v[fixed_param as usize] = fixed;
            points.push((xa, Suspension::with_ratio(v[0] * 1e3, v[1] * 1e3, v[2])));
        }
    }
    // The reference point: the initial selection, whose ratio is 1 in the paper and a
    // measured damper's own (a ratio axis lists ratios, the others coefficients).
    let reference = |p: Param| match p {
        Param::Ratio => scenario.initial.ratio,
        Param::Stiffness | Param::Damping => 1.0,
    };
    let start = grid.point(
        nearest(&m.x_coefficients, reference(m.x)),
        nearest(&m.y_coefficients, reference(m.y)),
    );
    StagePoints {
        points,
        start,
        map: Some(grid),
    }
}

/// The design the first stage starts from.
pub fn initial_design(scenario: &Scenario) -> Suspension {
    match &scenario.plan {
        Plan::Design(d) => *d,
        Plan::Matching { .. } | Plan::MapOnly { .. } => scenario.initial.design(),
    }
}

/// Weights of the normalised Index1–3 in the objective.
pub fn weights(scenario: &Scenario) -> [f64; 3] {
    match &scenario.plan {
        Plan::Matching { weights, .. } | Plan::MapOnly { weights } => *weights,
        Plan::Design(_) => [1.0, 1.0, 1.0],
    }
}

/// The index of the value nearest `target` (a grid's start point).
pub(crate) fn nearest(values: &[f64], target: f64) -> usize {
    (0..values.len())
        .min_by(|&a, &b| {
            (values[a] - target)
                .abs()
                .total_cmp(&(values[b] - target).abs())
        })
        .unwrap_or(0)
}

/// The runs of a stage: point-major, empty then full (run `2·p` is point `p` empty).
pub fn runs(points: &[(f64, Suspension)]) -> Vec<RunSpec> {
    points
        .iter()
        .flat_map(|&(_, s)| {
            Load::BOTH.map(|load| RunSpec {
                suspension: s,
                load,
            })
        })
        .collect()
}

/// One run of a sweep: a point's design at one load. A sweep's runs are laid out point by
/// point, empty then full, so a batch of an even number of runs holds whole points; this is
/// the one place that layout is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct RunIndex {
    pub point: usize,
    pub load: Load,
}

impl RunIndex {
    pub const fn new(point: usize, load: Load) -> Self {
        RunIndex { point, load }
    }
    /// Both runs of `point`, empty first.
    pub fn of_point(point: usize) -> [RunIndex; 2] {
        Load::BOTH.map(|load| RunIndex { point, load })
    }
    /// Its position in the sweep's list of runs ([`runs`]).
    pub const fn position(self) -> usize {
        Load::BOTH.len() * self.point + self.load as usize
    }
    /// The run at `position` of the sweep's list.
    pub const fn at(position: usize) -> Self {
        let n = Load::BOTH.len();
        RunIndex {
            point: position / n,
            load: Load::BOTH[position % n],
        }
    }
}

/// The statistics of a sweep's runs at every speed and seed (all default until set).
#[derive(Debug, Clone, PartialEq)]
pub struct SweepStats {
    seeds: usize,
    runs: usize,
    stats: Vec<RunStats>,
}

impl SweepStats {
    /// `n_runs` runs at each of the scenario's speeds and seeds.
    pub fn new(scenario: &Scenario, n_runs: usize) -> Self {
        let (speeds, seeds) = (scenario.speeds_kmh.len(), scenario.seeds.len());
        SweepStats {
            seeds,
            runs: n_runs,
            stats: vec![RunStats::default(); speeds * seeds * n_runs],
        }
    }
    fn slot(&self, speed: usize, seed: usize, run: RunIndex) -> usize {
        let at = run.position();
        assert!(seed < self.seeds && at < self.runs, "a run of the sweep");
        (speed * self.seeds + seed) * self.runs + at
    }
    pub fn get(&self, speed: usize, seed: usize, run: RunIndex) -> &RunStats {
        &self.stats[self.slot(speed, seed, run)]
    }
    pub fn set(&mut self, speed: usize, seed: usize, run: RunIndex, stats: RunStats) {
        let at = self.slot(speed, seed, run);
        self.stats[at] = stats;
    }
}

/// A work item: one speed, one seed, a batch of runs (indexes into the stage's runs).
#[derive(Debug, Clone, PartialEq)]
pub struct Item {
    pub speed: usize,
    pub seed: usize,
    pub runs: Vec<usize>,
}

/// Every run of a stage, as batches of at most [`LANES`] runs per speed and seed.
pub fn items(scenario: &Scenario, n_runs: usize) -> Vec<Item> {
    let all: Vec<usize> = (0..n_runs).collect();
    roads(scenario)
        .into_iter()
        .flat_map(|r| {
            all.chunks(LANES).map(move |c| Item {
                runs: c.to_vec(),
                ..r.clone()
            })
        })
        .collect()
}

/// Beyond this many seeds the selected time series are the first seed's alone: a person
/// looks at a realisation or two, and every seed's would make a default run write hundreds of
/// megabytes (`--timeseries all` traces every run of every seed).
pub const SELECTED_TRACES_MAX_SEEDS: usize = 3;

/// Whether the selected time series keep the runs of item `it`'s road: every road, or with
/// more than [`SELECTED_TRACES_MAX_SEEDS`] seeds those of the first seed.
pub fn keeps_traces_of(scenario: &Scenario, it: &Item) -> bool {
    scenario.seeds.len() <= SELECTED_TRACES_MAX_SEEDS || it.seed == 0
}

/// The roads whose selected time series are kept ([`keeps_traces_of`]), in [`roads`] order.
pub fn traced_roads(scenario: &Scenario) -> Vec<Item> {
    roads(scenario)
        .into_iter()
        .filter(|it| keeps_traces_of(scenario, it))
        .collect()
}

/// One item per road realisation (speed, then seed), holding no runs: the order in which a
/// point's traces are kept and handed over.
pub fn roads(scenario: &Scenario) -> Vec<Item> {
    (0..scenario.speeds_kmh.len())
        .flat_map(|speed| {
            (0..scenario.seeds.len()).map(move |seed| Item {
                speed,
                seed,
                runs: vec![],
            })
        })
        .collect()
}
