//! A map of a two-axle vehicle (docs/model.md §10.8): two of the six axle parameters over
//! their grids, the others at the stages' choice (or the initial selection), every point
//! judged as a sweep's are; then the joint feasible region column by column, each limit's
//! zero contour (labelled with its axle), the line of equal front and rear full-load partial
//! frequency, the Pareto front, the best point and the stages' path.

use super::matching::{
    VehicleMatched, VehiclePoint, VehicleStage, analyse, nearest, points_with, with_param,
};
use super::{PointDesign, VehicleLimit};
use crate::method::outcome::{Range, Segment, contour_on, feasible_ranges, outline_on, pareto};
use crate::method::plan::Stage;
use crate::scenario::two_axle::{AxleInitial, VehicleMapSpec, VehicleScenario};
use crate::vehicle::two_axle::AxleDesigns;
use crate::vehicle::{Axle, AxleParam, Param};

/// What a map adds to its stage; its points are x-major (`i·ny + j`).
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleMap {
    pub x: AxleParam,
    pub y: AxleParam,
    pub x_coefficients: Vec<f64>,
    pub y_coefficients: Vec<f64>,
    /// In the parameters' units.
    pub x_values: Vec<f64>,
    pub y_values: Vec<f64>,
    /// The four parameters not mapped and their values, in their units.
    pub fixed: Vec<(AxleParam, f64)>,
    pub feasible_fraction: f64,
    /// Per x value: the feasible y intervals with the limit at each edge.
    pub columns: Vec<Vec<Range<VehicleLimit>>>,
    pub pareto: Vec<usize>,
    /// Per limit: where its margin crosses zero.
    pub contours: Vec<(VehicleLimit, Vec<Segment>)>,
    /// The feasible region's outline.
    pub outline: Vec<Segment>,
    /// Where the rear's full-load partial frequency equals the front's.
    pub equal_frequency: Vec<Segment>,
    /// With stages: the initial design and each sweep's choice, in the axes' units.
    pub path: Vec<(f64, f64)>,
    /// With `[damage]`, per point: the worst pseudo-damage ratio to the initial selection's
    /// over both axles, speeds, seeds, loads and forces (the layer `limits.relative_damage`
    /// bounds; `None` where the point diverged everywhere); empty without.
    pub relative_damage: Vec<Option<f64>>,
}

/// A coefficient of `p` as the grids take it, in SI: `k0·a`, `c0·b`, or the ratio itself.
fn si(i: &AxleInitial, p: AxleParam, a: f64) -> f64 {
    let x = i.get(p.axle);
    match p.param {
        Param::Stiffness => x.stiffness_n_per_m * a,
        Param::Damping => x.damping_ns_per_m * a,
        Param::Ratio => a,
    }
}

/// The map's designs around `carried` (x-major, each with its x and y coefficient) and its
/// start: the point nearest the initial selection (coefficients nearest 1, a ratio nearest
/// the axle's initial one).
pub fn map_designs(
    m: &VehicleMapSpec,
    i: &AxleInitial,
    carried: &AxleDesigns,
) -> (Vec<PointDesign>, usize) {
    let mut base = *carried;
    for &(p, v) in &m.fixed {
        let d = with_param(base.get(p.axle), p.param, si(i, p, v));
        base = base.with(p.axle, d);
    }
    let mut out = Vec::with_capacity(m.points());
    for &a in &m.x_coefficients {
        for &b in &m.y_coefficients {
            let mut d = base;
            for (p, c) in [(m.x, a), (m.y, b)] {
                d = d.with(p.axle, with_param(d.get(p.axle), p.param, si(i, p, c)));
            }
            out.push((a, Some(b), d));
        }
    }
    // The reference point: the initial selection, whose ratio is 1 in the paper and a
    // measured damper's own (a ratio axis lists ratios, the others coefficients).
    let reference = |p: AxleParam| match p.param {
        Param::Ratio => i.get(p.axle).ratio,
        Param::Stiffness | Param::Damping => 1.0,
    };
    let start = nearest(&m.x_coefficients, reference(m.x)) * m.y_coefficients.len()
        + nearest(&m.y_coefficients, reference(m.y));
    (out, start)
}

/// The designs of the map of `s` (x-major, each with its coefficients) around the stages'
/// choice (`matched`), else the initial selection, and its start; `None` without a `[map]`.
pub fn designs_of(
    s: &VehicleScenario,
    matched: Option<&VehicleMatched>,
) -> Option<(Vec<PointDesign>, usize)> {
    let (m, i) = (s.map.as_ref()?, s.initial.as_ref()?);
    let carried = matched.map_or(s.designs, |m| m.designs);
    Some(map_designs(m, i, &carried))
}

/// The map of `s` around the stages' choice (`matched`), else the initial selection, with its
/// points' cells from `cells` (the simulation, or a table read back); `None` without a
/// `[map]`.
pub fn run<E>(
    s: &VehicleScenario,
    matched: Option<&VehicleMatched>,
    cells: &super::matching::CellSource<'_, E>,
) -> Result<Option<(VehicleStage, VehicleMap)>, E> {
    let Some((designs, start)) = designs_of(s, matched) else {
        return Ok(None);
    };
    let cells = cells(Stage::Map, None, &designs)?;
    Ok(Some(analysed(s, matched, &designs, start, cells)))
}

/// The map of `s` analysed from its points' `cells` (per point of [`designs_of`], speed-major
/// then seed): simulated by [`run`], or gathered from a job array's shards.
pub fn analysed(
    s: &VehicleScenario,
    matched: Option<&VehicleMatched>,
    designs: &[PointDesign],
    start: usize,
    cells: Vec<Vec<super::VehicleCell>>,
) -> (VehicleStage, VehicleMap) {
    let m = s.map.as_ref().expect("a map's scenario");
    let points = points_with(s, designs, cells, |d| m.x.value(d));
    let values: Vec<f64> = points.iter().map(|p| p.value).collect();
    // The relative damage is measured against the initial selection: the stages' start
    // where they ran, else the map's own start point.
    let reference = matched
        .and_then(|m| m.stages.first())
        .map(|f| f.start_point().cells.as_slice());
    let mut st = analyse(s, Stage::Map, m.x, points, start, &values, reference);
    // A map's ranges are per column, not along its point order.
    st.ranges.clear();
    st.ranges_per_seed.clear();
    st.edge_spread.clear();
    let ny = m.y_coefficients.len();
    let x_values: Vec<f64> = st.points.chunks(ny).map(|c| c[0].value).collect();
    let y_values: Vec<f64> = st.points[..ny]
        .iter()
        .map(|p| m.y.value(&p.designs))
        .collect();
    let columns = st
        .points
        .chunks(ny)
        .map(|column| feasible_ranges(column, &y_values, |p| p.feasible, |p, li| p.margins[li].1))
        .collect();
    let feasible: Vec<bool> = st.points.iter().map(|p| p.feasible).collect();
    let limits = VehicleLimit::of(s);
    let contours = limits
        .iter()
        .enumerate()
        .map(|(li, &l)| {
            let margin: Vec<f64> = st.points.iter().map(|p| p.margins[li].1).collect();
            (l, contour_on(&x_values, &y_values, &margin))
        })
        .collect();
    // The rear's full-load partial frequency over the front's, less 1.
    let ratio: Vec<f64> = st
        .points
        .iter()
        .map(|p| p.figures[1].frequency_ratio - 1.0)
        .collect();
    let relative_damage: Vec<Option<f64>> = if s.damage.is_some() {
        st.points.iter().map(worst_damage).collect()
    } else {
        Vec::new()
    };
    let on_map = |d: &AxleDesigns| (m.x.value(d), m.y.value(d));
    let path = matched.map_or(vec![], |mt| {
        let mut path = vec![on_map(&s.designs)];
        path.extend(
            mt.stages
                .iter()
                .map(|st| on_map(&st.chosen_point().designs)),
        );
        path
    });
    let fixed = AxleParam::ALL
        .into_iter()
        .filter(|p| *p != m.x && *p != m.y)
        .map(|p| (p, p.value(&st.points[start].designs)))
        .collect();
    let map = VehicleMap {
        x: m.x,
        y: m.y,
        x_coefficients: m.x_coefficients.clone(),
        y_coefficients: m.y_coefficients.clone(),
        feasible_fraction: feasible.iter().filter(|&&f| f).count() as f64 / feasible.len() as f64,
        columns,
        // With [damage] the front has a third axis: a point that loads the parts less is not
        // dominated by one that is only more comfortable.
        pareto: if relative_damage.is_empty() {
            pareto(
                &st.points,
                |p| p.feasible,
                |p: &VehiclePoint| [p.comfort(), p.road_holding()],
            )
        } else {
            pareto(
                &st.points,
                |p| p.feasible,
                |p: &VehiclePoint| {
                    [
                        p.comfort(),
                        p.road_holding(),
                        relative_damage[p.index].unwrap_or(f64::INFINITY),
                    ]
                },
            )
        },
        relative_damage,
        contours,
        outline: outline_on(&x_values, &y_values, &feasible),
        equal_frequency: contour_on(&x_values, &y_values, &ratio),
        path,
        fixed,
        x_values,
        y_values,
    };
    (st, map)
}

/// A point's worst damage ratio over both axles (`None` where none is known: without
/// `[damage]`, or where the point diverged everywhere).
pub fn worst_damage(p: &VehiclePoint) -> Option<f64> {
    Axle::ALL
        .into_iter()
        .filter_map(|a| p.worst_relative_damage(a))
        .reduce(f64::max)
}

/// The axle whose parameters a map varies: one axle, or `None` for a front × rear map.
pub fn swept_axle(m: &VehicleMap) -> Option<Axle> {
    m.x.common_axle(m.y)
}
