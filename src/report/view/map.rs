//! The design-space map as the report gives it (docs/model.md §9).

use serde::Serialize;

use crate::method::outcome::{Limit, Point, Segment, StageResult};
use crate::scenario::Scenario;
use crate::vehicle::Suspension;

use super::pairs;

/// One point of a map as the report gives it.
#[derive(Debug, Clone, Serialize)]
pub struct MapPoint {
    pub x: f64,
    pub y: f64,
    pub stiffness_n_per_mm: f64,
    pub tension_damping_ns_per_mm: f64,
    pub compression_damping_ns_per_mm: f64,
    pub ratio: f64,
    pub feasible: bool,
    /// Share of the seeds meeting every limit, at the worst speed.
    pub seed_share: f64,
    pub objective: f64,
    /// Mean of normalised Index1 and Index2.
    pub ride_comfort: f64,
    /// Normalised Index3.
    pub road_holding: f64,
    /// With `[damage]`: the worst damage ratio to the initial selection's (the third Pareto
    /// axis).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub relative_damage: Option<f64>,
}

/// One x of a map: its feasible y intervals and the limit at each edge (null: grid end).
#[derive(Debug, Clone, Serialize)]
pub struct MapColumn {
    pub x: f64,
    pub intervals: Vec<[f64; 2]>,
    pub limits: Vec<[Option<Limit>; 2]>,
}

/// A part of the feasible region's boundary: over `x_from`..`x_to`, its low (or high) y edge
/// is bound by `limit` (null: the grid's end).
#[derive(Debug, Clone, Serialize)]
pub struct BoundaryPart {
    pub edge: &'static str,
    pub x_from: f64,
    pub x_to: f64,
    pub limit: Option<Limit>,
}

/// The stages' path and choice on the map.
#[derive(Debug, Clone, Serialize)]
pub struct SequentialReport {
    /// (x, y) of the initial design and each stage's choice.
    pub path: Vec<[f64; 2]>,
    pub choice: [f64; 2],
    pub feasible: bool,
    /// Normalised by the map's reference point.
    pub objective: f64,
    /// (best − sequential) / sequential × 100: negative when the map's best is better.
    pub best_vs_sequential_percent: Option<f64>,
}

/// The design-space map (docs/model.md §9).
#[derive(Debug, Clone, Serialize)]
pub struct MapReport {
    pub x: &'static str,
    pub x_unit: &'static str,
    pub y: &'static str,
    pub y_unit: &'static str,
    /// The parameter not mapped and its value.
    pub fixed: &'static str,
    pub fixed_unit: &'static str,
    pub fixed_value: f64,
    pub x_values: Vec<f64>,
    pub y_values: Vec<f64>,
    /// Share of the seeds that must meet the limits at each speed.
    pub feasible_share_required: f64,
    /// Share of the grid's points that are feasible.
    pub feasible_fraction: f64,
    pub columns: Vec<MapColumn>,
    pub boundary: Vec<BoundaryPart>,
    /// The point the objective is normalised by: the one nearest the initial selection
    /// (coefficients nearest 1, a ratio axis nearest the initial ratio).
    pub reference: MapPoint,
    /// Feasible with the lowest objective (null: nothing feasible).
    pub best: Option<MapPoint>,
    /// When nothing is feasible: the least violating point and the limit binding there.
    pub least_violating: Option<MapPoint>,
    pub binding_limit: Option<Limit>,
    pub sequential: Option<SequentialReport>,
    /// Ride comfort against road holding (and with `[damage]` the relative damage) among the
    /// feasible points, by ascending comfort.
    pub pareto_front: Vec<MapPoint>,
    /// Every point, x-major: point `i · y_values.len() + j` is at x `i`, y `j`.
    #[serde(skip)]
    pub points: Vec<MapPoint>,
    /// Per limit: where its margin crosses zero, in the axes' units.
    #[serde(skip)]
    pub contours: Vec<(Limit, Vec<Segment>)>,
    /// The feasible region's outline, in the axes' units.
    #[serde(skip)]
    pub outline: Vec<Segment>,
}

impl MapReport {
    /// With `[damage]`: the points have a relative damage (but those that diverged), the
    /// map's third layer and Pareto axis.
    pub fn has_damage(&self) -> bool {
        self.points.iter().any(|p| p.relative_damage.is_some())
    }

    /// The point at x `i`, y `j`.
    pub fn point(&self, i: usize, j: usize) -> &MapPoint {
        &self.points[i * self.y_values.len() + j]
    }
}

fn map_point(st: &StageResult, p: &Point) -> MapPoint {
    let m = st.map.as_ref().expect("a map stage");
    let s = &p.suspension;
    MapPoint {
        x: m.grid.x.value(s),
        y: m.grid.y.value(s),
        stiffness_n_per_mm: s.stiffness_n_per_m / 1e3,
        tension_damping_ns_per_mm: s.tension_damping_ns_per_m / 1e3,
        compression_damping_ns_per_mm: s.compression_damping_ns_per_m / 1e3,
        ratio: s.ratio(),
        feasible: p.feasible,
        seed_share: p.share,
        objective: p.objective,
        ride_comfort: p.comfort(),
        road_holding: p.road_holding(),
        relative_damage: p.relative_damage(),
    }
}

/// The boundary's parts: consecutive x values whose lowest interval's low edge (or highest
/// interval's high edge) is bound by the same limit.
fn boundary(columns: &[MapColumn]) -> Vec<BoundaryPart> {
    let mut parts: Vec<BoundaryPart> = Vec::new();
    for edge in ["low", "high"] {
        let mut open: Option<BoundaryPart> = None;
        for c in columns {
            let limit = match edge {
                "low" => c.limits.first().map(|l| l[0]),
                _ => c.limits.last().map(|l| l[1]),
            };
            match (limit, open.as_mut()) {
                (Some(l), Some(part)) if part.limit == l => part.x_to = c.x,
                (Some(l), _) => {
                    parts.extend(open.take());
                    open = Some(BoundaryPart {
                        edge,
                        x_from: c.x,
                        x_to: c.x,
                        limit: l,
                    });
                }
                (None, _) => parts.extend(open.take()),
            }
        }
        parts.extend(open);
    }
    parts
}

/// The map stage `st` as the report gives it.
pub fn map_report(scenario: &Scenario, st: &StageResult) -> MapReport {
    let m = st.map.as_ref().expect("a map stage");
    let g = &m.grid;
    let columns: Vec<MapColumn> = m
        .columns
        .iter()
        .zip(&g.x_values)
        .map(|(c, &x)| MapColumn {
            x,
            intervals: pairs(c),
            limits: c.iter().map(|r| [r.low_limit, r.high_limit]).collect(),
        })
        .collect();
    let best = st.any_feasible.then(|| map_point(st, st.chosen_point()));
    MapReport {
        x: g.x.as_str(),
        x_unit: g.x.unit(),
        y: g.y.as_str(),
        y_unit: g.y.unit(),
        fixed: g.fixed.0.as_str(),
        fixed_unit: g.fixed.0.unit(),
        fixed_value: g.fixed.1,
        x_values: g.x_values.clone(),
        y_values: g.y_values.clone(),
        feasible_share_required: scenario.feasible_share,
        feasible_fraction: m.feasible_fraction,
        boundary: boundary(&columns),
        columns,
        reference: map_point(st, st.start_point()),
        least_violating: (!st.any_feasible).then(|| map_point(st, st.chosen_point())),
        binding_limit: st.binding,
        sequential: m.sequential.as_ref().map(|q| {
            let on_map = |s: &Suspension| [g.x.value(s), g.y.value(s)];
            SequentialReport {
                path: q.path.iter().map(|p| [p.0, p.1]).collect(),
                choice: on_map(&q.design),
                feasible: q.feasible,
                objective: q.objective,
                best_vs_sequential_percent: best
                    .as_ref()
                    .map(|b| (b.objective - q.objective) / q.objective * 100.0),
            }
        }),
        best,
        pareto_front: m
            .pareto
            .iter()
            .map(|&i| map_point(st, &st.points[i]))
            .collect(),
        points: st.points.iter().map(|p| map_point(st, p)).collect(),
        contours: m.contours.clone(),
        outline: m.outline.clone(),
    }
}
