//! The two-axle page's matching (docs/model.md §10.7, §10.8): each axle's initial
//! selection, a section per sweep (both axles' Index1–5 and the seat against the swept value,
//! the feasible band, the start and the choice, and the ranges with the limit and axle at each
//! edge), and the map (the joint region, each limit's contour, equal front and rear
//! frequency, the stages' path and the best point). Reads only the report's view.

use std::fmt::Write;

use plotters::prelude::*;

use super::esc;
use super::svg::{Curve, FIG_W, PANEL_H, Panel, Swatch, legend, linear_panel, plot_err, svg_doc};
use crate::report::vehicle::{MapView, StageView, VehicleReport};
use crate::vehicle::Axle;

use super::vehicle::{FRONT, REAR, SEAT, axle_legend};

const QUANTITIES: [(&str, &str); 5] = [
    (
        "Index1: RMS body acceleration above the axle, empty",
        "m/s²",
    ),
    ("Index2: RMS body acceleration above the axle, full", "m/s²"),
    ("Index3: RMS tire load coefficient", "–"),
    ("Index4: least compression, empty (< 0)", "mm"),
    ("Index5: most compression, full (> −travel)", "mm"),
];

/// One sweep's figure: both axles' Index1–5 and the seat's a_w against the swept value.
fn sweep_figure(
    st: &StageView,
    travel_mm: [f64; 2],
    seat_cap: Option<f64>,
    damage_cap: Option<f64>,
) -> anyhow::Result<String> {
    let damage = st.points.iter().any(|p| p.relative_damage.is_some());
    let rows = if damage { 4 } else { 3 };
    let xs: Vec<f64> = st.points.iter().map(|p| p.value).collect();
    let (x0, x1) = (
        xs.iter().copied().fold(f64::INFINITY, f64::min),
        xs.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    );
    let pad = 0.03 * (x1 - x0).max(1e-9);
    let x_label = format!("{} [{}]", st.parameter, st.unit);
    let bands: Vec<(f64, f64)> = st.ranges.iter().map(|r| (r.low, r.high)).collect();
    svg_doc(
        FIG_W,
        rows * PANEL_H,
        &format!("Both axles' indexes and the seat against {}", st.parameter),
        |root| {
            let cells = root.split_evenly((rows as usize, 2));
            for (i, (title, unit)) in QUANTITIES.iter().enumerate() {
                let curves = (0..2)
                    .map(|a| Curve {
                        points: st.points.iter().map(|p| (p.value, p.axles[a][i])).collect(),
                        color: if a == 0 { FRONT } else { REAR },
                        dashed: false,
                        marker: Some(a),
                        size: 3,
                    })
                    .collect();
                let limits = match i {
                    3 => vec![0.0],
                    4 => vec![-travel_mm[0], -travel_mm[1]],
                    _ => vec![],
                };
                linear_panel(
                    &cells[i],
                    &Panel {
                        title: (*title).to_string(),
                        x_label: "",
                        y_label: format!("[{unit}]"),
                        x: (x0 - pad, x1 + pad),
                        curves,
                        limits,
                        bands: bands.clone(),
                        areas: vec![],
                        start: Some(st.start_value),
                        chosen: Some(st.chosen_value),
                    },
                )?;
            }
            let seat: Vec<Curve> = (0..2)
                .filter_map(|l| {
                    let pts: Vec<(f64, f64)> = st
                        .points
                        .iter()
                        .filter_map(|p| p.seat_weighted_rms_m_s2.map(|s| (p.value, s[l])))
                        .collect();
                    (!pts.is_empty()).then_some(Curve {
                        points: pts,
                        color: SEAT,
                        dashed: l == 1,
                        marker: Some(2),
                        size: 3,
                    })
                })
                .collect();
            let mut entries = axle_legend(&format!(
                "limit: 0; −travel front {:.0}, rear {:.0} mm; seat cap{}",
                travel_mm[0],
                travel_mm[1],
                if damage { "; damage cap" } else { "" }
            ));
            let has_seat = !seat.is_empty();
            if has_seat {
                linear_panel(
                    &cells[5],
                    &Panel {
                        title: "Seat a_w (ISO 2631-1), empty solid, full dashed".into(),
                        x_label: "",
                        y_label: "[m/s²]".into(),
                        x: (x0 - pad, x1 + pad),
                        curves: seat,
                        limits: seat_cap.into_iter().collect(),
                        bands: bands.clone(),
                        areas: vec![],
                        start: Some(st.start_value),
                        chosen: Some(st.chosen_value),
                    },
                )?;
                entries.push((
                    Swatch::Line {
                        color: SEAT,
                        dashed: false,
                    },
                    "seat".into(),
                ));
            }
            if damage {
                let curves = (0..2)
                    .map(|a| Curve {
                        points: st
                            .points
                            .iter()
                            .filter_map(|p| p.relative_damage.map(|d| (p.value, d[a])))
                            .collect(),
                        color: if a == 0 { FRONT } else { REAR },
                        dashed: false,
                        marker: Some(a),
                        size: 3,
                    })
                    .collect();
                linear_panel(
                    &cells[6],
                    &Panel {
                        title: "Damage over the initial selection's (worst)".into(),
                        x_label: "",
                        y_label: "[–]".into(),
                        x: (x0 - pad, x1 + pad),
                        curves,
                        limits: damage_cap.into_iter().collect(),
                        bands: bands.clone(),
                        areas: vec![],
                        start: Some(st.start_value),
                        chosen: Some(st.chosen_value),
                    },
                )?;
                legend(&cells[7], Some(&x_label), &entries, 1, 40, 40)?;
            } else if !has_seat {
                legend(&cells[5], Some(&x_label), &entries, 1, 40, 40)?;
            }
            Ok(())
        },
    )
}

/// The map: every point (filled where feasible), each limit's contour in its own colour, the
/// line of equal front and rear frequency, the stages' path and the best point.
fn map_figure(m: &MapView) -> anyhow::Result<String> {
    let (contours, equal) = (&m.contours, &m.equal_frequency);
    let palette = [
        RGBColor(220, 50, 47),
        RGBColor(38, 139, 210),
        RGBColor(211, 54, 130),
        RGBColor(181, 137, 0),
        RGBColor(42, 161, 152),
        RGBColor(108, 113, 196),
    ];
    let span = |v: &[f64]| {
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let pad = 0.04 * (hi - lo).max(1e-9);
        (lo - pad, hi + pad)
    };
    let (xr, yr) = (span(&m.x_values), span(&m.y_values));
    svg_doc(
        FIG_W,
        2 * PANEL_H,
        &format!("Map of {} and {}", m.x, m.y),
        |root| {
            let (plot, key) = root.split_horizontally(620);
            let mut chart = ChartBuilder::on(&plot)
                .caption(format!("{} × {}", m.x, m.y), ("sans-serif", 16))
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
                .map_err(plot_err)?;
            chart
                .configure_mesh()
                .x_desc(format!("{} [{}]", m.x, m.x_unit))
                .y_desc(format!("{} [{}]", m.y, m.y_unit))
                .light_line_style(WHITE)
                .draw()
                .map_err(plot_err)?;
            let ny = m.y_values.len();
            let feasible = |i: usize, j: usize| {
                m.columns[i]
                    .ranges
                    .iter()
                    .any(|r| m.y_values[j] >= r.low - 1e-9 && m.y_values[j] <= r.high + 1e-9)
            };
            // With [damage]: a ring per point on the heatmaps' scale, the worst damage ratio.
            if let Some((lo, hi)) = m.damage_span() {
                for (k, d) in m.relative_damage.iter().enumerate() {
                    // A point that diverged everywhere has no ring.
                    let Some(d) = *d else { continue };
                    let (x, y) = (m.x_values[k / ny], m.y_values[k % ny]);
                    let [r, g, b] = crate::look::scale_color((d - lo) / (hi - lo).max(1e-12));
                    chart
                        .draw_series(std::iter::once(Circle::new(
                            (x, y),
                            8,
                            RGBColor(r, g, b).filled(),
                        )))
                        .map_err(plot_err)?;
                }
            }
            for (i, &x) in m.x_values.iter().enumerate() {
                for (j, &y) in m.y_values.iter().enumerate().take(ny) {
                    let style = if feasible(i, j) {
                        RGBColor(60, 170, 80).filled()
                    } else {
                        RGBColor(190, 190, 190).stroke_width(1)
                    };
                    chart
                        .draw_series(std::iter::once(Circle::new((x, y), 4, style)))
                        .map_err(plot_err)?;
                }
            }
            for (k, (_, segs)) in contours.iter().enumerate() {
                let c = palette[k % palette.len()];
                for s in segs {
                    chart
                        .draw_series(LineSeries::new(s.iter().copied(), c.stroke_width(3)))
                        .map_err(plot_err)?;
                }
            }
            for s in equal {
                chart
                    .draw_series(DashedLineSeries::new(
                        s.iter().copied(),
                        6,
                        4,
                        BLACK.stroke_width(2),
                    ))
                    .map_err(plot_err)?;
            }
            if !m.path.is_empty() {
                chart
                    .draw_series(LineSeries::new(
                        m.path.iter().map(|p| (p[0], p[1])),
                        RGBColor(90, 150, 240).stroke_width(2),
                    ))
                    .map_err(plot_err)?;
            }
            chart
                .draw_series(std::iter::once(Cross::new(
                    (m.best[0], m.best[1]),
                    8,
                    RGBColor(230, 120, 0).stroke_width(3),
                )))
                .map_err(plot_err)?;
            let mut entries: Vec<(Swatch, String)> = contours
                .iter()
                .enumerate()
                .map(|(k, (l, _))| {
                    (
                        Swatch::Line {
                            color: palette[k % palette.len()],
                            dashed: false,
                        },
                        format!("{l}: = 0"),
                    )
                })
                .collect();
            entries.push((
                Swatch::Line {
                    color: BLACK,
                    dashed: true,
                },
                "rear f = front f (full)".into(),
            ));
            if !m.path.is_empty() {
                entries.push((
                    Swatch::Line {
                        color: RGBColor(90, 150, 240),
                        dashed: false,
                    },
                    "the stages' path".into(),
                ));
            }
            entries.push((
                Swatch::Line {
                    color: RGBColor(230, 120, 0),
                    dashed: false,
                },
                "best point (×); green: feasible".into(),
            ));
            legend(&key, Some("Legend"), &entries, 1, 20, 40)
        },
    )
}

/// The initial selection, each sweep's section and the map's, as HTML.
pub(super) fn sections(
    r: &VehicleReport,
    travel_mm: [f64; 2],
    seat_cap: Option<f64>,
) -> anyhow::Result<String> {
    let mut o = String::new();
    if let Some(i) = &r.initial {
        let _ = writeln!(
            o,
            "<section class=\"initial\">\n<h2>Initial selection</h2>\n<p>Per corner, from each axle's full-load sprung mass: k0 = m·(2πf)², c0 = 2ζ·sqrt(k0·m).</p>\n<table>\n<tr><th>axle</th><th>sprung mass per corner, full [kg]</th><th>f [Hz]</th><th>ζ</th><th>k0 [N/mm]</th><th>c0 [N·s/mm]</th></tr>"
        );
        let axles = [(Axle::Front, &i.front), (Axle::Rear, &i.rear)];
        // A measured part's value is marked, and a target it made unused is not printed.
        for (a, x) in axles {
            let cells: Vec<String> = x
                .cells(a, "–")
                .iter()
                .map(|c| format!("<td>{}</td>", esc(c)))
                .collect();
            let _ = writeln!(o, "<tr>{}</tr>", cells.concat());
        }
        let _ = writeln!(o, "</table>");
        for (a, x) in axles {
            if let Some(n) = x.measured_note(a) {
                let _ = writeln!(o, "<p>{}.</p>", esc(&n));
            }
        }
        let _ = writeln!(o, "</section>");
    }
    for (k, st) in r.stages.iter().enumerate() {
        let _ = writeln!(
            o,
            "<section class=\"sweep\" data-stage=\"{}\" data-axle=\"{}\">\n<h2>Sweep {}: {}, {} axle</h2>",
            st.stage,
            st.axle.as_str(),
            k + 1,
            esc(st.stage),
            st.axle.as_str()
        );
        // The figures empty / full, as the JSON's `figures` has them.
        let f = &st.figures;
        let hz = |pitch: bool| {
            format!(
                "{} / {}",
                f.mode_hz(pitch, 0, "–"),
                f.mode_hz(pitch, 1, "–")
            )
        };
        // With nothing feasible, how the choice was made, in the text report's words.
        let note = st.infeasible_note().map_or(String::new(), |n| {
            let mut c = n.chars();
            let first: String = c
                .next()
                .map(|ch| ch.to_uppercase().collect())
                .unwrap_or_default();
            format!(" {}.", esc(&(first + c.as_str())))
        });
        let _ = writeln!(
            o,
            "<p>{} from {:.2} to <b>{:.2} {}</b>.{note} At the choice, empty / full: rear/front partial frequency {:.3} / {:.3}, bounce {} Hz, pitch {} Hz, DI {:.2} / {:.2}.</p>",
            esc(&st.parameter),
            st.start_value,
            st.chosen_value,
            esc(st.unit),
            f.frequency_ratio[0],
            f.frequency_ratio[1],
            hz(false),
            hz(true),
            f.dynamic_index[0],
            f.dynamic_index[1]
        );
        let _ = writeln!(
            o,
            "<figure data-figure=\"sweep{k}\">\n{}\n<figcaption>Blue circles: the front axle; orange triangles: the rear; green squares: the seat (full dashed). Worst over speeds and seeds (Index1–3 and the seat the highest, Index4 the highest, Index5 the lowest); red dashes: the limits; shaded: feasible; dotted: the start; black dashes: the choice.</figcaption>\n</figure>",
            sweep_figure(
                st,
                travel_mm,
                seat_cap,
                r.damage.as_ref().and_then(|d| d.relative_damage_cap)
            )?
        );
        let _ = writeln!(
            o,
            "<table>\n<tr><th>feasible from</th><th>limit there</th><th>to</th><th>limit there</th></tr>"
        );
        for rg in &st.ranges {
            let _ = writeln!(
                o,
                "<tr><td>{:.2}</td><td>{}</td><td>{:.2}</td><td>{}</td></tr>",
                rg.low,
                esc(rg.low_limit.as_deref().unwrap_or("grid end")),
                rg.high,
                esc(rg.high_limit.as_deref().unwrap_or("grid end"))
            );
        }
        if st.ranges.is_empty() {
            let _ = writeln!(
                o,
                "<tr><td colspan=\"4\">none; binding: {}</td></tr>",
                esc(st.binding.as_deref().unwrap_or("–"))
            );
        }
        let _ = writeln!(o, "</table>\n</section>");
    }
    if let Some(m) = &r.map {
        let _ = writeln!(
            o,
            "<section class=\"map\">\n<h2>Map: {} × {}</h2>\n<p>{:.0} % of the map is feasible. Best point: {} {:.2}, {} {:.2}{}.{}</p>\n<figure data-figure=\"map\">\n{}\n</figure>\n</section>",
            esc(&m.x),
            esc(&m.y),
            100.0 * m.feasible_fraction,
            esc(&m.x),
            m.best[0],
            esc(&m.y),
            m.best[1],
            if m.best_feasible {
                ""
            } else {
                " (nothing is feasible: the least violating)"
            },
            match (m.best_relative_damage, m.damage_span()) {
                (Some(d), Some((lo, hi))) => format!(
                    " Rings: each point's worst pseudo-damage over the initial selection's (both axles), from dark purple (least, {lo:.2}) to yellow (most, {hi:.2}); {d:.3} at the best point, and a third axis of the Pareto front."
                ),
                _ => String::new(),
            },
            map_figure(m)?
        );
    }
    Ok(o)
}
