//! The port the engine emits to: what a sink receives, and in which order. The engine defines
//! it and [`crate::output`] implements it, so the method never depends on its outputs. A sink
//! is given the scenario when it is made; the engine hands it only results.

use std::sync::Arc;

use crate::method::outcome::{Outcome, StageResult};
use crate::method::plan::{Role, Stage};
use crate::sim::TraceBlock;
use crate::vehicle::corner::Corner;
use crate::vehicle::{Axle, Load, Suspension};

/// Identifies a traced run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceRun {
    pub stage: Stage,
    pub point: usize,
    pub role: Role,
    pub suspension: Suspension,
    pub load: Load,
    /// The corner traced: `None` is the quarter car's one corner.
    pub axle: Option<Axle>,
}

/// A block of time series of runs sharing a speed and seed. The block is shared, so a sink
/// that hands it to a thread of its own keeps it without a copy.
pub struct TraceGroup<'a> {
    pub speed_kmh: f64,
    pub seed: u64,
    pub runs: &'a [TraceRun],
    pub block: &'a Arc<TraceBlock>,
    /// The corner's elements (which force signals the block holds).
    pub corner: Corner,
}

/// Receives results in a fixed order: all traces of a stage (group by group), then the stage,
/// then, once, the whole outcome.
pub trait Sink {
    fn trace(&mut self, group: &TraceGroup) -> anyhow::Result<()>;
    fn stage(&mut self, stage: &StageResult) -> anyhow::Result<()>;
    fn finish(&mut self, outcome: &Outcome) -> anyhow::Result<()>;
}
