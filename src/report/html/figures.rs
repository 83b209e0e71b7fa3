//! The page's figures, drawn from the report's view alone: Index1–7 and the frequencies
//! against each stage's swept value, the chosen design's transmissibility, and the map.

use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::svg::{
    AXIS_DESC, Area, CAPTION, CHOSEN_COLOR, Curve, DESIGN_COLOR, FIG_W, FONT, GRID_COLOR,
    INITIAL_COLOR, LEGEND, LIMIT_COLOR, MODE_COLORS, PANEL_H, Panel, SPEED_COLORS, START_COLOR,
    Shade, Swatch, TICKS, draw_curves, legend, linear_panel, log_axis, log_tick, mesh, plot_err,
    shape, span, svg_doc, tick,
};
use super::{num, unit_suffix, x_label};
use crate::look::{TRANSMISSIBILITY_MAX_HZ, TRANSMISSIBILITY_MIN_HZ, scale_color, seed_bands};
use crate::method::indexes::INDEX_INFO;
use crate::method::outcome::{Segment, Spread, cell_edges};
use crate::report::view::spectra::SpectraReport;
use crate::report::view::{
    CellIndexes, Freq, MapPoint, MapReport, Report, StageReport, TransmissibilityReport, Which,
};
use crate::vehicle::{Load, Transmissibility};

/// The share-weighted damage's one curve (`damage.speed_shares`), apart from every speed's.
const WEIGHTED_COLOR: RGBColor = RGBColor(60, 60, 60);

pub(super) fn speed_color(i: usize) -> RGBColor {
    SPEED_COLORS[i % SPEED_COLORS.len()]
}

/// The feasible ranges of a stage's swept value.
fn bands(sr: &StageReport) -> Vec<(f64, f64)> {
    sr.feasible_ranges.iter().map(|r| (r[0], r[1])).collect()
}

/// The x axis of a sweep: its grid, padded by 2 % (or ±10 % around a single value).
fn x_span(grid: &[f64]) -> (f64, f64) {
    let (lo, hi) = grid
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    if hi - lo < 1e-12 * (1.0 + lo.abs()) {
        let d = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
        (lo - d, hi + d)
    } else {
        let pad = (hi - lo) * 0.02;
        (lo - pad, hi + pad)
    }
}

/// Index1–7 of every point at every speed and seed, in table units (m/s², –, mm).
pub(super) fn index_figure(r: &Report, sr: &StageReport) -> anyhow::Result<String> {
    let rows = 4;
    svg_doc(
        FIG_W,
        rows * PANEL_H,
        &format!("Index1 to Index7 against {}", x_label(sr.stage)),
        |root| {
            let cells = root.split_evenly((rows as usize, 2));
            for (i, info) in INDEX_INFO.iter().enumerate() {
                let (curves, areas) = sweep_curves(r, sr, |c| c.values[i]);
                let panel = Panel {
                    title: format!("{}: {}", info.name(), info.title),
                    x_label: x_label(sr.stage),
                    y_label: format!("{} [{}]", info.name(), info.symbol),
                    x: x_span(&sr.grid),
                    curves,
                    limits: r.index_bounds[i].into_iter().collect(),
                    bands: bands(sr),
                    areas,
                    start: (sr.points.len() > 1).then_some(sr.start),
                    chosen: Some(sr.chosen),
                };
                linear_panel(&cells[i], &panel)?;
            }
            let entries = index_legend(r, sr);
            let cols = if entries.len() > 8 { 2 } else { 1 };
            legend(&cells[7], Some("Legend"), &entries, cols, 40, 40)
        },
    )
}

/// `[damage]`: each counted force's damage per km over the initial selection's, empty and
/// full, against the swept value, with the cap of `limits.relative_damage`.
pub(super) fn damage_figure(r: &Report, sr: &StageReport) -> anyhow::Result<String> {
    let Some(d) = &r.damage else {
        anyhow::bail!("the damage figure needs [damage]");
    };
    let forces: Vec<(usize, &str)> = [(0, "suspension force"), (2, "tire force")]
        .into_iter()
        .filter(|(q, _)| {
            sr.points
                .iter()
                .any(|p| p.cells.iter().any(|c| !c.damage_ratio[*q].is_nan()))
        })
        .collect();
    let rows = forces.len() + 1;
    let compared = if d.speed_shares.is_some() {
        "share-weighted damage / initial selection's"
    } else {
        "damage / initial selection's"
    };
    // With speed_shares a point's ratio is one value over all the speeds (every speed's cell
    // holds it): one curve per seed, not one per speed drawn over each other.
    let weighted = d.speed_shares.as_ref().and_then(|shares| {
        let first = *r.speeds_kmh.first()?;
        let label = format!(
            "share-weighted over {}",
            (shares.iter())
                .map(|[s, w]| format!("{s} km/h × {}", num(*w, 3)))
                .collect::<Vec<_>>()
                .join(", ")
        );
        Some(((first, WEIGHTED_COLOR), label))
    });
    let lines = match &weighted {
        Some((line, _)) => vec![*line],
        None => speed_lines(r),
    };
    svg_doc(
        FIG_W,
        rows as u32 * PANEL_H,
        &format!(
            "Pseudo-damage over the initial selection's against {}",
            x_label(sr.stage)
        ),
        |root| {
            let cells = root.split_evenly((rows, 2));
            for (row, &(q, name)) in forces.iter().enumerate() {
                for (col, load) in ["empty", "full"].into_iter().enumerate() {
                    let (curves, areas) =
                        sweep_curves_at(r, sr, &lines, |c| c.damage_ratio[q + col]);
                    let panel = Panel {
                        title: format!("{name}, {load}"),
                        x_label: x_label(sr.stage),
                        y_label: format!("{compared} [–]"),
                        x: x_span(&sr.grid),
                        curves,
                        limits: d.relative_damage_cap.into_iter().collect(),
                        bands: bands(sr),
                        areas,
                        start: (sr.points.len() > 1).then_some(sr.start),
                        chosen: Some(sr.chosen),
                    };
                    linear_panel(&cells[2 * row + col], &panel)?;
                }
            }
            let mut entries = match &weighted {
                Some(((_, color), label)) => legend_with(r, sr, vec![(*color, label.clone())]),
                None => index_legend(r, sr),
            };
            if d.relative_damage_cap.is_none() {
                entries.retain(|(_, label)| label != "limit");
            }
            let cols = if entries.len() > 8 { 2 } else { 1 };
            legend(
                &cells[2 * forces.len()],
                Some("Legend"),
                &entries,
                cols,
                40,
                40,
            )
        },
    )
}

/// The curves of `get` against the swept value: with many seeds, per speed the seeds'
/// median and the band between their min and max; else one curve per speed and seed.
fn sweep_curves(
    r: &Report,
    sr: &StageReport,
    get: impl Fn(&CellIndexes) -> f64 + Copy,
) -> (Vec<Curve>, Vec<Shade>) {
    sweep_curves_at(r, sr, &speed_lines(r), get)
}

/// Each speed of the run with its colour.
fn speed_lines(r: &Report) -> Vec<(f64, RGBColor)> {
    (r.speeds_kmh.iter().enumerate())
        .map(|(i, &s)| (s, speed_color(i)))
        .collect()
}

/// [`sweep_curves`] at the speeds `speeds`, each drawn in its colour.
fn sweep_curves_at(
    r: &Report,
    sr: &StageReport,
    speeds: &[(f64, RGBColor)],
    get: impl Fn(&CellIndexes) -> f64 + Copy,
) -> (Vec<Curve>, Vec<Shade>) {
    let mut curves = vec![];
    let mut areas = vec![];
    if seed_bands(r.seeds.len()) {
        for &(speed, color) in speeds {
            let mut edge = vec![];
            let mut median = vec![];
            for p in &sr.points {
                let s = Spread::of(p.cells.iter().filter(|c| c.speed_kmh == speed).map(get));
                edge.push((
                    p.value,
                    s.map_or(f64::NAN, |s| s.min),
                    s.map_or(f64::NAN, |s| s.max),
                ));
                median.push((p.value, s.map_or(f64::NAN, |s| s.median)));
            }
            areas.push((edge, color));
            curves.push(Curve {
                points: median,
                color,
                dashed: false,
                marker: Some(0),
                size: 3,
            });
        }
        return (curves, areas);
    }
    let many_seeds = r.seeds.len() > 1;
    for &(speed, color) in speeds {
        for (ki, &seed) in r.seeds.iter().enumerate() {
            curves.push(Curve {
                points: sr
                    .points
                    .iter()
                    .map(|p| (p.value, p.value_at(get, speed, seed)))
                    .collect(),
                color,
                dashed: false,
                marker: Some(if many_seeds { ki } else { 0 }),
                size: if sr.points.len() < 2 { 5 } else { 3 },
            });
        }
    }
    (curves, areas)
}

/// The index figure's legend: speeds, seeds (or their band), then the sweep's entries.
fn index_legend(r: &Report, sr: &StageReport) -> Vec<(Swatch, String)> {
    let speeds = speed_lines(r)
        .into_iter()
        .map(|(s, color)| (color, format!("{s} km/h")))
        .collect();
    legend_with(r, sr, speeds)
}

/// [`index_legend`] with the curves' own entries (colour, label) in place of the speeds'.
fn legend_with(
    r: &Report,
    sr: &StageReport,
    lines: Vec<(RGBColor, String)>,
) -> Vec<(Swatch, String)> {
    let mut entries: Vec<(Swatch, String)> = lines
        .into_iter()
        .map(|(color, label)| {
            (
                Swatch::Line {
                    color,
                    dashed: false,
                },
                label,
            )
        })
        .collect();
    if seed_bands(r.seeds.len()) {
        entries.push((
            Swatch::Band,
            format!("shade: min–max of {} seeds; line: median", r.seeds.len()),
        ));
    } else if r.seeds.len() > 1 {
        entries.extend(
            r.seeds
                .iter()
                .enumerate()
                .map(|(i, s)| (Swatch::Marker(i), format!("seed {s}"))),
        );
    }
    entries.extend(sweep_entries(sr, true));
    entries
}

/// The entries common to the sweep figures: limit, band, start, chosen.
fn sweep_entries(sr: &StageReport, limits: bool) -> Vec<(Swatch, String)> {
    let mut e = vec![];
    if limits {
        e.push((
            Swatch::Line {
                color: LIMIT_COLOR,
                dashed: true,
            },
            "limit".to_string(),
        ));
    }
    e.push((Swatch::Band, feasible_label(sr)));
    if sr.grid.len() > 1 {
        e.push((
            Swatch::Line {
                color: START_COLOR,
                dashed: true,
            },
            format!("start {}{}", num(sr.start, 3), unit_suffix(sr.unit)),
        ));
    }
    e.push((
        Swatch::Line {
            color: CHOSEN_COLOR,
            dashed: true,
        },
        format!("chosen {}{}", num(sr.chosen, 3), unit_suffix(sr.unit)),
    ));
    e
}

fn feasible_label(sr: &StageReport) -> String {
    if sr.feasible_ranges.is_empty() {
        "feasible range (none)".into()
    } else {
        "feasible range".into()
    }
}

/// One value of a design's frequency summary.
type Get = fn(&Freq) -> f64;
/// A frequency panel: title, y axis, and the (mode colour, value) of each curve.
type FrequencyPanel = (&'static str, &'static str, &'static [(usize, Get)]);

const FREQUENCY_PANELS: [FrequencyPanel; 4] = [
    (
        "Body: partial and modal frequency",
        "frequency [Hz]",
        &[
            (0, |s| s.partial_frequency_hz),
            (1, |s| s.body_frequency_hz),
        ],
    ),
    (
        "Wheel hop: modal frequency",
        "frequency [Hz]",
        &[(2, |s| s.wheel_hop_frequency_hz)],
    ),
    (
        "Body: partial and modal damping ratio",
        "damping ratio ζ [–]",
        &[
            (0, |s| s.partial_damping_ratio),
            (1, |s| s.body_damping_ratio),
        ],
    ),
    (
        "Wheel hop: modal damping ratio",
        "damping ratio ζ [–]",
        &[(2, |s| s.wheel_hop_damping_ratio)],
    ),
];

/// Partial and modal frequencies and damping ratios of every point, empty and full.
pub(super) fn frequency_figure(sr: &StageReport) -> anyhow::Result<String> {
    // A single design shows as points: a circle empty, a triangle full.
    let single = sr.points.len() < 2;
    let legend_h = 96;
    svg_doc(
        FIG_W,
        2 * PANEL_H + legend_h,
        &format!(
            "Frequencies and damping ratios against {}",
            x_label(sr.stage)
        ),
        |root| {
            let (top, bottom) = root.split_vertically(2 * PANEL_H);
            let cells = top.split_evenly((2, 2));
            for (i, (title, y_label, series)) in FREQUENCY_PANELS.iter().enumerate() {
                let mut curves = vec![];
                for &(mode, get) in series.iter() {
                    for (li, load) in Load::BOTH.iter().enumerate() {
                        curves.push(Curve {
                            points: sr
                                .points
                                .iter()
                                .map(|p| (p.value, get(&p.frequency[*load])))
                                .collect(),
                            color: MODE_COLORS[mode],
                            dashed: li == 0,
                            marker: single.then_some(li),
                            size: 5,
                        });
                    }
                }
                let panel = Panel {
                    title: title.to_string(),
                    x_label: x_label(sr.stage),
                    y_label: y_label.to_string(),
                    x: x_span(&sr.grid),
                    curves,
                    limits: vec![],
                    bands: bands(sr),
                    areas: vec![],
                    start: (!single).then_some(sr.start),
                    chosen: Some(sr.chosen),
                };
                linear_panel(&cells[i], &panel)?;
            }
            legend(&bottom, None, &frequency_legend(sr, single), 4, 80, 22)
        },
    )
}

/// The frequency figure's legend: the modes, the band, the loads, start and chosen.
fn frequency_legend(sr: &StageReport, single: bool) -> Vec<(Swatch, String)> {
    let line = |color: RGBColor, dashed: bool, label: &str| {
        (Swatch::Line { color, dashed }, label.to_string())
    };
    let mut entries = vec![
        line(MODE_COLORS[0], false, "partial (body on its spring)"),
        line(MODE_COLORS[1], false, "body mode"),
        line(MODE_COLORS[2], false, "wheel-hop mode"),
        (Swatch::Band, feasible_label(sr)),
        if single {
            (Swatch::Marker(0), "empty load".to_string())
        } else {
            line(BLACK, true, "empty load: dashed")
        },
        if single {
            (Swatch::Marker(1), "full load".to_string())
        } else {
            line(BLACK, false, "full load: solid")
        },
    ];
    entries.extend(
        sweep_entries(sr, false)
            .into_iter()
            .filter(|(s, _)| !matches!(s, Swatch::Band)),
    );
    entries
}

fn design_color(which: Which) -> RGBColor {
    match which {
        Which::Chosen => DESIGN_COLOR,
        Which::Initial => INITIAL_COLOR,
    }
}

/// `spectra.parquet`: each counted force's cumulative exceedance (range against cycles per km
/// of at least that range, log axes), the initial selection (grey, dashed) and the chosen
/// design (in the speed's colour), per load, at each recorded speed of one seed.
pub(in crate::report::html) fn exceedance_figure(
    speeds: &[f64],
    sp: &SpectraReport,
) -> anyhow::Result<String> {
    let rows = sp.panels.len().div_ceil(2) + 1;
    svg_doc(
        FIG_W,
        rows as u32 * PANEL_H,
        "Cumulative exceedance of the counted forces' rainflow ranges",
        |root| {
            let cells = root.split_evenly((rows, 2));
            for (k, panel) in sp.panels.iter().enumerate() {
                // The initial selection on top, dashed, so that both show where they agree.
                let curves: Vec<Curve> = panel
                    .curves
                    .iter()
                    .filter(|c| c.which == Which::Chosen)
                    .chain(panel.curves.iter().filter(|c| c.which == Which::Initial))
                    .map(|c| {
                        let si = speeds.iter().position(|&v| v == c.speed_kmh);
                        Curve {
                            points: c.points.clone(),
                            color: match c.which {
                                Which::Initial => INITIAL_COLOR,
                                Which::Chosen => speed_color(si.unwrap_or(0)),
                            },
                            dashed: c.which == Which::Initial,
                            marker: None,
                            size: 0,
                        }
                    })
                    .collect();
                let (x_lo, x_hi) =
                    log_span(curves.iter().flat_map(|c| c.points.iter().map(|p| p.0)));
                let title = format!(
                    "{}, {}",
                    panel.signal.as_str().replace('_', " "),
                    panel.load.as_str()
                );
                log_panel(
                    &cells[k],
                    &title,
                    (x_lo, x_hi, "cycles per km of at least the range [1/km]"),
                    "range ΔF [kN]",
                    &curves,
                )?;
            }
            let mut entries: Vec<(Swatch, String)> = sp
                .speeds_kmh
                .iter()
                .map(|&v| {
                    let si = speeds.iter().position(|&s| s == v).unwrap_or(0);
                    (
                        Swatch::Line {
                            color: speed_color(si),
                            dashed: false,
                        },
                        format!("chosen design, {v} km/h"),
                    )
                })
                .collect();
            if sp
                .panels
                .iter()
                .any(|p| p.curves.iter().any(|c| c.which == Which::Initial))
            {
                entries.push((
                    Swatch::Line {
                        color: INITIAL_COLOR,
                        dashed: true,
                    },
                    "initial selection (each speed)".to_string(),
                ));
            }
            legend(&cells[2 * (rows - 1)], Some("Legend"), &entries, 1, 40, 40)
        },
    )
}

/// One value of a transmissibility.
type Quantity = fn(&Transmissibility) -> f64;

/// Body acceleration, suspension deflection and tire load over road displacement, log axes.
pub(super) fn transmissibility_figure(t: &TransmissibilityReport) -> anyhow::Result<String> {
    let quantities: [(&str, &str, Quantity); 3] = [
        (
            "Body acceleration / road displacement",
            "body acceleration / road [1/s²]",
            |t| t.sprung_acceleration_per_m,
        ),
        (
            "Suspension deflection / road displacement",
            "deflection / road [–]",
            |t| t.deflection,
        ),
        (
            "Tire load coefficient / road displacement",
            "tire load coefficient / road [1/m]",
            |t| t.tire_load_coefficient_per_m,
        ),
    ];
    let rows = 2;
    svg_doc(
        FIG_W,
        rows * PANEL_H,
        "Transmissibility of the chosen design against frequency",
        |root| {
            let cells = root.split_evenly((rows as usize, 2));
            for (qi, &(title, y_label, get)) in quantities.iter().enumerate() {
                let mut curves = vec![];
                // The initial design underneath, the chosen one on top.
                for d in t.designs.iter().rev() {
                    for (li, load) in Load::BOTH.iter().enumerate() {
                        curves.push(Curve {
                            points: t
                                .frequencies_hz
                                .iter()
                                .zip(&d.loads[*load])
                                .map(|(&f, x)| (f, get(x)))
                                .collect(),
                            color: design_color(d.design),
                            dashed: li == 0,
                            marker: None,
                            size: 0,
                        });
                    }
                }
                let x = (
                    TRANSMISSIBILITY_MIN_HZ,
                    TRANSMISSIBILITY_MAX_HZ,
                    "frequency [Hz]",
                );
                log_panel(&cells[qi], title, x, y_label, &curves)?;
            }
            let mut entries = vec![];
            for d in &t.designs {
                for (li, load) in Load::BOTH.iter().enumerate() {
                    entries.push((
                        Swatch::Line {
                            color: design_color(d.design),
                            dashed: li == 0,
                        },
                        format!("{}, {}", d.design.as_str(), load.as_str()),
                    ));
                }
            }
            legend(&cells[3], Some("Legend"), &entries, 1, 40, 40)
        },
    )
}

/// The span of positive finite `values`, widened by 1.5 each way for a log axis.
fn log_span(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if lo.is_finite() && hi > lo {
        (lo / 1.5, hi * 1.5)
    } else {
        (1e-3, 1.0)
    }
}

/// A panel of curves, both axes logarithmic: `x` is the axis's span and description.
pub(super) fn log_panel(
    area: &Area,
    title: &str,
    (x_lo, x_hi, x_desc): (f64, f64, &str),
    y_label: &str,
    curves: &[Curve],
) -> anyhow::Result<()> {
    let (lo, hi) = log_span(curves.iter().flat_map(|c| c.points.iter().map(|p| p.1)));
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, CAPTION))
        .margin_top(6)
        .margin_left(8)
        .margin_right(18)
        .margin_bottom(4)
        .x_label_area_size(46)
        .y_label_area_size(66)
        .build_cartesian_2d(
            log_axis(x_lo, x_hi, x_hi / x_lo < 1e3),
            log_axis(lo, hi, hi / lo < 1e3),
        )
        .map_err(plot_err)?;
    let label = |v: &f64| log_tick(*v);
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_label)
        .light_line_style(RGBColor(244, 244, 244))
        .bold_line_style(GRID_COLOR)
        .label_style((FONT, TICKS))
        .axis_desc_style((FONT, AXIS_DESC))
        .x_label_formatter(&label)
        .y_label_formatter(&label)
        .draw()
        .map_err(plot_err)?;
    draw_curves(&mut chart, curves)
}

const BEST_COLOR: RGBColor = RGBColor(220, 0, 160);
const FRONT_COLOR: RGBColor = RGBColor(255, 127, 14);

/// The map's two panels: the objective over the map with the feasible region, the limits'
/// contours, the stages' path and the best point, and its colour bar; ride comfort against
/// road holding with the Pareto front.
pub(super) fn map_figure(mr: &MapReport) -> anyhow::Result<String> {
    type Value = fn(&MapPoint) -> f64;
    // A row per layer: the heatmap's title and value, the Pareto panel's y and its label.
    let mut layers: Vec<(&str, Value, Value, &str)> = vec![(
        "Objective over the map",
        |p| p.objective,
        |p| p.road_holding,
        "road holding (norm. Index3)",
    )];
    if mr.has_damage() {
        let damage: Value = |p| p.relative_damage.unwrap_or(f64::NAN);
        layers.push((
            "Damage over the initial selection's (worst)",
            damage,
            damage,
            "damage / initial selection's (worst) [–]",
        ));
    }
    svg_doc(
        FIG_W,
        460 * layers.len() as u32,
        "The objective over the map and the Pareto front",
        |root| {
            let rows = root.split_evenly((layers.len(), 1));
            for (row, &(title, heat, y, y_desc)) in rows.iter().zip(&layers) {
                let span = span_of(mr.points.iter().map(heat));
                let (left, right) = row.split_horizontally(560);
                let (map, bar) = left.split_horizontally(500);
                heat_panel(&map, mr, title, heat, span)?;
                colour_bar(&bar, span)?;
                pareto_panel(&right, mr, y, y_desc)?;
            }
            Ok(())
        },
    )
}

/// The span of finite `values`, (0, 1) when they hold none or one value.
fn span_of(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if lo.is_finite() && hi > lo {
        (lo, hi)
    } else {
        (0.0, 1.0)
    }
}

fn axis_title(name: &str, unit: &str) -> String {
    format!("{name} [{}]", if unit == "-" { "–" } else { unit })
}

/// `value` over the map (the objective, the relative damage), scaled from `lo` to `hi`:
/// infeasible points pale, the feasible region outlined, the limits' contours, the stages'
/// path and the map's best point.
fn heat_panel(
    area: &Area,
    mr: &MapReport,
    title: &str,
    value: impl Fn(&MapPoint) -> f64,
    (lo, hi): (f64, f64),
) -> anyhow::Result<()> {
    let (nx, ny) = (mr.x_values.len(), mr.y_values.len());
    let (ex, ey) = (cell_edges(&mr.x_values), cell_edges(&mr.y_values));
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, CAPTION))
        .margin(8)
        .x_label_area_size(46)
        .y_label_area_size(60)
        .build_cartesian_2d(ex[0]..ex[nx], ey[0]..ey[ny])
        .map_err(plot_err)?;
    mesh(
        &mut chart,
        &axis_title(mr.x, mr.x_unit),
        &axis_title(mr.y, mr.y_unit),
        (ex[0], ex[nx]),
        (ey[0], ey[ny]),
        false,
    )?;
    chart
        .draw_series(
            (0..nx)
                .flat_map(|i| (0..ny).map(move |j| (i, j)))
                .map(|(i, j)| {
                    let p = mr.point(i, j);
                    let v = value(p);
                    let c = if v.is_finite() {
                        scale_color((v - lo) / (hi - lo))
                    } else {
                        [200, 200, 200]
                    };
                    // Infeasible: pale (mixed towards white).
                    let pale = |v: u8| {
                        if p.feasible {
                            v
                        } else {
                            (v as f64 * 0.3 + 255.0 * 0.7) as u8
                        }
                    };
                    let c = RGBColor(pale(c[0]), pale(c[1]), pale(c[2]));
                    Rectangle::new([(ex[i], ey[j]), (ex[i + 1], ey[j + 1])], c.filled())
                }),
        )
        .map_err(plot_err)?;
    let seg = |s: &Segment| vec![s[0], s[1]];
    chart
        .draw_series(
            mr.outline
                .iter()
                .map(|s| PathElement::new(seg(s), shape(BLACK, 2))),
        )
        .map_err(plot_err)?;
    for (k, (l, segs)) in mr.contours.iter().enumerate() {
        let color = if k == 0 {
            LIMIT_COLOR
        } else {
            speed_color(k + 3)
        };
        chart
            .draw_series(
                segs.iter()
                    .map(|s| DashedPathElement::new(seg(s), 4, 3, shape(color, 2))),
            )
            .map_err(plot_err)?
            .label(l.short_name())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], shape(color, 2)));
    }
    if let Some(q) = &mr.sequential {
        let path: Vec<(f64, f64)> = q.path.iter().map(|p| (p[0], p[1])).collect();
        chart
            .draw_series(LineSeries::new(path.clone(), shape(DESIGN_COLOR, 3)))
            .map_err(plot_err)?;
        chart
            .draw_series(
                path.iter()
                    .map(|&p| Circle::new(p, 4, DESIGN_COLOR.filled())),
            )
            .map_err(plot_err)?
            .label("stages' path")
            .legend(|(x, y)| Circle::new((x + 10, y), 4, DESIGN_COLOR.filled()));
    }
    if let Some(b) = &mr.best {
        chart
            .draw_series(std::iter::once(Circle::new(
                (b.x, b.y),
                7,
                BEST_COLOR.filled(),
            )))
            .map_err(plot_err)?
            .label("map's best")
            .legend(|(x, y)| Circle::new((x + 10, y), 6, BEST_COLOR.filled()));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FONT, LEGEND * 0.8))
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(plot_err)?;
    Ok(())
}

/// The objective's colour bar from `lo` to `hi`.
fn colour_bar(area: &Area, (lo, hi): (f64, f64)) -> anyhow::Result<()> {
    let mut cb = ChartBuilder::on(area)
        .margin_top(40)
        .margin_bottom(54)
        .margin_right(4)
        .y_label_area_size(0)
        .right_y_label_area_size(44)
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(plot_err)?;
    let scale = hi - lo;
    let fb = move |v: &f64| tick(*v, scale);
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .label_style((FONT, TICKS * 0.85))
        .y_label_formatter(&fb)
        .draw()
        .map_err(plot_err)?;
    cb.draw_series((0..64).map(|k| {
        let (a, b) = (
            lo + scale * k as f64 / 64.0,
            lo + scale * (k + 1) as f64 / 64.0,
        );
        let c = scale_color((k as f64 + 0.5) / 64.0);
        Rectangle::new([(0.0, a), (1.0, b)], RGBColor(c[0], c[1], c[2]).filled())
    }))
    .map_err(plot_err)?;
    Ok(())
}

/// Ride comfort against `y` (road holding, the relative damage) of the feasible points, the
/// Pareto front drawn over them.
fn pareto_panel(
    area: &Area,
    mr: &MapReport,
    y: impl Fn(&MapPoint) -> f64,
    y_desc: &str,
) -> anyhow::Result<()> {
    let feasible: Vec<(f64, f64)> = mr
        .points
        .iter()
        .filter(|p| p.feasible)
        .map(|p| (p.ride_comfort, y(p)))
        .collect();
    let (cx0, cx1) = span(feasible.iter().map(|p| p.0));
    let (cy0, cy1) = span(feasible.iter().map(|p| p.1));
    let mut pc = ChartBuilder::on(area)
        .caption(
            format!(
                "Ride comfort vs {}",
                y_desc.split(" (").next().unwrap_or(y_desc)
            ),
            (FONT, CAPTION),
        )
        .margin(8)
        .x_label_area_size(46)
        .y_label_area_size(60)
        .build_cartesian_2d(cx0..cx1, cy0..cy1)
        .map_err(plot_err)?;
    mesh(
        &mut pc,
        "ride comfort (norm. Index1, 2)",
        y_desc,
        (cx0, cx1),
        (cy0, cy1),
        true,
    )?;
    pc.draw_series(
        feasible
            .iter()
            .map(|&p| Circle::new(p, 2, RGBColor(150, 150, 150).filled())),
    )
    .map_err(plot_err)?;
    let front: Vec<(f64, f64)> = mr
        .pareto_front
        .iter()
        .map(|p| (p.ride_comfort, y(p)))
        .collect();
    // A front of three objectives is no line in two of them: its points only.
    if !mr.has_damage() {
        pc.draw_series(LineSeries::new(front.clone(), shape(FRONT_COLOR, 2)))
            .map_err(plot_err)?;
    }
    pc.draw_series(
        front
            .iter()
            .map(|&q| Circle::new(q, 4, FRONT_COLOR.filled())),
    )
    .map_err(plot_err)?;
    Ok(())
}

/// One panel of [`parts_figure`]: a curve as given and as chosen, kN against its x, and the
/// chosen design's rest where it has one.
struct PartPanel {
    title: String,
    x_label: &'static str,
    given: Vec<(f64, f64)>,
    scaled: Vec<(f64, f64)>,
    rest: Option<f64>,
}

/// The measured parts as given (dashed grey) and as the chosen design scales them: the
/// damper's force against velocity, the spring's against compression with the chosen
/// design's full-load static deflection; `None` without a measured part.
pub(super) fn parts_figure(r: &Report) -> Option<anyhow::Result<String>> {
    let corner = r.corner.as_ref()?;
    let order = r.design.as_ordered.as_ref()?;
    let mut panels: Vec<PartPanel> = Vec::new();
    if let (Some(d), Some(o)) = (&corner.damper_curve, &order.damper) {
        let given: Vec<(f64, f64)> = d
            .force_velocity_n
            .iter()
            .map(|p| (p[0], p[1] / 1e3))
            .collect();
        let scaled = given
            .iter()
            .map(|&(v, f)| {
                let s = if v > 0.0 {
                    o.rebound_scale
                } else {
                    o.compression_scale
                };
                (v, f * s)
            })
            .collect();
        panels.push(PartPanel {
            title: format!("Damper ({})", d.source),
            x_label: "extension velocity [m/s]",
            given,
            scaled,
            rest: None,
        });
    }
    if let (Some(s), Some(o)) = (&corner.spring_curve, &order.spring) {
        let given: Vec<(f64, f64)> = s
            .force_deflection_n
            .iter()
            .map(|p| (p[0], p[1] / 1e3))
            .collect();
        let scaled = given.iter().map(|&(x, f)| (x, f * o.scale)).collect();
        panels.push(PartPanel {
            title: format!("Spring ({})", s.source),
            x_label: "compression from the free length [mm]",
            given,
            scaled,
            rest: Some(o.static_deflection_full_mm),
        });
    }
    let legend_h = 60;
    Some(svg_doc(
        FIG_W,
        PANEL_H + legend_h,
        "Measured parts as given and as the chosen design scales them",
        |root| {
            let (top, bottom) = root.split_vertically(PANEL_H);
            let cells = top.split_evenly((1, 2));
            for (i, pp) in panels.iter().enumerate() {
                let (given, scaled) = (&pp.given, &pp.scaled);
                let panel = Panel {
                    title: pp.title.clone(),
                    x_label: pp.x_label,
                    y_label: "force [kN]".into(),
                    x: span(given.iter().map(|p| p.0)),
                    curves: vec![
                        Curve {
                            points: given.clone(),
                            color: INITIAL_COLOR,
                            dashed: true,
                            marker: Some(0),
                            size: 3,
                        },
                        Curve {
                            points: scaled.clone(),
                            color: DESIGN_COLOR,
                            dashed: false,
                            marker: None,
                            size: 0,
                        },
                    ],
                    limits: vec![],
                    bands: vec![],
                    areas: vec![],
                    start: None,
                    chosen: pp.rest,
                };
                linear_panel(&cells[i], &panel)?;
            }
            let mut entries = vec![
                (
                    Swatch::Line {
                        color: INITIAL_COLOR,
                        dashed: true,
                    },
                    "as measured (its points)".to_string(),
                ),
                (
                    Swatch::Line {
                        color: DESIGN_COLOR,
                        dashed: false,
                    },
                    "the chosen design".to_string(),
                ),
            ];
            if order.spring.is_some() {
                entries.push((
                    Swatch::Line {
                        color: CHOSEN_COLOR,
                        dashed: true,
                    },
                    "its full-load static deflection".to_string(),
                ));
            }
            legend(&bottom, None, &entries, 3, 40, 22)
        },
    ))
}
