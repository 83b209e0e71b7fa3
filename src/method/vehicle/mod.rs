//! The two-axle vehicle's method (docs/model.md §10): a design evaluated at every speed,
//! seed and load (design), the limits it is judged by (limit), and the matching: each
//! stage's sweep on each axle in turn, judged on the whole vehicle (matching).

mod design;
mod limit;
pub mod map;
pub mod matching;

pub use design::*;
pub use limit::VehicleLimit;

use std::sync::atomic::AtomicU64;

use crate::scenario::two_axle::VehicleScenario;
use crate::vehicle::two_axle::AxleDesigns;

/// One point of a sweep or a map: its swept (x) coefficient, its y coefficient on a map, and
/// the two axles' designs it stands for.
pub type PointDesign = (f64, Option<f64>, AxleDesigns);

/// What a two-axle plan decides before its design is evaluated whole: the stages and the
/// map, where the scenario has them.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct VehicleStudy {
    pub matched: Option<matching::VehicleMatched>,
    pub map: Option<(matching::VehicleStage, map::VehicleMap)>,
}

impl VehicleStudy {
    /// Runs the stages, then the map around their choice, on the current rayon pool.
    pub fn run(s: &VehicleScenario, progress: &(dyn Fn(u64) + Sync), done: &AtomicU64) -> Self {
        let Ok(study) = Self::run_from(s, &matching::simulated(s, progress, done));
        study
    }

    /// The stages, then the map around their choice, each sweep's and the map's cells from
    /// `cells`: the simulation, or a recording's table read back, decided the same way.
    pub fn run_from<E>(
        s: &VehicleScenario,
        cells: &matching::CellSource<'_, E>,
    ) -> Result<Self, E> {
        let matched = matching::run(s, cells)?;
        let map = map::run(s, matched.as_ref(), cells)?;
        Ok(VehicleStudy { matched, map })
    }

    /// The design the plan ends with: the stages' choice, else the map's best point, else
    /// the design given.
    pub fn design(&self, s: &VehicleScenario) -> AxleDesigns {
        match (&self.matched, &self.map) {
            (Some(m), _) => m.designs,
            (None, Some((st, _))) => st.chosen_point().designs,
            (None, None) => s.designs,
        }
    }

    /// `s` with the design the plan ends with in place of its own: the scenario that design
    /// is evaluated and reported with.
    pub fn evaluated(&self, s: &VehicleScenario) -> VehicleScenario {
        VehicleScenario {
            designs: self.design(s),
            ..s.clone()
        }
    }

    /// The sweep whose start point is the initial selection: the first sweep, else a map
    /// alone (`None`: a design alone).
    fn initial_sweep(&self) -> Option<&matching::VehicleStage> {
        match (&self.matched, &self.map) {
            (Some(m), _) => m.stages.first(),
            (None, Some((st, _))) => Some(st),
            (None, None) => None,
        }
    }

    /// The initial selection's cells, which each axle's relative damage is measured
    /// against.
    pub fn damage_reference(&self) -> Option<&[VehicleCell]> {
        self.initial_sweep()
            .map(|st| st.start_point().cells.as_slice())
    }

    /// The initial selection's point: its sweep's stage and the point's number there, and
    /// its designs.
    pub fn initial_point(&self) -> Option<(crate::method::plan::Stage, usize, AxleDesigns)> {
        self.initial_sweep()
            .map(|st| (st.stage, st.start, st.start_point().designs))
    }

    /// The cells of the design the plan ends with, where a sweep or the map ran it.
    pub fn design_cells(&self) -> Option<&[VehicleCell]> {
        match (&self.matched, &self.map) {
            (Some(m), _) => m.stages.last().map(|st| st.chosen_point().cells.as_slice()),
            (None, Some((st, _))) => Some(st.chosen_point().cells.as_slice()),
            (None, None) => None,
        }
    }
}
