//! What a map adds to its stage (docs/model.md §9): the region, the limits' zero contours,
//! the outline, the Pareto front, the best point and the comparison with the stages.

use super::rules::{choose, evaluate, feasible_ranges, objective_against};
use super::{Frequency, Limit, Point, Range, StageResult};
use crate::method::plan::{self, Stage};
use crate::scenario::Scenario;
use crate::vehicle::Suspension;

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
pub(super) fn contour(g: &plan::MapGrid, m: &[f64]) -> Vec<Segment> {
    contour_on(&g.x_values, &g.y_values, m)
}

/// [`contour`] on a grid of these x and y values (points x-major).
pub(crate) fn contour_on(xs: &[f64], ys: &[f64], m: &[f64]) -> Vec<Segment> {
    let (nx, ny) = (xs.len(), ys.len());
    let v = |i: usize, j: usize| m[i * ny + j].clamp(-1e6, 1e6);
    let at = |i: usize, j: usize| (xs[i], ys[j]);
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
pub(super) fn outline(g: &plan::MapGrid, feasible: &[bool]) -> Vec<Segment> {
    outline_on(&g.x_values, &g.y_values, feasible)
}

/// [`outline`] on a grid of these x and y values (points x-major).
pub(crate) fn outline_on(xs: &[f64], ys: &[f64], feasible: &[bool]) -> Vec<Segment> {
    let (nx, ny) = (xs.len(), ys.len());
    let (ex, ey) = (cell_edges(xs), cell_edges(ys));
    let f = |i: isize, j: isize| {
        i >= 0
            && j >= 0
            && (i as usize) < nx
            && (j as usize) < ny
            && feasible[i as usize * ny + j as usize]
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

/// The feasible points no other feasible point beats in every part of `key` (comfort, road
/// holding, and with `[damage]` the relative damage), by ascending first part.
pub(crate) fn pareto<P, const N: usize>(
    pts: &[P],
    feasible: impl Fn(&P) -> bool,
    key: impl Fn(&P) -> [f64; N],
) -> Vec<usize> {
    let feasible: Vec<usize> = (0..pts.len()).filter(|&i| feasible(&pts[i])).collect();
    // Each point's key once: the comparison below is of every pair.
    let keys: Vec<[f64; N]> = pts.iter().map(key).collect();
    let mut pareto: Vec<usize> = feasible
        .iter()
        .copied()
        .filter(|&i| {
            let a = &keys[i];
            !feasible.iter().any(|&k| {
                let b = &keys[k];
                b.iter().zip(a).all(|(b, a)| b <= a) && b.iter().zip(a).any(|(b, a)| b < a)
            })
        })
        .collect();
    pareto.sort_by(|&a, &b| keys[a][0].total_cmp(&keys[b][0]).then(a.cmp(&b)));
    pareto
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
    let reference = super::rules::damage_reference(scenario, &pts, start, previous);
    evaluate(scenario, &mut pts, start, weights, &reference);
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
    // With [damage] the front has a third axis: a point that loads the parts less is not
    // beaten by one that only rides better (a point without any is infeasible: it diverged).
    let pareto = if pts.iter().any(|p| p.relative_damage().is_some()) {
        pareto(
            &pts,
            |p| p.feasible,
            |p| {
                [
                    p.comfort(),
                    p.road_holding(),
                    p.relative_damage().unwrap_or(f64::INFINITY),
                ]
            },
        )
    } else {
        pareto(&pts, |p| p.feasible, |p| [p.comfort(), p.road_holding()])
    };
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
