//! What only the page's figures draw: every point of a sweep, the limits' bounds on the
//! indexes, and the transmissibility of the chosen design. Not part of the JSON.

use crate::look::transmissibility_frequencies_hz;
use crate::method::indexes::engineering_units;
use crate::method::outcome::{Limit, Point};
use crate::scenario::Scenario;
use crate::vehicle::{LinearCorner, PerLoad, Suspension, Transmissibility};

use super::{LoadFreq, load_freq, numeric_cells};

/// Index1–7 of one cell (speed and seed) in table units; NaN where the cell diverged.
#[derive(Debug, Clone)]
pub struct CellIndexes {
    pub speed_kmh: f64,
    pub seed: u64,
    pub values: [f64; 7],
    /// `[damage]`: each counted force's damage over the initial selection's, suspension
    /// empty and full, then tire empty and full (`Cell::relative_damage`); NaN where none.
    pub damage_ratio: [f64; 4],
}

/// One point of a sweep as the figures draw it.
#[derive(Debug, Clone)]
pub struct SweepPoint {
    /// The swept value, in the stage's unit.
    pub value: f64,
    /// By speed, then seed, in numeric order.
    pub cells: Vec<CellIndexes>,
    pub frequency: LoadFreq,
}

impl SweepPoint {
    pub(super) fn of(p: &Point) -> Self {
        Self {
            value: p.value,
            cells: numeric_cells(&p.cells)
                .into_iter()
                .map(|c| CellIndexes {
                    speed_kmh: c.speed_kmh,
                    seed: c.seed,
                    values: if c.diverged {
                        [f64::NAN; 7]
                    } else {
                        engineering_units(&c.indexes)
                    },
                    damage_ratio: c.relative_damage.map(|v| v.unwrap_or(f64::NAN)),
                })
                .collect(),
            frequency: load_freq(p.frequency()),
        }
    }

    /// Index `i` (0-based) at `speed_kmh` and `seed`; NaN when there is no such cell.
    pub fn index_at(&self, i: usize, speed_kmh: f64, seed: u64) -> f64 {
        self.value_at(|c| c.values[i], speed_kmh, seed)
    }

    /// `get` of the cell at `speed_kmh` and `seed`; NaN when there is no such cell.
    pub fn value_at(&self, get: impl Fn(&CellIndexes) -> f64, speed_kmh: f64, seed: u64) -> f64 {
        self.cells
            .iter()
            .find(|c| c.speed_kmh == speed_kmh && c.seed == seed)
            .map_or(f64::NAN, get)
    }
}

/// Which design a response is of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Which {
    Chosen,
    Initial,
}

impl Which {
    pub fn as_str(self) -> &'static str {
        match self {
            Which::Chosen => "chosen",
            Which::Initial => "initial",
        }
    }
}

/// A design's response to road displacement over the frequency grid, per load.
#[derive(Debug, Clone)]
pub struct Response {
    pub design: Which,
    pub loads: PerLoad<Vec<Transmissibility>>,
}

/// The transmissibility of the linearised corner (the damping the mean of tension and
/// compression): the chosen design first, then the initial one when the stages start there.
#[derive(Debug, Clone)]
pub struct TransmissibilityReport {
    pub frequencies_hz: Vec<f64>,
    pub designs: Vec<Response>,
}

pub(super) fn transmissibility(
    scenario: &Scenario,
    design: &Suspension,
    initial: Option<&Suspension>,
) -> TransmissibilityReport {
    let frequencies_hz = transmissibility_frequencies_hz();
    let response = |which, d: &Suspension| Response {
        design: which,
        loads: PerLoad::from_fn(|load| {
            let c = LinearCorner::new(&scenario.vehicle, d, load);
            frequencies_hz
                .iter()
                .map(|&f| c.transmissibility(f))
                .collect()
        }),
    };
    let mut designs = vec![response(Which::Chosen, design)];
    designs.extend(initial.map(|i| response(Which::Initial, i)));
    TransmissibilityReport {
        frequencies_hz,
        designs,
    }
}

/// Per index: the bound the scenario's limits set on it, in table units.
pub(super) fn index_bounds(scenario: &Scenario) -> [Option<f64>; 7] {
    std::array::from_fn(|i| {
        Limit::on_index(scenario, i)
            .and_then(|l| l.bound(scenario))
            .map(|b| b.1)
    })
}
