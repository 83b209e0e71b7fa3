//! What runs: the stages of a scenario, the sweep points of each stage, and the work items
//! (one speed, one seed, one batch of up to [`LANES`] runs) the engine hands to the kernel.
//!
//! A stage's grid depends on the stages before it (the damping stage sweeps around the chosen
//! stiffness), so [`stage_points`] takes the design carried in from the previous stage.

use crate::scenario::{Plan, Scenario};
use crate::sim::{LANES, RunSpec};
use crate::vehicle::{Load, Suspension};

/// The swept parameter of a stage.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Stage {
    #[default]
    Stiffness,
    Damping,
    Ratio,
    Design,
}

impl Stage {
    /// Every stage, in the order they run and are reported.
    pub const ALL: [Stage; 4] = [Stage::Stiffness, Stage::Damping, Stage::Ratio, Stage::Design];

    pub fn as_str(self) -> &'static str {
        match self {
            Stage::Stiffness => "stiffness",
            Stage::Damping => "damping",
            Stage::Ratio => "ratio",
            Stage::Design => "design",
        }
    }

    /// The stage named `s` (as written in the tables).
    pub fn parse(s: &str) -> Option<Stage> {
        Stage::ALL.into_iter().find(|st| st.as_str() == s)
    }

    /// Unit of the swept value as reported.
    pub fn unit(self) -> &'static str {
        match self {
            Stage::Stiffness | Stage::Design => "N/mm",
            Stage::Damping => "N·s/mm",
            Stage::Ratio => "-",
        }
    }

    /// The swept quantity in words.
    pub fn parameter(self) -> &'static str {
        match self {
            Stage::Stiffness | Stage::Design => "stiffness",
            Stage::Damping => "damping (geometric mean of tension and compression)",
            Stage::Ratio => "tension/compression ratio",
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

/// The stages a scenario runs, in order.
pub fn stages(scenario: &Scenario) -> &'static [Stage] {
    match scenario.plan {
        Plan::Matching { .. } => &[Stage::Stiffness, Stage::Damping, Stage::Ratio],
        Plan::Design(_) => &[Stage::Design],
    }
}

/// The grid of one stage: (coefficient as in the file, design) per point, and the starting
/// point (the coefficient nearest 1). `carried` is the design the previous stage chose (for
/// the first stage, the initial selection).
pub struct StagePoints {
    pub points: Vec<(f64, Suspension)>,
    pub start: usize,
}

pub fn stage_points(scenario: &Scenario, stage: Stage, carried: &Suspension) -> StagePoints {
    let c0 = scenario.initial.damping_ns_per_m;
    let grid = |coefficients: &[f64], design: &dyn Fn(f64) -> Suspension| StagePoints {
        points: coefficients.iter().map(|&x| (x, design(x))).collect(),
        start: nearest(coefficients, 1.0),
    };
    match (&scenario.plan, stage) {
        (Plan::Design(d), _) => StagePoints { points: vec![(1.0, *d)], start: 0 },
        (Plan::Matching { stiffness_coefficients, .. }, Stage::Stiffness) => {
            let k0 = scenario.initial.stiffness_n_per_m;
            grid(stiffness_coefficients, &|a| Suspension::symmetric(k0 * a, c0))
        }
        (Plan::Matching { damping_coefficients, .. }, Stage::Damping) => {
            let k = carried.stiffness_n_per_m;
            grid(damping_coefficients, &|b| Suspension::symmetric(k, c0 * b))
        }
        (Plan::Matching { ratios, .. }, Stage::Ratio | Stage::Design) => {
            let (k, c) = (carried.stiffness_n_per_m, carried.equivalent_damping_ns_per_m());
            grid(ratios, &|r| Suspension::with_ratio(k, c, r))
        }
    }
}

/// The design the first stage starts from.
pub fn initial_design(scenario: &Scenario) -> Suspension {
    match &scenario.plan {
        Plan::Design(d) => *d,
        Plan::Matching { .. } => Suspension::symmetric(scenario.initial.stiffness_n_per_m, scenario.initial.damping_ns_per_m),
    }
}

/// Weights of the normalised Index1–3 in the objective.
pub fn weights(scenario: &Scenario) -> [f64; 3] {
    match &scenario.plan {
        Plan::Matching { weights, .. } => *weights,
        Plan::Design(_) => [1.0, 1.0, 1.0],
    }
}

fn nearest(values: &[f64], target: f64) -> usize {
    (0..values.len()).min_by(|&a, &b| (values[a] - target).abs().total_cmp(&(values[b] - target).abs())).unwrap_or(0)
}

/// The runs of a stage: point-major, empty then full (run `2·p` is point `p` empty).
pub fn runs(points: &[(f64, Suspension)]) -> Vec<RunSpec> {
    points.iter().flat_map(|&(_, s)| Load::BOTH.map(|load| RunSpec { suspension: s, load })).collect()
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
    roads(scenario).into_iter().flat_map(|r| all.chunks(LANES).map(move |c| Item { runs: c.to_vec(), ..r.clone() })).collect()
}

/// One item per road realisation (speed, then seed), holding no runs: the order in which a
/// point's traces are kept and handed over.
pub fn roads(scenario: &Scenario) -> Vec<Item> {
    (0..scenario.speeds_kmh.len()).flat_map(|speed| (0..scenario.seeds.len()).map(move |seed| Item { speed, seed, runs: vec![] })).collect()
}
