//! The result model: what the engine decides, and what every output only draws (the method
//! of docs/model.md §5).
//!
//! Per stage, per sweep point: the inputs (coefficient, design), each cell's indexes (one
//! speed and seed), its margins to the limits and its verdict, the point's verdict and
//! objective, and the point's frequency-domain summary; per stage, the feasible ranges and
//! the choice. [`analyse`] is the one function that turns cells into that model: the engine
//! calls it on fresh simulation results, the report on the rows read back from
//! `indexes.parquet`, so the two cannot disagree. The feasibility rule is [`cell_margins`].

mod limit;
mod map;
mod rules;

pub use limit::Limit;
pub use map::{MapResult, Segment, analyse_map};
pub(crate) use map::{cell_edges, contour_on, outline_on, pareto};
pub(crate) use rules::{
    Swept, compared_damage_with, damage_against, decide, feasible_ranges, normalised_parts,
    objective_of, seeds_needed_of, swept, verdict,
};
pub use rules::{analyse, cell_margins};

use crate::method::indexes::Indexes;
use crate::method::plan::{self, Stage};
use crate::scenario::Scenario;
use crate::sim::RunStats;
use crate::units::Speed;
use crate::vehicle::{
    Axle, FrequencySummary, LinearCorner, Load, StationaryRms, Suspension, stationary_rms_on,
};

/// Results of one design at one speed and seed.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// The corner the cell describes: `None` is the quarter car's one corner (see
    /// [`crate::vehicle::Layout::corners`]).
    pub axle: Option<Axle>,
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
    /// With `[damage]`: the pseudo-damage per km over the initial selection's at the same
    /// speed and seed (with `speed_shares`: the share-weighted sums over the speeds, this
    /// seed), suspension force empty and full, then tire force empty and full (`None`: not
    /// counted, or no reference yet, as in a shard); set by [`analyse`].
    pub relative_damage: [Option<f64>; 4],
    /// With `damage.speed_shares`: this point's share-weighted pseudo-damage per km over the
    /// speeds at this seed, in [`Cell::relative_damage`]'s order; set by [`analyse`].
    pub duty_damage_per_km: [Option<f64>; 4],
}

impl Cell {
    /// The worst of [`Cell::relative_damage`] over loads and counted forces (what
    /// `limits.relative_damage` caps); `None` where none is known.
    pub fn worst_relative_damage(&self) -> Option<f64> {
        self.relative_damage.into_iter().flatten().reduce(f64::max)
    }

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
            axle: None,
            speed_kmh,
            seed,
            empty,
            full,
            indexes,
            diverged,
            margins: Vec::new(),
            feasible: false,
            relative_damage: [None; 4],
            duty_damage_per_km: [None; 4],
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
                .map(|&v| {
                    corners.map(|c| stationary_rms_on(&scenario.road, &c, Speed::from_kmh(v).m_s()))
                })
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

    /// With `[damage]`: the worst damage ratio to the initial selection's over the point's
    /// cells, loads and counted forces (what `limits.relative_damage` caps; a map's third
    /// Pareto axis); `None` where no cell has one.
    pub fn relative_damage(&self) -> Option<f64> {
        self.cells
            .iter()
            .filter_map(Cell::worst_relative_damage)
            .reduce(f64::max)
    }
}

/// A feasible interval of the swept value with the limit that binds at each edge
/// (`None`: the edge is the grid's end).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Range<L = Limit> {
    pub low: f64,
    pub high: f64,
    pub low_limit: Option<L>,
    pub high_limit: Option<L>,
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
