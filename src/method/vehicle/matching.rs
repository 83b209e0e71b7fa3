//! The graphical matching on two axles (docs/model.md §10.7): stiffness, then damping, then
//! ratio, each stage sweeping its parameter on each axle in the order of `[matching] axles`
//! with the other axle at its current design, judged on the whole vehicle (both axles'
//! limits, the seat's cap), the comfort the seat's (or the body's) and the road holding both
//! axles'. Six sweeps, each a stage of the result; each starts from the one before's choice.
//!
//! The rules that decide a sweep (the share of seeds, the choice, the feasible ranges and
//! the limit at each edge) are the quarter car's own ([`crate::method::outcome`]); this
//! module gives them the vehicle's points.

use std::sync::atomic::AtomicU64;

use super::{
    LoadFigures, PointDesign, VehicleCell, VehicleLimit, compare_damage, damage_reference_of,
    figures_of, judge, simulate,
};
use crate::method::outcome::{
    EdgeSpread, Range, decide, normalised_parts, objective_of, seeds_needed_of, verdict,
};
pub(crate) use crate::method::plan::nearest;
use crate::method::plan::{Role, Stage};
use crate::scenario::two_axle::{Objective, VehicleMatching, VehiclePlan, VehicleScenario};
use crate::vehicle::two_axle::AxleDesigns;
use crate::vehicle::{Axle, AxleParam, Load, Param, Suspension};

/// One design of a sweep (or a map), with its cells and verdict.
#[derive(Debug, Clone, PartialEq)]
pub struct VehiclePoint {
    pub index: usize,
    /// The coefficient as given in the file (a, b or r; a map's x).
    pub coefficient: f64,
    /// A map's y coefficient.
    pub y_coefficient: Option<f64>,
    /// The swept parameter's value in its unit (a map's x).
    pub value: f64,
    pub designs: AxleDesigns,
    /// Speed-major, then seed.
    pub cells: Vec<VehicleCell>,
    /// Feasible under the share rule at every speed.
    pub feasible: bool,
    pub feasible_per_seed: Vec<bool>,
    pub share: f64,
    /// Comfort empty, comfort full and road holding, each normalised by the sweep's start
    /// point and averaged over the cells.
    pub normalised: [f64; 3],
    pub margins: Vec<(VehicleLimit, f64)>,
    /// The weighted sum of `normalised`'s parts (lower is better).
    pub objective: f64,
    /// The linear vehicle empty and full (no stationary RMS).
    pub figures: [LoadFigures; 2],
}

crate::method::outcome::swept!(VehiclePoint, VehicleLimit);

impl VehiclePoint {
    /// The comfort part of the objective: the mean of normalised comfort empty and full.
    pub fn comfort(&self) -> f64 {
        0.5 * (self.normalised[0] + self.normalised[1])
    }

    /// The road-holding part: both axles' normalised Index3, averaged.
    pub fn road_holding(&self) -> f64 {
        self.normalised[2]
    }

    /// With `[damage]`: `axle`'s worst damage ratio to the initial selection's over the
    /// point's cells, loads and forces (`None` where none is known: without `[damage]`, or
    /// where the point diverged everywhere).
    pub fn worst_relative_damage(&self, axle: Axle) -> Option<f64> {
        self.cells
            .iter()
            .filter_map(|c| c.axle(axle).worst_relative_damage())
            .reduce(f64::max)
    }
}

/// One finished sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleStage {
    pub stage: Stage,
    /// The parameter swept (a map: the one along x).
    pub param: AxleParam,
    pub points: Vec<VehiclePoint>,
    /// The reference point (coefficient nearest 1: the design carried in).
    pub start: usize,
    pub chosen: usize,
    pub any_feasible: bool,
    pub ranges: Vec<Range<VehicleLimit>>,
    pub ranges_per_seed: Vec<(u64, Vec<Range<VehicleLimit>>)>,
    /// With nothing feasible: the limit binding at the chosen point.
    pub binding: Option<VehicleLimit>,
    pub edge_spread: Vec<EdgeSpread>,
    /// With nothing feasible: the limits no point of the sweep meets (typically the other
    /// axle's, which this sweep cannot mend); the choice is then the lowest objective among
    /// the points that meet every other limit, if any.
    pub unreachable: Vec<VehicleLimit>,
    /// Whether that rule made the choice (a point met every limit but those); else, with
    /// nothing feasible, the choice is the least violating point.
    pub chosen_among_the_rest: bool,
}

impl VehicleStage {
    /// The axle the sweep varies.
    pub fn axle(&self) -> Axle {
        self.param.axle
    }

    pub fn chosen_point(&self) -> &VehiclePoint {
        &self.points[self.chosen]
    }

    pub fn start_point(&self) -> &VehiclePoint {
        &self.points[self.start]
    }

    pub fn role(&self, p: usize) -> Role {
        Role::of(p == self.start, p == self.chosen)
    }

    /// `stiffness, rear`: the stage and the axle it sweeps.
    pub fn title(&self) -> String {
        format!("{}, {}", self.stage.as_str(), self.axle().as_str())
    }
}

/// The stages' result: the six sweeps and the design they end with.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleMatched {
    pub stages: Vec<VehicleStage>,
    pub designs: AxleDesigns,
}

/// The grid of `stage` on `axle` around the current designs: each point's coefficient and
/// designs (the other axle as it is), and the start point (the coefficient nearest 1).
pub fn sweep_points(
    m: &VehicleMatching,
    stage: Stage,
    axle: Axle,
    current: &AxleDesigns,
) -> (Vec<(f64, AxleDesigns)>, usize) {
    let d = current.get(axle);
    let (coefficients, base): (&[f64], f64) = match stage {
        Stage::Stiffness => (&m.stiffness_coefficients, d.stiffness_n_per_m),
        Stage::Damping => (&m.damping_coefficients, d.mean_damping_ns_per_m()),
        Stage::Ratio => (&m.ratios, 1.0),
        Stage::Design | Stage::Map => unreachable!("the matching sweeps its three stages"),
    };
    let points = coefficients
        .iter()
        .map(|&x| {
            let v = if stage == Stage::Ratio { x } else { base * x };
            (x, current.with(axle, with_param(d, stage.param(), v)))
        })
        .collect();
    // The ratio stage starts at the ratio carried in (1, or a measured damper's own).
    let at = if stage == Stage::Ratio {
        d.ratio()
    } else {
        1.0
    };
    (points, nearest(coefficients, at))
}

/// `d` with one parameter set to `v` in SI units (N/m, N·s/m, or the ratio), the others
/// kept: a stiffness keeps the dampers, a damping the ratio, a ratio the geometric-mean
/// damping. The one place a sweep's or a map's design is made.
pub fn with_param(d: &Suspension, p: Param, v: f64) -> Suspension {
    let (k, c, r) = (d.stiffness_n_per_m, d.mean_damping_ns_per_m(), d.ratio());
    match p {
        Param::Stiffness => Suspension {
            stiffness_n_per_m: v,
            ..*d
        },
        Param::Damping => Suspension::with_ratio(k, v, r),
        Param::Ratio => Suspension::with_ratio(k, c, v),
    }
}

/// One cell's comfort empty and full, and each axle's Index3, as the objective counts them.
fn objective_terms(o: Objective, c: &VehicleCell) -> [f64; 4] {
    let comfort = |l: Load| {
        let st = &c.stats[l];
        match o {
            Objective::Seat => st.seat.map_or(0.0, |x| x.weighted_rms_m_s2),
            Objective::Body => st.rms_cg_acceleration_m_s2,
        }
    };
    [
        comfort(Load::Empty),
        comfort(Load::Full),
        c.axle(Axle::Front).indexes.index3,
        c.axle(Axle::Rear).indexes.index3,
    ]
}

/// A cell's parts of the objective against the same road's cell of the reference point:
/// comfort empty, comfort full, and the mean of both axles' road holding, each normalised.
pub fn parts(o: Objective, c: &VehicleCell, reference: &VehicleCell) -> [f64; 3] {
    // A diverged reference normalises nothing: it counts 0 for every point alike (its table
    // rows are null at both loads, so the report rebuilt from them decides the same).
    if reference.diverged {
        return [0.0; 3];
    }
    let n = normalised_parts(objective_terms(o, c), objective_terms(o, reference));
    [n[0], n[1], 0.5 * (n[2] + n[3])]
}

/// A design's objective against itself, as a design alone is its own start point (the
/// quarter car's `[design]` rows have it so): 1 unless a term of the reference is 0.
pub fn design_objective(s: &VehicleScenario, cells: &[VehicleCell]) -> f64 {
    let cells = cells.iter().filter(|c| !c.diverged).map(|c| (c, c));
    objective_of(cells, |c, r| parts(s.objective, c, r), s.weights).0
}

/// Judges the points of a sweep (or a map) and decides it: every cell's damage against
/// `damage_reference` (the initial selection's cells; `None`: this sweep's start point is
/// the initial selection) and its margins, each point's verdict under the share rule, its
/// objective against the point `start`, its figures, and the sweep's choice and ranges over
/// `values` (the swept value of each point).
pub fn analyse(
    s: &VehicleScenario,
    stage: Stage,
    param: AxleParam,
    mut points: Vec<VehiclePoint>,
    start: usize,
    values: &[f64],
    damage_reference: Option<&[VehicleCell]>,
) -> VehicleStage {
    let limits = VehicleLimit::of(s);
    let n_seeds = s.seeds.len();
    let need = seeds_needed_of(s.feasible_share, n_seeds);
    // The initial selection's cells: the first sweep's (or a map alone's) own start point.
    let damage_reference = damage_reference_of(s, damage_reference.unwrap_or(&points[start].cells));
    for p in &mut points {
        compare_damage(s, &mut p.cells, &damage_reference);
        for c in &mut p.cells {
            judge(s, &limits, c);
        }
    }
    let reference: Vec<VehicleCell> = points[start].cells.clone();
    for p in &mut points {
        (p.objective, p.normalised) = objective_of(
            p.cells.iter().zip(&reference).filter(|(c, _)| !c.diverged),
            |c, r| parts(s.objective, c, r),
            s.weights,
        );
        let v = verdict(
            &limits,
            p.cells.iter().map(|c| (c.margins.as_slice(), c.feasible)),
            n_seeds,
            need,
        );
        p.feasible = v.feasible;
        p.feasible_per_seed = v.per_seed;
        p.share = v.share;
        p.margins = v.margins;
    }
    let d = decide(&points, values, &s.seeds);
    let (mut chosen, mut binding, mut unreachable) = (d.chosen, d.binding, vec![]);
    let mut chosen_among_the_rest = false;
    if !d.any_feasible {
        // Limits no point meets cannot be mended by this sweep: choose on the others.
        let hopeless: Vec<usize> = (0..limits.len())
            .filter(|&li| points.iter().all(|p| p.margins[li].1 <= 0.0))
            .collect();
        let rest_met = |p: &VehiclePoint| {
            p.margins
                .iter()
                .enumerate()
                .all(|(li, m)| hopeless.contains(&li) || m.1 > 0.0)
        };
        if !hopeless.is_empty()
            && let Some(c) = (0..points.len())
                .filter(|&i| rest_met(&points[i]))
                .min_by(|&a, &b| points[a].objective.total_cmp(&points[b].objective))
        {
            chosen = c;
            chosen_among_the_rest = true;
            binding = hopeless
                .iter()
                .min_by(|&&a, &&b| points[c].margins[a].1.total_cmp(&points[c].margins[b].1))
                .map(|&li| limits[li]);
        }
        unreachable = hopeless.iter().map(|&li| limits[li]).collect();
    }
    VehicleStage {
        stage,
        param,
        points,
        start,
        chosen,
        any_feasible: d.any_feasible,
        ranges: d.ranges,
        ranges_per_seed: d.ranges_per_seed,
        binding,
        edge_spread: d.edge_spread,
        unreachable,
        chosen_among_the_rest,
    }
}

/// Where a study's cells come from: for a sweep (its stage and axle) or the map (stage
/// [`Stage::Map`], axle `None`) and its points' designs, each point's cells (speed-major,
/// then seed, as [`simulate`] gives them). The simulation, or a recording's table read back
/// (`suspviz report`).
pub type CellSource<'a, E> =
    dyn Fn(Stage, Option<Axle>, &[PointDesign]) -> PointCells<E> + Sync + 'a;

/// A [`CellSource`]'s answer: per point, its cells.
pub type PointCells<E> = Result<Vec<Vec<VehicleCell>>, E>;

/// The simulation as a [`CellSource`]: each point's design at every speed, seed and load on
/// the current rayon pool.
pub fn simulated<'a>(
    s: &'a VehicleScenario,
    progress: &'a (dyn Fn(u64) + Sync),
    done: &'a AtomicU64,
) -> impl Fn(Stage, Option<Axle>, &[PointDesign]) -> PointCells<std::convert::Infallible> + Sync + 'a
{
    move |_, _, designs| {
        let only: Vec<AxleDesigns> = designs.iter().map(|d| d.2).collect();
        Ok(simulate(s, &only, progress, done))
    }
}

/// The points of `designs` from their `cells` (per design, speed-major then seed, as
/// [`simulate`] gives them: from a [`CellSource`], or gathered from a job array's shards).
pub fn points_with(
    s: &VehicleScenario,
    designs: &[PointDesign],
    cells: Vec<Vec<VehicleCell>>,
    value: impl Fn(&AxleDesigns) -> f64,
) -> Vec<VehiclePoint> {
    use rayon::prelude::*;
    debug_assert_eq!(cells.len(), designs.len(), "one list of cells per design");
    let figures: Vec<[LoadFigures; 2]> = designs
        .par_iter()
        .map(|d| Load::BOTH.map(|l| figures_of(s, &d.2, l, false)))
        .collect();
    designs
        .iter()
        .zip(cells)
        .zip(figures)
        .enumerate()
        .map(
            |(index, ((&(coefficient, y, designs), cells), figures))| VehiclePoint {
                index,
                coefficient,
                y_coefficient: y,
                value: value(&designs),
                designs,
                cells,
                feasible: false,
                feasible_per_seed: vec![],
                share: 0.0,
                normalised: [0.0; 3],
                margins: vec![],
                objective: 0.0,
                figures,
            },
        )
        .collect()
}

/// The stages of `s` with each sweep's cells from `cells` (the simulation, or a table read
/// back): six sweeps, each from the one before's choice, each judged as [`analyse`] judges it.
pub fn run<E>(s: &VehicleScenario, cells: &CellSource<'_, E>) -> Result<Option<VehicleMatched>, E> {
    let VehiclePlan::Matching(m) = &s.plan else {
        return Ok(None);
    };
    let mut current = s.designs;
    let mut stages = Vec::new();
    for stage in [Stage::Stiffness, Stage::Damping, Stage::Ratio] {
        for &axle in &m.axles {
            let param = AxleParam::new(axle, stage.param());
            let (grid, start) = sweep_points(m, stage, axle, &current);
            let designs: Vec<PointDesign> = grid.iter().map(|&(x, d)| (x, None, d)).collect();
            let swept = cells(stage, Some(axle), &designs)?;
            let points = points_with(s, &designs, swept, |d| param.value(d));
            let values: Vec<f64> = points.iter().map(|p| p.value).collect();
            let reference = stages
                .first()
                .map(|f: &VehicleStage| f.start_point().cells.as_slice());
            let st = analyse(s, stage, param, points, start, &values, reference);
            current = st.chosen_point().designs;
            stages.push(st);
        }
    }
    Ok(Some(VehicleMatched {
        stages,
        designs: current,
    }))
}

/// The time series of each sweep's start and chosen point (`--timeseries selected` or
/// `all`): every distinct design among them (at most seven: the initial selection and each
/// sweep's choice) traced in one batch per road kept.
pub struct SweepTraces {
    /// The designs traced, in order; a road's runs are each design's empty then full run.
    pub designs: Vec<AxleDesigns>,
    /// Per sweep: the design number of its start and of its choice.
    pub sweeps: Vec<(usize, usize)>,
    /// Per road kept (speed-major, then seed).
    pub cells: Vec<super::CellTraces>,
}

/// Traces the start and chosen points of `m`'s sweeps (the same bits as their sweeps ran).
pub fn trace_sweeps(
    s: &VehicleScenario,
    m: &VehicleMatched,
    o: super::TraceOptions,
) -> SweepTraces {
    use rayon::prelude::*;
    let mut designs: Vec<AxleDesigns> = Vec::new();
    let mut number = |d: AxleDesigns| match designs.iter().position(|x| *x == d) {
        Some(i) => i,
        None => {
            designs.push(d);
            designs.len() - 1
        }
    };
    let sweeps: Vec<(usize, usize)> = m
        .stages
        .iter()
        .map(|st| {
            (
                number(st.start_point().designs),
                number(st.chosen_point().designs),
            )
        })
        .collect();
    let runs: Vec<crate::sim::two_axle::VehicleRun> = designs
        .iter()
        .flat_map(|&designs| {
            Load::BOTH.map(|load| crate::sim::two_axle::VehicleRun { designs, load })
        })
        .collect();
    let roads: Vec<(usize, usize)> = (0..s.speeds_kmh.len())
        .flat_map(|i| (0..s.seeds.len()).map(move |j| (i, j)))
        .filter(|&(_, j)| super::design::keeps_traces(s, &o, j))
        .collect();
    let cells = roads
        .par_iter()
        .map(|&(i, j)| {
            let sim = super::design::sim_of(s, &runs, i, s.seeds[j]);
            let mut trace = crate::sim::two_axle::VehicleTraceBlock::default();
            sim.traced(o.decimate, |b| {
                trace.append(b);
                Ok(())
            })
            .expect("collecting traces cannot fail");
            super::CellTraces {
                speed_kmh: s.speeds_kmh[i],
                seed: s.seeds[j],
                trace,
            }
        })
        .collect();
    SweepTraces {
        designs,
        sweeps,
        cells,
    }
}
