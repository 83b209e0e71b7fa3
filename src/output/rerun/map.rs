//! `sweeps.rrd`, tab `Map` (docs/model.md §9): one heatmap per index over the two mapped
//! parameters, the objective and the seeds' share, each with the limits' contours (where a
//! margin crosses zero), the feasible region's outline (infeasible cells dimmed), the stages'
//! path and choice, and the map's best point (with `[damage]` also the relative damage); and
//! the Pareto front of ride comfort against road holding.
//!
//! A 2D view has no axes, so each panel draws its own: the canvas is the grid itself (cell
//! `(i, j)` is the unit square at column `i`, row `ny − 1 − j`, so y grows upwards), with tick
//! labels in engineering units along both edges and a colour bar with its scale at the right.

use rerun::external::re_sdk_types::blueprint::archetypes as bpa;
use rerun::external::re_sdk_types::blueprint::components as bpc;
use rerun::external::re_sdk_types::datatypes as dt;
use rerun::{LineStrips2D, Points2D, RecordingStream, TextDocument};

use super::blueprint::Node;
use super::style::{CHOSEN_RUN_COLOR, LIMIT_COLOR, Rgba, START_COLOR, path};
use crate::method::indexes::{INDEX_INFO, engineering_units};
use crate::method::outcome::{Limit, MapResult, Point, Segment, StageResult};
use crate::method::plan::MapGrid;
use crate::scenario::Scenario;
use crate::vehicle::Param;

const OUTLINE_COLOR: Rgba = [255, 255, 255, 255];
const BEST_COLOR: Rgba = [255, 60, 200, 255];
const TEXT_COLOR: Rgba = [220, 220, 220, 255];
/// Colours of the limits' contours, in [`Limit::ALL`] order.
const CONTOUR_COLORS: [Rgba; 6] = [
    LIMIT_COLOR,
    [255, 160, 40, 255],
    [80, 200, 255, 255],
    [255, 110, 180, 255],
    [200, 200, 80, 255],
    [150, 120, 255, 255],
];
/// The side of the Pareto plot's square, in its 2D view's units.
const PARETO_SIDE: f32 = 40.0;
/// Columns between the map and its colour bar, and the bar's width.
const GAP: usize = 2;
const BAR: usize = 2;

/// One quantity drawn over the map: its title and value per point.
struct Panel {
    key: String,
    title: String,
    values: Vec<f64>,
}

fn scale(t: f64) -> Rgba {
    let c = crate::look::scale_color(t);
    [c[0], c[1], c[2], 255]
}

/// The value the limits see: the worst over speeds and seeds (the lowest Index5, the
/// highest of the others).
fn worst(p: &Point, j: usize) -> f64 {
    let v = p
        .cells
        .iter()
        .filter(|c| !c.diverged)
        .map(|c| engineering_units(&c.indexes)[j]);
    if j == 4 {
        v.fold(f64::INFINITY, f64::min)
    } else {
        v.fold(f64::NEG_INFINITY, f64::max)
    }
}

fn fmt(param: Param, v: f64) -> String {
    match param {
        Param::Stiffness => format!("{v:.0}"),
        Param::Damping => format!("{v:.1}"),
        Param::Ratio => format!("{v:.2}"),
    }
}

fn fmt_value(v: f64) -> String {
    let a = v.abs();
    if a >= 100.0 {
        format!("{v:.0}")
    } else if a >= 1.0 {
        format!("{v:.2}")
    } else {
        format!("{v:.4}")
    }
}

/// Canvas position of a point given by its parameter values (continuous along each axis).
fn at(g: &MapGrid, x: f64, y: f64) -> (f32, f32) {
    let pos = |vals: &[f64], v: f64| -> f64 {
        if vals.len() < 2 {
            return 0.5;
        }
        // Piecewise linear over the grid's values (they may not be evenly spaced).
        let k = vals.partition_point(|&a| a < v).clamp(1, vals.len() - 1);
        let (a, b) = (vals[k - 1], vals[k]);
        (k - 1) as f64 + (v - a) / (b - a) + 0.5
    };
    (
        pos(&g.x_values, x) as f32,
        (g.ny() as f64 - pos(&g.y_values, y)) as f32,
    )
}

/// Five tick positions of `n` cells, ends included.
fn ticks(n: usize) -> Vec<usize> {
    let mut t: Vec<usize> = (0..5).map(|k| (k * (n.max(1) - 1) + 2) / 4).collect();
    t.dedup();
    t
}

/// Polylines on the canvas.
type Strips = Vec<Vec<(f32, f32)>>;

/// What every panel of the map draws over its heatmap: the grid, which points are feasible,
/// the limits' contours and the feasible region's outline on the canvas, the axis titles.
struct Canvas<'a> {
    st: &'a StageResult,
    m: &'a MapResult,
    g: &'a MapGrid,
    feasible: Vec<bool>,
    contours: Vec<(Limit, Strips)>,
    edge: Strips,
    xlabel: String,
    ylabel: String,
}

impl<'a> Canvas<'a> {
    fn of(st: &'a StageResult) -> Self {
        let m: &MapResult = st.map.as_ref().expect("a map stage carries its map");
        let g = &m.grid;
        let canvas = |segs: &[Segment]| -> Strips {
            segs.iter()
                .map(|s| vec![at(g, s[0].0, s[0].1), at(g, s[1].0, s[1].1)])
                .collect()
        };
        Self {
            st,
            m,
            g,
            feasible: st.points.iter().map(|p| p.feasible).collect(),
            contours: m
                .contours
                .iter()
                .map(|(l, segs)| (*l, canvas(segs)))
                .collect(),
            edge: canvas(&m.outline),
            xlabel: format!("{} [{}]", g.x.as_str(), g.x.unit()),
            ylabel: format!("{} [{}]", g.y.as_str(), g.y.unit()),
        }
    }
}

/// The quantities drawn over the map: the seven indexes (worst over speeds and seeds), the
/// objective and the seeds' share.
fn panels(st: &StageResult) -> Vec<Panel> {
    let mut panels: Vec<Panel> = INDEX_INFO
        .iter()
        .enumerate()
        .map(|(j, info)| Panel {
            key: info.column.to_string(),
            title: format!(
                "{} · {} [{}] · worst over speeds & seeds",
                info.name(),
                info.title,
                info.symbol
            ),
            values: st.points.iter().map(|p| worst(p, j)).collect(),
        })
        .collect();
    panels.push(Panel {
        key: "objective".into(),
        title: "Objective (weighted, normalised Index1–3; lower is better)".into(),
        values: st.points.iter().map(|p| p.objective).collect(),
    });
    panels.push(Panel {
        key: "seed_share".into(),
        title: "Share of seeds meeting every limit (worst speed)".into(),
        values: st.points.iter().map(|p| p.share).collect(),
    });
    // With [damage]: the layer the relative damage cap bounds (docs/model.md §11.3); a
    // point that diverged everywhere has none and is drawn grey.
    if st.points.iter().any(|p| p.relative_damage().is_some()) {
        panels.push(Panel {
            key: "relative_damage".into(),
            title: "Pseudo-damage over the initial selection's (worst over speeds, seeds, loads, forces)".into(),
            values: st
                .points
                .iter()
                .map(|p| p.relative_damage().unwrap_or(f64::NAN))
                .collect(),
        });
    }
    panels
}

/// Writes the map's tab into the sweeps recording and returns its layout.
pub(super) fn write(
    rec: &RecordingStream,
    scenario: &Scenario,
    st: &StageResult,
) -> anyhow::Result<Node> {
    let canvas = Canvas::of(st);
    let mut views = Vec::new();
    for panel in &panels(st) {
        views.push(Node::View(write_panel(rec, &canvas, panel)?));
    }
    views.push(Node::View(pareto(rec, st, canvas.m)?));
    rec.log_static(
        path(&["map", "about"]),
        &TextDocument::from_markdown(header(scenario, st)),
    )?;
    let about = Node::view(
        "sweeps/map/about".into(),
        "TextDocument",
        "About this map",
        path(&["map", "about"]),
    );
    let grid = Node::grid(
        "sweeps/map/grid".into(),
        "Indexes, objective, share, Pareto front",
        views,
        4,
    );
    Ok(Node::vertical(
        "sweeps/map".into(),
        format!("Map · {} × {}", canvas.xlabel, canvas.ylabel),
        vec![Node::View(about), grid],
        vec![1.0, 13.0],
    ))
}

/// One panel (`/map/<key>`): the heatmap and its colour bar, the axes, the contours, the
/// outline, the stages' path and the marked points; and its 2D view.
fn write_panel(
    rec: &RecordingStream,
    canvas: &Canvas,
    panel: &Panel,
) -> anyhow::Result<super::blueprint::ViewNode> {
    let base = ["map", panel.key.as_str()];
    let (nx, ny) = (canvas.g.nx(), canvas.g.ny());
    let (lo, hi) = value_range(&panel.values);
    write_heatmap(rec, canvas, &base, &panel.values, (lo, hi))?;
    write_axes(rec, canvas, &base, (lo, hi))?;
    write_contours(rec, canvas, &base)?;
    // The feasible region's outline.
    if !canvas.edge.is_empty() {
        rec.log_static(
            path(&[&base[..], &["feasible"]].concat()),
            &LineStrips2D::new(canvas.edge.clone())
                .with_colors([OUTLINE_COLOR])
                .with_radii([0.08])
                .with_draw_order(18.0),
        )?;
    }
    write_stages(rec, canvas, &base)?;
    write_marked_points(rec, canvas, &base)?;
    let bounds = dt::Range2D {
        x_range: [-4.0, (nx + GAP + BAR) as f64 + 6.0].into(),
        y_range: [-2.5, ny as f64 + 4.0].into(),
    };
    Ok(Node::view(
        format!("sweeps/map/{}", panel.key),
        "2D",
        panel.title.clone(),
        path(&base),
    )
    .with_property(
        "VisualBounds2D",
        &bpa::VisualBounds2D::new(bpc::VisualBounds2D(bounds)),
    ))
}

/// The colour scale's ends: the finite values' range (at least 1 wide where all are equal).
fn value_range(values: &[f64]) -> (f64, f64) {
    let (lo, hi) = values
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if lo.is_finite() {
        (lo, if hi > lo { hi } else { lo + 1.0 })
    } else {
        (0.0, 1.0)
    }
}

/// The heatmap, its colour bar beside it, one RGBA image (infeasible cells dimmed).
fn write_heatmap(
    rec: &RecordingStream,
    canvas: &Canvas,
    base: &[&str],
    values: &[f64],
    (lo, hi): (f64, f64),
) -> anyhow::Result<()> {
    let g = canvas.g;
    let (nx, ny) = (g.nx(), g.ny());
    let w = nx + GAP + BAR;
    let mut px = vec![0u8; w * ny * 4];
    for i in 0..nx {
        for j in 0..ny {
            let p = g.point(i, j);
            let v = values[p];
            let mut c = if v.is_finite() {
                scale((v - lo) / (hi - lo))
            } else {
                [40, 40, 40, 255]
            };
            if !canvas.feasible[p] {
                // Infeasible: dimmed.
                c = [
                    (c[0] as f64 * 0.45) as u8,
                    (c[1] as f64 * 0.45) as u8,
                    (c[2] as f64 * 0.45) as u8,
                    255,
                ];
            }
            let o = ((ny - 1 - j) * w + i) * 4;
            px[o..o + 4].copy_from_slice(&c);
        }
    }
    for r in 0..ny {
        let c = scale(1.0 - r as f64 / (ny.max(2) - 1) as f64);
        for k in 0..BAR {
            let o = (r * w + nx + GAP + k) * 4;
            px[o..o + 4].copy_from_slice(&c);
        }
    }
    rec.log_static(
        path(&[base, &["heat"]].concat()),
        &rerun::Image::from_rgba32(px, [w as u32, ny as u32])
            .with_draw_order(0.0)
            .with_magnification_filter(rerun::components::MagnificationFilter::Nearest),
    )?;
    Ok(())
}

/// Ticks and axis titles; the colour bar's scale.
fn write_axes(
    rec: &RecordingStream,
    canvas: &Canvas,
    base: &[&str],
    (lo, hi): (f64, f64),
) -> anyhow::Result<()> {
    let g = canvas.g;
    let (nx, ny) = (g.nx(), g.ny());
    let mut pos = Vec::new();
    let mut labels = Vec::new();
    for i in ticks(nx) {
        pos.push((i as f32 + 0.5, ny as f32 + 0.9));
        labels.push(fmt(g.x, g.x_values[i]));
    }
    for j in ticks(ny) {
        pos.push((-1.6, (ny - 1 - j) as f32 + 0.5));
        labels.push(fmt(g.y, g.y_values[j]));
    }
    pos.push((nx as f32 / 2.0, ny as f32 + 2.4));
    labels.push(format!("x: {}", canvas.xlabel));
    pos.push((-1.6, -1.2));
    labels.push(format!("y: {}", canvas.ylabel));
    let bar_x = (nx + GAP + BAR) as f32 + 2.0;
    for (k, y) in [
        (0.0f64, ny as f32 - 0.5),
        (0.5, ny as f32 / 2.0),
        (1.0, 0.5),
    ] {
        pos.push((bar_x, y));
        labels.push(fmt_value(lo + k * (hi - lo)));
    }
    log_axis_labels(rec, base, pos, labels)
}

/// A panel's axis labels at `pos`, in the text colour, above everything drawn in it.
fn log_axis_labels(
    rec: &RecordingStream,
    base: &[&str],
    pos: Vec<(f32, f32)>,
    labels: Vec<String>,
) -> anyhow::Result<()> {
    rec.log_static(
        path(&[base, &["axes"]].concat()),
        &Points2D::new(pos)
            .with_labels(labels)
            .with_radii([0.05])
            .with_colors([TEXT_COLOR])
            .with_show_labels(true)
            .with_draw_order(30.0),
    )?;
    Ok(())
}

/// Where each limit's margin crosses zero, one colour per limit.
fn write_contours(rec: &RecordingStream, canvas: &Canvas, base: &[&str]) -> anyhow::Result<()> {
    for (li, (l, segs)) in canvas.contours.iter().enumerate() {
        if segs.is_empty() {
            continue;
        }
        let color = CONTOUR_COLORS
            [Limit::ALL.iter().position(|a| a == l).unwrap_or(li) % CONTOUR_COLORS.len()];
        rec.log_static(
            path(&[base, &["limits", &format!("{l:?}")]].concat()),
            &LineStrips2D::new(segs.clone())
                .with_colors([color])
                .with_radii([0.12])
                .with_labels([format!("{} = 0", l.short_name())])
                .with_draw_order(20.0),
        )?;
    }
    Ok(())
}

/// With `[matching]`: the stages' path over the map and their points.
fn write_stages(rec: &RecordingStream, canvas: &Canvas, base: &[&str]) -> anyhow::Result<()> {
    let Some(q) = &canvas.m.sequential else {
        return Ok(());
    };
    let strip: Vec<(f32, f32)> = q.path.iter().map(|&(x, y)| at(canvas.g, x, y)).collect();
    rec.log_static(
        path(&[base, &["stages", "path"]].concat()),
        &LineStrips2D::new([strip.clone()])
            .with_colors([START_COLOR])
            .with_radii([0.15])
            .with_draw_order(25.0),
    )?;
    let names = [
        "initial",
        "stage 1",
        "stage 2",
        "stage 3 (sequential choice)",
    ];
    rec.log_static(
        path(&[base, &["stages", "points"]].concat()),
        &Points2D::new(strip.clone())
            .with_labels(
                (0..strip.len()).map(|k| names.get(k).copied().unwrap_or("stage").to_string()),
            )
            .with_colors([CHOSEN_RUN_COLOR])
            .with_radii([0.45])
            .with_draw_order(26.0),
    )?;
    Ok(())
}

/// The map's reference point and, when any point is feasible, its best.
fn write_marked_points(
    rec: &RecordingStream,
    canvas: &Canvas,
    base: &[&str],
) -> anyhow::Result<()> {
    let (st, g) = (canvas.st, canvas.g);
    let ny = g.ny();
    let mut marks = vec![(st.start, "ref.", [200, 200, 200, 255])];
    if st.any_feasible {
        marks.push((st.chosen, "map's best", BEST_COLOR));
    }
    for (k, (p, label, color)) in marks.into_iter().enumerate() {
        let (i, j) = g.xy(p);
        rec.log_static(
            path(&[base, &[if k == 0 { "reference" } else { "best" }]].concat()),
            &Points2D::new([(i as f32 + 0.5, (ny - 1 - j) as f32 + 0.5)])
                .with_labels([label])
                .with_colors([color])
                .with_radii([if k == 0 { 0.4 } else { 0.7 }])
                .with_draw_order(27.0),
        )?;
    }
    Ok(())
}

/// Ride comfort (x) against road holding (y) of the feasible points, the front highlighted.
fn pareto(
    rec: &RecordingStream,
    st: &StageResult,
    m: &MapResult,
) -> anyhow::Result<super::blueprint::ViewNode> {
    let feasible: Vec<&Point> = st.points.iter().filter(|p| p.feasible).collect();
    let base = ["map", "pareto"];
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for p in &feasible {
        x0 = x0.min(p.comfort());
        x1 = x1.max(p.comfort());
        y0 = y0.min(p.road_holding());
        y1 = y1.max(p.road_holding());
    }
    if !x0.is_finite() {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    let pad = |a: f64, b: f64| {
        if b > a {
            (a - 0.05 * (b - a), b + 0.05 * (b - a))
        } else {
            (a - 0.05, b + 0.05)
        }
    };
    let ((x0, x1), (y0, y1)) = (pad(x0, x1), pad(y0, y1));
    let at = |p: &Point| {
        (
            ((p.comfort() - x0) / (x1 - x0)) as f32 * PARETO_SIDE,
            PARETO_SIDE - ((p.road_holding() - y0) / (y1 - y0)) as f32 * PARETO_SIDE,
        )
    };
    rec.log_static(
        path(&[&base[..], &["feasible"]].concat()),
        &Points2D::new(feasible.iter().map(|p| at(p)))
            .with_colors([[150, 150, 150, 255]])
            .with_radii([0.3])
            .with_draw_order(10.0),
    )?;
    let front: Vec<(f32, f32)> = m.pareto.iter().map(|&i| at(&st.points[i])).collect();
    if !front.is_empty() {
        rec.log_static(
            path(&[&base[..], &["front", "line"]].concat()),
            &LineStrips2D::new([front.clone()])
                .with_colors([CHOSEN_RUN_COLOR])
                .with_radii([0.2]),
        )?;
        rec.log_static(
            path(&[&base[..], &["front", "points"]].concat()),
            &Points2D::new(front)
                .with_colors([CHOSEN_RUN_COLOR])
                .with_radii([0.6])
                .with_draw_order(20.0),
        )?;
    }
    if st.any_feasible {
        rec.log_static(
            path(&[&base[..], &["best"]].concat()),
            &Points2D::new([at(st.chosen_point())])
                .with_labels(["map's best (objective)"])
                .with_colors([BEST_COLOR])
                .with_radii([0.8])
                .with_draw_order(25.0),
        )?;
    }
    write_pareto_axes(rec, &base, ((x0, x1), (y0, y1)))?;
    let bounds = dt::Range2D {
        x_range: [-6.0, PARETO_SIDE as f64 + 4.0].into(),
        y_range: [-4.0, PARETO_SIDE as f64 + 5.0].into(),
    };
    Ok(Node::view(
        "sweeps/map/pareto".into(),
        "2D",
        format!(
            "Pareto front · {} feasible points, {} on the front",
            feasible.len(),
            m.pareto.len()
        ),
        path(&base),
    )
    .with_property(
        "VisualBounds2D",
        &bpa::VisualBounds2D::new(bpc::VisualBounds2D(bounds)),
    ))
}

/// The Pareto plot's ticks and axis titles, over the comfort range `x` and the road-holding
/// range `y`.
fn write_pareto_axes(
    rec: &RecordingStream,
    base: &[&str],
    ((x0, x1), (y0, y1)): ((f64, f64), (f64, f64)),
) -> anyhow::Result<()> {
    let mut pos = Vec::new();
    let mut labels = Vec::new();
    for k in 0..5 {
        let f = k as f64 / 4.0;
        pos.push((f as f32 * PARETO_SIDE, PARETO_SIDE + 1.5));
        labels.push(format!("{:.3}", x0 + f * (x1 - x0)));
        pos.push((-3.0, PARETO_SIDE - f as f32 * PARETO_SIDE));
        labels.push(format!("{:.3}", y0 + f * (y1 - y0)));
    }
    pos.push((PARETO_SIDE / 2.0, PARETO_SIDE + 3.5));
    labels.push("x: ride comfort (mean of normalised Index1, Index2)".into());
    pos.push((0.0, -2.0));
    labels.push("y: road holding (normalised Index3)".into());
    log_axis_labels(rec, base, pos, labels)
}

/// The line above the map: grid, fixed parameter, feasible share, best point, the stages.
fn header(s: &Scenario, st: &StageResult) -> String {
    let r = crate::report::map_report(s, st);
    let best = match &r.best {
        Some(b) => format!(
            "map's best (pink) **{:.1} N/mm, {:.2} / {:.2} N·s/mm**, objective {:.4}",
            b.stiffness_n_per_mm,
            b.tension_damping_ns_per_mm,
            b.compression_damping_ns_per_mm,
            b.objective
        ),
        None => format!(
            "**no feasible point** (binding: {})",
            r.binding_limit.map_or("-", |l| l.describe())
        ),
    };
    let seq = r.sequential.as_ref().map_or(String::new(), |q| {
        let d = q.best_vs_sequential_percent.map_or(String::new(), |d| {
            format!(": the map's best is {d:+.2} % on the objective")
        });
        format!(
            " The stages' path is in blue, their choice (orange, last) has objective {:.4}{d}.",
            q.objective
        )
    });
    format!(
        "**Map** {} × {} points at {} {:.3} {}: **{:.1} %** feasible (white outline; infeasible cells dimmed; at least {:.0} % of the seeds at each speed); {best}. Contours: each limit's margin = 0.{seq}",
        r.x_values.len(),
        r.y_values.len(),
        r.fixed,
        r.fixed_value,
        r.fixed_unit,
        100.0 * r.feasible_fraction,
        100.0 * r.feasible_share_required
    )
}
