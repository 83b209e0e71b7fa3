//! The page's SVG: its palette and fonts, the document wrapper, and the axis and drawing
//! helpers every figure uses (panels of curves, limits and bands; log axes; legends).

use anyhow::anyhow;
use plotters::coord::Shift;
use plotters::coord::combinators::{LogCoord, WithKeyPoints};
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::esc;

/// One colour per speed, in the report's (numeric) order, in every figure (no red: red is a limit).
pub(super) const SPEED_COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(23, 190, 207),
    RGBColor(227, 119, 194),
    RGBColor(188, 189, 34),
];
pub(super) const LIMIT_COLOR: RGBColor = RGBColor(192, 0, 0);
pub(super) const BAND_COLOR: RGBColor = RGBColor(120, 200, 120);
pub(super) const BAND_ALPHA: f64 = 0.25;
pub(super) const CHOSEN_COLOR: RGBColor = RGBColor(0, 0, 0);
pub(super) const START_COLOR: RGBColor = RGBColor(150, 150, 150);
pub(super) const GRID_COLOR: RGBColor = RGBColor(232, 232, 232);
/// Partial (uncoupled body), body mode, wheel-hop mode.
pub(super) const MODE_COLORS: [RGBColor; 3] = [
    RGBColor(42, 157, 143),
    RGBColor(31, 59, 115),
    RGBColor(170, 51, 119),
];
pub(super) const DESIGN_COLOR: RGBColor = RGBColor(31, 59, 115);
pub(super) const INITIAL_COLOR: RGBColor = RGBColor(160, 160, 160);

pub(super) const FONT: &str = "sans-serif";
/// Font sizes as plotters takes them (its SVG writes size / 1.24 as the CSS size).
pub(super) const CAPTION: f64 = 20.0;
pub(super) const AXIS_DESC: f64 = 17.0;
pub(super) const TICKS: f64 = 16.0;
pub(super) const LEGEND: f64 = 17.0;

/// Width of every figure in CSS pixels; panels are laid out two across.
pub(super) const FIG_W: u32 = 960;
pub(super) const PANEL_H: u32 = 300;

pub(super) type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// Tick label: decimals from the axis span, so neighbouring ticks differ.
pub(super) fn tick(v: f64, span: f64) -> String {
    // A value no design gives (an edited table): its hundreds of digits would cover the page.
    if v.abs() >= 1e9 {
        return format!("{v:.2e}").replace('-', "−");
    }
    let d = (1.0 - span.abs().max(1e-12).log10().floor()).clamp(0.0, 6.0) as usize;
    let s = format!("{v:.d$}");
    if s.trim_start_matches('-')
        .trim_matches(|c| c == '0' || c == '.')
        .is_empty()
    {
        "0".into()
    } else {
        s.replace('-', "−")
    }
}

/// A curve in a panel; NaN values break it.
pub(super) struct Curve {
    pub(super) points: Vec<(f64, f64)>,
    pub(super) color: RGBColor,
    pub(super) dashed: bool,
    /// Marker shape at every point (0 circle, 1 triangle, 2 square, 3 cross).
    pub(super) marker: Option<usize>,
    /// Marker radius, px.
    pub(super) size: i32,
}

/// A legend entry's symbol.
pub(super) enum Swatch {
    Line { color: RGBColor, dashed: bool },
    Marker(usize),
    Band,
}

/// A shaded area: (x, low, high) per point, and its colour.
pub(super) type Shade = (Vec<(f64, f64, f64)>, RGBColor);

pub(super) struct Panel<'a> {
    pub(super) title: String,
    pub(super) x_label: &'a str,
    pub(super) y_label: String,
    pub(super) x: (f64, f64),
    pub(super) curves: Vec<Curve>,
    /// Horizontal limit lines.
    pub(super) limits: Vec<f64>,
    /// Feasible ranges of the swept value.
    pub(super) bands: Vec<(f64, f64)>,
    /// Shaded areas between two curves: (x, low, high) and a colour.
    pub(super) areas: Vec<Shade>,
    pub(super) start: Option<f64>,
    pub(super) chosen: Option<f64>,
}

pub(super) fn svg_doc(
    w: u32,
    h: u32,
    label: &str,
    draw: impl FnOnce(&Area) -> anyhow::Result<()>,
) -> anyhow::Result<String> {
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_err)?;
        draw(&root)?;
        root.present().map_err(plot_err)?;
    }
    // Inline SVG in HTML needs no namespace declaration; dropping it leaves the page with
    // no URL at all. The label is what a screen reader says.
    let buf = buf.replacen(" xmlns=\"http://www.w3.org/2000/svg\"", "", 1);
    Ok(buf.replacen(
        "<svg ",
        &format!("<svg role=\"img\" aria-label=\"{}\" ", esc(label)),
        1,
    ))
}

pub(super) fn plot_err<E: std::error::Error + Send + Sync>(
    e: DrawingAreaErrorKind<E>,
) -> anyhow::Error {
    anyhow!("drawing a figure: {e}")
}

/// Lower and upper bound of the finite values, padded by 6 %.
pub(super) fn span(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 * (1.0 + lo.abs()) {
        let d = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
        return (lo - d, hi + d);
    }
    let pad = (hi - lo) * 0.06;
    (lo - pad, hi + pad)
}

/// Runs of consecutive finite points.
pub(super) fn segments(points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    let mut out = vec![];
    let mut cur = vec![];
    for &p in points {
        if p.0.is_finite() && p.1.is_finite() {
            cur.push(p);
        } else if !cur.is_empty() {
            out.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

pub(super) fn shape(color: RGBColor, width: u32) -> ShapeStyle {
    ShapeStyle {
        color: color.to_rgba(),
        filled: false,
        stroke_width: width,
    }
}

pub(super) fn linear_panel(area: &Area, p: &Panel) -> anyhow::Result<()> {
    let all_y = p
        .curves
        .iter()
        .flat_map(|c| c.points.iter().map(|q| q.1))
        .chain(p.limits.iter().copied())
        .chain(
            p.areas
                .iter()
                .flat_map(|a| a.0.iter().flat_map(|q| [q.1, q.2])),
        );
    let (y0, y1) = span(all_y);
    let (x0, x1) = p.x;
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, (FONT, CAPTION))
        .margin_top(6)
        .margin_left(8)
        .margin_right(18)
        .margin_bottom(4)
        .x_label_area_size(46)
        .y_label_area_size(66)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(plot_err)?;
    let xs = x1 - x0;
    mesh(&mut chart, p.x_label, &p.y_label, (x0, x1), (y0, y1), true)?;
    // Feasible ranges: at least 1.5 % of the axis wide, so a one-point range shows.
    let min_w = xs * 0.015;
    chart
        .draw_series(p.bands.iter().map(|&(a, b)| {
            let (a, b) = if b - a < min_w {
                ((a + b) / 2.0 - min_w / 2.0, (a + b) / 2.0 + min_w / 2.0)
            } else {
                (a, b)
            };
            Rectangle::new([(a, y0), (b, y1)], BAND_COLOR.mix(BAND_ALPHA).filled())
        }))
        .map_err(plot_err)?;
    for (area, color) in &p.areas {
        let lows: Vec<(f64, f64)> = area.iter().map(|q| (q.0, q.1)).collect();
        for seg in segments(&lows) {
            let (a, b) = (seg[0].0, seg[seg.len() - 1].0);
            let mut poly = seg.clone();
            poly.extend(
                area.iter()
                    .rev()
                    .filter(|q| q.0 >= a && q.0 <= b && q.2.is_finite())
                    .map(|q| (q.0, q.2)),
            );
            chart
                .draw_series(std::iter::once(Polygon::new(
                    poly,
                    color.mix(0.18).filled(),
                )))
                .map_err(plot_err)?;
        }
    }
    if let Some(s) = p.start {
        chart
            .draw_series(DashedLineSeries::new(
                [(s, y0), (s, y1)],
                2,
                4,
                shape(START_COLOR, 2),
            ))
            .map_err(plot_err)?;
    }
    for &l in &p.limits {
        chart
            .draw_series(DashedLineSeries::new(
                [(x0, l), (x1, l)],
                8,
                5,
                shape(LIMIT_COLOR, 2),
            ))
            .map_err(plot_err)?;
    }
    if let Some(c) = p.chosen {
        chart
            .draw_series(DashedLineSeries::new(
                [(c, y0), (c, y1)],
                7,
                4,
                shape(CHOSEN_COLOR, 2),
            ))
            .map_err(plot_err)?;
    }
    draw_curves(&mut chart, &p.curves)?;
    Ok(())
}

/// The axes of a panel: descriptions, ticks numbered from the spans, a light grid (or none).
pub(super) fn mesh<'a>(
    chart: &mut ChartContext<
        'a,
        SVGBackend<'a>,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    x_label: &str,
    y_label: &str,
    x: (f64, f64),
    y: (f64, f64),
    grid: bool,
) -> anyhow::Result<()> {
    let (xs, ys) = (x.1 - x.0, y.1 - y.0);
    let fx = move |v: &f64| tick(*v, xs);
    let fy = move |v: &f64| tick(*v, ys);
    let mut m = chart.configure_mesh();
    if !grid {
        m.disable_mesh();
    }
    m.x_desc(x_label)
        .y_desc(y_label)
        .x_labels(7)
        .y_labels(8)
        .max_light_lines(1)
        .light_line_style(GRID_COLOR)
        .bold_line_style(GRID_COLOR)
        .label_style((FONT, TICKS))
        .axis_desc_style((FONT, AXIS_DESC))
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .draw()
        .map_err(plot_err)?;
    Ok(())
}

pub(super) fn draw_curves<'a, X, Y>(
    chart: &mut ChartContext<'a, SVGBackend<'a>, Cartesian2d<X, Y>>,
    curves: &[Curve],
) -> anyhow::Result<()>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    for c in curves {
        for seg in segments(&c.points) {
            if c.dashed {
                chart
                    .draw_series(DashedLineSeries::new(seg.clone(), 7, 5, shape(c.color, 2)))
                    .map_err(plot_err)?;
            } else {
                chart
                    .draw_series(LineSeries::new(seg.clone(), shape(c.color, 2)))
                    .map_err(plot_err)?;
            }
            if let Some(m) = c.marker {
                let (st, r) = (c.color.filled(), c.size);
                match m % 4 {
                    0 => chart.draw_series(seg.iter().map(|&q| Circle::new(q, r, st))),
                    1 => chart.draw_series(seg.iter().map(|&q| TriangleMarker::new(q, r + 2, st))),
                    2 => chart
                        .draw_series(seg.iter().map(|&q| {
                            EmptyElement::at(q) + Rectangle::new([(-r, -r), (r, r)], st)
                        })),
                    _ => chart
                        .draw_series(seg.iter().map(|&q| Cross::new(q, r + 1, shape(c.color, 2)))),
                }
                .map_err(plot_err)?;
            }
        }
    }
    Ok(())
}

/// Legend entries in `cols` columns, from the top left of `area`.
pub(super) fn legend(
    area: &Area,
    title: Option<&str>,
    entries: &[(Swatch, String)],
    cols: usize,
    left: i32,
    top: i32,
) -> anyhow::Result<()> {
    let (w, _) = area.dim_in_pixel();
    let col_w = (w as i32 - left) / cols.max(1) as i32;
    let row_h = 26;
    let text = TextStyle::from((FONT, LEGEND).into_font())
        .color(&BLACK)
        .pos(Pos::new(HPos::Left, VPos::Center));
    let mut y0 = top;
    if let Some(t) = title {
        area.draw(&Text::new(
            t.to_string(),
            (left, y0),
            TextStyle::from((FONT, LEGEND, FontStyle::Bold).into_font())
                .pos(Pos::new(HPos::Left, VPos::Center)),
        ))
        .map_err(plot_err)?;
        y0 += row_h + 2;
    }
    for (i, (sw, label)) in entries.iter().enumerate() {
        let x = left + (i % cols) as i32 * col_w;
        let y = y0 + (i / cols) as i32 * row_h;
        match sw {
            Swatch::Line { color, dashed } => {
                if *dashed {
                    area.draw(&DashedPathElement::new(
                        [(x, y), (x + 34, y)],
                        7,
                        5,
                        shape(*color, 2),
                    ))
                    .map_err(plot_err)?;
                } else {
                    area.draw(&PathElement::new([(x, y), (x + 34, y)], shape(*color, 3)))
                        .map_err(plot_err)?;
                }
            }
            Swatch::Marker(m) => {
                let st = BLACK.filled();
                let c = (x + 17, y);
                match m % 4 {
                    0 => area.draw(&Circle::new(c, 4, st)),
                    1 => area.draw(&TriangleMarker::new(c, 6, st)),
                    2 => area.draw(&Rectangle::new(
                        [(c.0 - 4, c.1 - 4), (c.0 + 4, c.1 + 4)],
                        st,
                    )),
                    _ => area.draw(&Cross::new(c, 5, shape(BLACK, 2))),
                }
                .map_err(plot_err)?;
            }
            Swatch::Band => {
                area.draw(&Rectangle::new(
                    [(x, y - 8), (x + 34, y + 8)],
                    BAND_COLOR.mix(BAND_ALPHA * 1.6).filled(),
                ))
                .map_err(plot_err)?;
            }
        }
        area.draw(&Text::new(label.clone(), (x + 44, y), text.clone()))
            .map_err(plot_err)?;
    }
    Ok(())
}

/// A log axis from `lo` to `hi` with labelled ticks at 1, 2, 5 × 10ⁿ (`dense`) or 10ⁿ, and
/// light grid lines at every integer multiple of 10ⁿ.
pub(super) fn log_axis(lo: f64, hi: f64, dense: bool) -> WithKeyPoints<LogCoord<f64>> {
    let mut bold = vec![];
    let mut light = vec![];
    for e in (lo.log10().floor() as i32)..=(hi.log10().ceil() as i32) {
        let d = 10f64.powi(e);
        for m in 1..10 {
            let v = d * m as f64;
            if v < lo * (1.0 - 1e-9) || v > hi * (1.0 + 1e-9) {
                continue;
            }
            if m == 1 || (dense && (m == 2 || m == 5)) {
                bold.push(v);
            } else {
                light.push(v);
            }
        }
    }
    (lo..hi)
        .log_scale()
        .with_key_points(bold)
        .with_light_points(light)
}

/// A tick of a log axis: 0.1, 0.2, 0.5, 1, 2, 5, 10, …, 1e4 and beyond in exponent form.
pub(super) fn log_tick(v: f64) -> String {
    if (1e-3..1e5).contains(&v) {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{v:.0e}")
    }
}
