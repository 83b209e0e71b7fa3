//! Where a batch takes its road from: the generator, or a tape recorded once and replayed
//! to every batch on the same road.

use std::sync::Arc;

use super::{BLOCK, SimConfig};
use crate::road::{Road, RoadGen, RoadStep};

/// A road realisation recorded once, step by step, and replayed by any number of batches: the
/// values its generator gives every batch, so the same bits, made once instead of once per
/// batch (a stage or map with many points has many batches on each road).
pub struct RoadTape {
    pub(super) steps: Vec<RoadStep>,
    pub(super) dt: f64,
}

impl RoadTape {
    /// The whole road of a run at `speed_m_s` and `seed`, as [`simulate`] generates it.
    pub fn record(road: impl Into<Road>, speed_m_s: f64, seed: u64, cfg: &SimConfig) -> Self {
        let mut g = RoadGen::new(road, speed_m_s, cfg.dt_s, seed);
        let mut steps = vec![RoadStep::default(); cfg.steps() as usize];
        for block in steps.chunks_mut(BLOCK) {
            g.fill(block);
        }
        RoadTape { steps, dt: g.dt() }
    }

    /// A tape of given steps at the step `dt` (a road made elsewhere, e.g. delayed).
    pub fn from_steps(steps: Vec<RoadStep>, dt: f64) -> Self {
        RoadTape { steps, dt }
    }

    /// The recorded steps.
    pub fn road_steps(&self) -> &[RoadStep] {
        &self.steps
    }

    /// Steps on the tape.
    pub fn steps(&self) -> usize {
        self.steps.len()
    }
}

/// Where a batch takes its road from: a generator, a tape and the next step on it, or
/// (stepping in step behind another batch on the same road, at step `dt`) that batch.
pub(super) enum Feed {
    Gen(Box<RoadGen>),
    Tape(Arc<RoadTape>, usize),
    Led(f64),
}

impl From<RoadGen> for Feed {
    fn from(g: RoadGen) -> Self {
        Feed::Gen(Box::new(g))
    }
}

impl Feed {
    pub(super) fn dt(&self) -> f64 {
        match self {
            Feed::Gen(g) => g.dt(),
            Feed::Tape(t, _) => t.dt,
            Feed::Led(dt) => *dt,
        }
    }

    pub(super) fn fill(&mut self, out: &mut [RoadStep]) {
        match self {
            Feed::Gen(g) => g.fill(out),
            Feed::Tape(t, at) => {
                out.copy_from_slice(&t.steps[*at..*at + out.len()]);
                *at += out.len();
            }
            Feed::Led(_) => unreachable!("a led batch steps on its leader's road"),
        }
    }
}
