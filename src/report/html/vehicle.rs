//! The HTML page of a two-axle design (docs/model.md §10.6): the vehicle's table (loads,
//! centre of gravity, inertia, Olley's figures), the modes, each axle's indexes against speed
//! (figure and table) and the seat against the floor. Reads only the two-axle report's view,
//! with the quarter car's page's styles and figure helpers.

use std::fmt::Write;

use plotters::prelude::*;

use super::svg::{
    Curve, FIG_W, LIMIT_COLOR, PANEL_H, Panel, Swatch, legend, linear_panel, span, svg_doc,
};
use super::{CSS, esc};
use crate::report::vehicle::VehicleReport;
use crate::vehicle::{Axle, Load};

pub(super) const FRONT: RGBColor = RGBColor(31, 119, 180);
pub(super) const REAR: RGBColor = RGBColor(255, 127, 14);
pub(super) const SEAT: RGBColor = RGBColor(44, 160, 44);

/// Index names, titles and units as the quarter car's page gives them.
const INDEXES: [(&str, &str, &str); 7] = [
    (
        "Index1",
        "RMS body acceleration above the axle, empty",
        "m/s²",
    ),
    (
        "Index2",
        "RMS body acceleration above the axle, full",
        "m/s²",
    ),
    ("Index3", "RMS tire load coefficient, empty", "–"),
    ("Index4", "least compression, empty (< 0)", "mm"),
    ("Index5", "most compression, full (> −travel)", "mm"),
    ("Index6", "RMS workspace, empty", "mm"),
    ("Index7", "RMS workspace, full", "mm"),
];

/// The speed axis: from 0 to a little past the highest speed.
fn x_span(speeds: &[f64]) -> (f64, f64) {
    (0.0, span(speeds.iter().copied()).1)
}

/// Index1–7 of both axles against speed, each axle's limits where it has them.
fn index_figure(r: &VehicleReport, travel_mm: [f64; 2]) -> anyhow::Result<String> {
    let rows = 4;
    svg_doc(
        FIG_W,
        rows * PANEL_H,
        "Index1 to Index7 of the front and rear axle against speed",
        |root| {
            let cells = root.split_evenly((rows as usize, 2));
            for (i, (name, title, unit)) in INDEXES.iter().enumerate() {
                let curves = Axle::ALL
                    .iter()
                    .map(|&a| Curve {
                        points: r
                            .axles
                            .iter()
                            .filter(|row| row.axle == a)
                            .map(|row| (row.speed_kmh, row.indexes[i]))
                            .collect(),
                        color: if a == Axle::Front { FRONT } else { REAR },
                        dashed: false,
                        marker: Some(a as usize),
                        size: 4,
                    })
                    .collect();
                let limits = match i {
                    3 => vec![0.0],
                    4 => vec![-travel_mm[0], -travel_mm[1]],
                    _ => vec![],
                };
                let panel = Panel {
                    title: format!("{name}: {title}"),
                    x_label: "speed [km/h]",
                    y_label: format!("{name} [{unit}]"),
                    x: x_span(&r.speeds_kmh),
                    curves,
                    limits,
                    bands: vec![],
                    areas: vec![],
                    start: None,
                    chosen: None,
                };
                linear_panel(&cells[i], &panel)?;
            }
            let entries = axle_legend(&format!(
                "limit: 0 (tops out); −travel: front {:.0}, rear {:.0} mm",
                travel_mm[0], travel_mm[1]
            ));
            legend(&cells[7], Some("Legend"), &entries, 1, 40, 40)
        },
    )
}

/// The legend of a figure of both axles: each axle's colour and the limits' line, `limits`.
pub(super) fn axle_legend(limits: &str) -> Vec<(Swatch, String)> {
    vec![
        (
            Swatch::Line {
                color: FRONT,
                dashed: false,
            },
            "front axle".to_string(),
        ),
        (
            Swatch::Line {
                color: REAR,
                dashed: false,
            },
            "rear axle".to_string(),
        ),
        (
            Swatch::Line {
                color: LIMIT_COLOR,
                dashed: true,
            },
            limits.to_string(),
        ),
    ]
}

/// The seat's a_w against speed, empty and full, with the floor under it, the body above the
/// front axle and the cap.
fn seat_figure(r: &VehicleReport, cap: Option<f64>) -> anyhow::Result<String> {
    svg_doc(
        FIG_W,
        PANEL_H + 40,
        "The seat's weighted RMS acceleration against speed, with the floor and the body above the front axle",
        |root| {
            let cells = root.split_evenly((1, 2));
            for (li, load) in Load::BOTH.into_iter().enumerate() {
                let line = |f: fn(&crate::report::vehicle::SeatRow, usize) -> f64,
                            color: RGBColor,
                            dashed: bool,
                            marker: usize| Curve {
                    points: r.seat.iter().map(|s| (s.speed_kmh, f(s, li))).collect(),
                    color,
                    dashed,
                    marker: Some(marker),
                    size: 4,
                };
                let panel = Panel {
                    title: format!("a_w (ISO 2631-1 Wk), {}", load.as_str()),
                    x_label: "speed [km/h]",
                    y_label: "a_w [m/s²]".into(),
                    x: x_span(&r.speeds_kmh),
                    curves: vec![
                        line(|s, l| s.seat_weighted_rms_m_s2[l], SEAT, false, 0),
                        line(|s, l| s.floor_weighted_rms_m_s2[l], SEAT, true, 1),
                        line(|s, l| s.front_body_weighted_rms_m_s2[l], FRONT, true, 2),
                    ],
                    limits: cap.into_iter().collect(),
                    bands: vec![],
                    areas: vec![],
                    start: None,
                    chosen: None,
                };
                linear_panel(&cells[li], &panel)?;
            }
            Ok(())
        },
    )
}

/// One output of the two-axle transmissibility.
type Output = fn(&crate::vehicle::two_axle::VehicleResponse) -> f64;

/// The design's transmissibility: the seat (or the floor), the body above each axle and each
/// tire's load coefficient over the front wheel's road displacement, log axes; a colour per
/// speed (the wheelbase filter moves the peaks and the notches with it), full solid, empty
/// dashed.
fn transmissibility_figure(r: &VehicleReport, seat: bool) -> anyhow::Result<String> {
    let outputs: [(&str, &str, Output); 5] = [
        if seat {
            (
                "Seat acceleration / road displacement",
                "seat / road [1/s²]",
                |x| x.seat_acceleration.norm(),
            )
        } else {
            (
                "Body acceleration at the front axle / road",
                "body / road [1/s²]",
                |x| x.floor_acceleration.norm(),
            )
        },
        (
            "Body above the front axle / road",
            "acceleration / road [1/s²]",
            |x| x.front_body_acceleration.norm(),
        ),
        (
            "Body above the rear axle / road",
            "acceleration / road [1/s²]",
            |x| x.rear_body_acceleration.norm(),
        ),
        (
            "Front tire load coefficient / road",
            "tire load coefficient / road [1/m]",
            |x| x.front_tire_load.norm(),
        ),
        (
            "Rear tire load coefficient / road",
            "tire load coefficient / road [1/m]",
            |x| x.rear_tire_load.norm(),
        ),
    ];
    let rows = 3;
    svg_doc(
        FIG_W,
        rows * PANEL_H,
        "Transmissibility of the design against frequency, at each speed (the rear wheel's road the front's L/v later)",
        |root| {
            let cells = root.split_evenly((rows as usize, 2));
            let color = |v: f64| {
                super::figures::speed_color(r.speeds_kmh.iter().position(|&s| s == v).unwrap_or(0))
            };
            for (oi, &(title, y_label, get)) in outputs.iter().enumerate() {
                let curves: Vec<Curve> = r
                    .transmissibility
                    .iter()
                    .map(|t| Curve {
                        points: t
                            .responses
                            .iter()
                            .map(|x| (x.frequency_hz, get(x)))
                            .collect(),
                        color: color(t.speed_kmh),
                        dashed: t.load == Load::Empty,
                        marker: None,
                        size: 0,
                    })
                    .collect();
                let x = (
                    crate::look::TRANSMISSIBILITY_MIN_HZ,
                    crate::look::TRANSMISSIBILITY_MAX_HZ,
                    "frequency [Hz]",
                );
                super::figures::log_panel(&cells[oi], title, x, y_label, &curves)?;
            }
            let mut entries: Vec<(Swatch, String)> = r
                .speeds_kmh
                .iter()
                .map(|&v| {
                    (
                        Swatch::Line {
                            color: color(v),
                            dashed: false,
                        },
                        format!("{v} km/h"),
                    )
                })
                .collect();
            entries.push((
                Swatch::Line {
                    color: RGBColor(90, 90, 90),
                    dashed: false,
                },
                "full".into(),
            ));
            entries.push((
                Swatch::Line {
                    color: RGBColor(90, 90, 90),
                    dashed: true,
                },
                "empty".into(),
            ));
            legend(&cells[5], Some("Legend"), &entries, 1, 40, 40)
        },
    )
}

fn seat_legend(o: &mut String, cap: Option<f64>) {
    let _ = writeln!(
        o,
        "<figcaption>Solid green: the seat; dashed green: the floor it is mounted on; dashed blue: the body above the front axle{}. Means over the seeds.</figcaption>",
        cap.map_or(String::new(), |c| format!(
            "; dashed red: the cap seat_weighted_rms_m_s2 = {c} m/s²"
        ))
    );
}

/// The page.
pub(crate) fn render(
    r: &VehicleReport,
    travel_mm: [f64; 2],
    seat_cap: Option<f64>,
) -> anyhow::Result<String> {
    let mut o = String::new();
    let title = format!("Two-axle vehicle report: {}", r.name);
    let _ = write!(
        o,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>{}</title>\n<style>{CSS}</style>\n</head>\n<body>\n<header>\n<h1>{}</h1>\n",
        esc(&title),
        esc(&title)
    );
    if !r.description.is_empty() {
        let _ = writeln!(o, "<p class=\"desc\">{}</p>", esc(&r.description));
    }
    let speeds: Vec<String> = r.speeds_kmh.iter().map(|v| format!("{v}")).collect();
    let seeds: Vec<String> = r.seeds.iter().map(|s| s.to_string()).collect();
    let _ = writeln!(o, "<table class=\"kv\">");
    for (k, v) in [
        ("Layout", format!("two-axle, wheelbase {} m", r.wheelbase_m)),
        ("Road", r.road.clone()),
        ("Speeds", format!("{} km/h", speeds.join(", "))),
        ("Seeds", seeds.join(", ")),
        (
            "Design, front corner",
            format!(
                "{:.1} N/mm, tension {:.2} / compression {:.2} N·s/mm (ratio {:.2})",
                r.design.front[0], r.design.front[1], r.design.front[2], r.design.front[3]
            ),
        ),
        (
            "Design, rear corner",
            format!(
                "{:.1} N/mm, tension {:.2} / compression {:.2} N·s/mm (ratio {:.2})",
                r.design.rear[0], r.design.rear[1], r.design.rear[2], r.design.rear[3]
            ),
        ),
    ] {
        let _ = writeln!(o, "<tr><th>{}</th><td>{}</td></tr>", esc(k), esc(&v));
    }
    for l in r.measured_parts.iter().flat_map(|p| p.lines()) {
        let (k, v) = l.split_once(": ").unwrap_or(("", &l));
        let _ = writeln!(o, "<tr><th>{}</th><td>{}</td></tr>", esc(k), esc(v));
    }
    if let Some(n) = r.measured_frequency_domain {
        let _ = writeln!(o, "<tr><th>frequency domain</th><td>{}</td></tr>", esc(n));
    }
    let _ = writeln!(o, "</table>");
    let verdict = if r.feasible {
        "<span class=\"ok\">meets every limit at every speed and seed</span>".to_string()
    } else {
        "<span class=\"no\">does not meet every limit</span>".to_string()
    };
    let binding = r.binding.as_ref().map_or(String::new(), |b| {
        format!(
            " The limit with the least margin: <b>{}</b> at {} km/h, seed {}, margin {:+.1} %.",
            esc(&b.limit),
            b.speed_kmh,
            b.seed,
            100.0 * b.margin
        )
    });
    let _ = writeln!(o, "<p class=\"key\">The design {verdict}.{binding}</p>");
    super::run_alone(&mut o, &crate::report::vehicle::design_toml(r));
    let _ = writeln!(o, "</header>");

    o.push_str(&super::vehicle_stages::sections(r, travel_mm, seat_cap)?);
    // The vehicle at each load.
    let _ = writeln!(
        o,
        "<section class=\"vehicle\">\n<h2>The vehicle</h2>\n<table>\n<tr><th>load</th><th>front axle load [kg]</th><th>rear axle load [kg]</th><th>sprung mass [kg]</th><th>CG behind the front axle [m]</th><th>pitch inertia [kg·m²]</th><th>DI = r²/(a·b)</th><th>partial front [Hz]</th><th>partial rear [Hz]</th><th>rear/front</th><th>ζ front</th><th>ζ rear</th></tr>"
    );
    for f in &r.loads {
        let _ = writeln!(
            o,
            "<tr><td>{}</td><td class=\"n\">{:.0}</td><td class=\"n\">{:.0}</td><td class=\"n\">{:.0}</td><td class=\"n\">{:.3}</td><td class=\"n\">{:.0}</td><td class=\"n\">{:.3}</td><td class=\"n\">{:.3}</td><td class=\"n\">{:.3}</td><td class=\"n\">{:.3}</td><td class=\"n\">{:.3}</td><td class=\"n\">{:.3}</td></tr>",
            f.load.as_str(),
            f.axle_loads_kg[0],
            f.axle_loads_kg[1],
            f.body.sprung_mass_kg,
            f.body.cg_from_front_axle_m,
            f.body.pitch_inertia_kg_m2,
            f.dynamic_index,
            f.partial_frequency_hz[0],
            f.partial_frequency_hz[1],
            f.frequency_ratio,
            f.partial_damping_ratio[0],
            f.partial_damping_ratio[1]
        );
    }
    let _ = writeln!(
        o,
        "</table>\n<p>Olley's flat-ride guidance puts the rear's partial frequency slightly above the front's (rear/front a little over 1) and DI near 1; shown as information, not as a limit.</p>"
    );
    let _ = writeln!(
        o,
        "<h3>Modes</h3>\n<table>\n<tr><th>load</th><th>mode</th><th>frequency [Hz]</th><th>ζ</th><th>energy share</th><th>node behind the front axle [m]</th></tr>"
    );
    for f in &r.loads {
        for m in &f.modes {
            let _ = writeln!(
                o,
                "<tr><td>{}</td><td>{}</td><td class=\"n\">{:.3}</td><td class=\"n\">{:.3}{}</td><td class=\"n\">{:.2}</td><td class=\"n\">{}</td></tr>",
                f.load.as_str(),
                m.label.as_str(),
                m.frequency_hz,
                m.damping_ratio,
                if m.overdamped { " (overdamped)" } else { "" },
                m.share,
                m.node_from_front_axle_m
                    .map_or("–".to_string(), |x| format!("{x:.2}"))
            );
        }
    }
    let _ = writeln!(o, "</table>");
    let _ = writeln!(
        o,
        "<h3>Transmissibility</h3>\n<figure data-figure=\"transmissibility\">\n{}\n<figcaption>The linear model (each damper at its equivalent symmetric coefficient, stops out of contact, tires on the ground), per unit road displacement under the front wheel; the rear wheel's road is the same L/v later, so each speed has its own peaks and notches (docs/model.md §10.4). The values are <code>transmissibility.parquet</code>.</figcaption>\n</figure>\n</section>",
        transmissibility_figure(r, r.has_seat)?
    );

    // Each axle's indexes.
    let _ = writeln!(
        o,
        "<section class=\"axles\">\n<h2>Each axle's indexes</h2>\n<figure data-figure=\"indexes\">\n{}\n<figcaption>Means over the seeds (Index4 the highest, Index5 the lowest). Index1/2 are the body's acceleration above that axle.</figcaption>\n</figure>",
        index_figure(r, travel_mm)?
    );
    let _ = writeln!(
        o,
        "<table>\n<tr><th>axle</th><th>speed [km/h]</th><th>Index1 [m/s²]</th><th>Index2 [m/s²]</th><th>Index3 [–]</th><th>Index4 [mm]</th><th>Index5 [mm]</th><th>Index6 [mm]</th><th>Index7 [mm]</th></tr>"
    );
    for row in &r.axles {
        let t = travel_mm[row.axle as usize];
        let bad = row.indexes[3] >= 0.0 || row.indexes[4] <= -t;
        let _ = write!(
            o,
            "<tr{}><td>{}</td><td class=\"n\">{}</td>",
            if bad { " class=\"bad\"" } else { "" },
            row.axle.as_str(),
            row.speed_kmh
        );
        for (i, v) in row.indexes.iter().enumerate() {
            let digits = if i < 3 { 3 } else { 1 };
            let _ = write!(o, "<td class=\"n\">{v:.digits$}</td>");
        }
        let _ = writeln!(o, "</tr>");
    }
    let _ = writeln!(o, "</table>\n</section>");

    // The seat.
    // The seat's section where its runs gave figures (not where every run diverged).
    if r.has_seat
        && r.seat
            .iter()
            .any(|s| s.seat_weighted_rms_m_s2[0].is_finite())
    {
        let _ = writeln!(
            o,
            "<section class=\"seat\">\n<h2>The driver's seat</h2>\n<figure data-figure=\"seat\">\n{}",
            seat_figure(r, seat_cap)?
        );
        seat_legend(&mut o, seat_cap);
        let _ = writeln!(
            o,
            "</figure>\n<table>\n<tr><th>speed [km/h]</th><th>load</th><th>seat a_w [m/s²]</th><th>floor a_w [m/s²]</th><th>body above front a_w [m/s²]</th><th>SEAT [%]</th><th>VDV [m/s^1.75]</th><th>seat travel peak [mm]</th><th>RMS pitch acc. [rad/s²]</th><th>stationary estimate of seat a_w [m/s²]</th></tr>"
        );
        for s in &r.seat {
            for (li, load) in Load::BOTH.into_iter().enumerate() {
                let over = seat_cap.is_some_and(|c| s.seat_weighted_rms_m_s2[li] > c);
                let _ = writeln!(
                    o,
                    "<tr{}><td class=\"n\">{}</td><td>{}</td><td class=\"n\">{:.3}</td><td class=\"n\">{:.3}</td><td class=\"n\">{:.3}</td><td class=\"n\">{:.1}</td><td class=\"n\">{:.2}</td><td class=\"n\">{:.1}</td><td class=\"n\">{:.3}</td><td class=\"n\">{}</td></tr>",
                    if over { " class=\"bad\"" } else { "" },
                    s.speed_kmh,
                    load.as_str(),
                    s.seat_weighted_rms_m_s2[li],
                    s.floor_weighted_rms_m_s2[li],
                    s.front_body_weighted_rms_m_s2[li],
                    s.seat_effective_amplitude_pct[li],
                    s.seat_vdv_m_s175[li],
                    s.seat_travel_peak_mm[li],
                    s.rms_pitch_acceleration_rad_s2[li],
                    s.stationary_seat_weighted_rms_m_s2[li]
                        .map_or("–".to_string(), |v| format!("{v:.3}"))
                );
            }
        }
        let _ = writeln!(o, "</table>\n</section>");
    }
    if let Some(d) = &r.damage {
        damage_section(&mut o, r, d)?;
    }
    let _ = writeln!(
        o,
        "<section class=\"limits\">\n<h2>Limits checked</h2>\n<ul class=\"facts\">"
    );
    for l in &r.limits {
        let _ = writeln!(o, "<li>{}</li>", esc(l));
    }
    let _ = writeln!(
        o,
        "</ul>\n</section>\n<footer>suspviz {} · rendered by the run from its results</footer>\n</body>\n</html>",
        env!("CARGO_PKG_VERSION")
    );
    Ok(o)
}

/// `[damage]`: what is counted, the design's damage per axle and speed against the initial
/// selection's, and each axle's cumulative exceedance diagram.
fn damage_section(
    o: &mut String,
    r: &VehicleReport,
    d: &crate::report::view::DamageReport,
) -> anyhow::Result<()> {
    let _ = writeln!(
        o,
        "<section class=\"damage\">\n<h2>Load cycles on each axle (docs/model.md §11)</h2>\n<p>{}. {}.</p>\n<table>\n<tr><th>axle</th><th>speed [km/h]</th><th>suspension force [1/km], empty / full</th><th>× initial</th><th>tire force [1/km], empty / full</th><th>× initial</th></tr>",
        esc(&d.line()),
        esc(crate::report::view::NOT_A_LIFE)
    );
    for x in &r.axle_damage {
        let cells: Vec<String> = x
            .cells()
            .iter()
            .map(|c| format!("<td>{}</td>", esc(c)))
            .collect();
        let _ = writeln!(o, "<tr>{}</tr>", cells.concat());
    }
    let _ = writeln!(o, "</table>");
    for (axle, sp) in &r.spectra {
        let svg = super::figures::exceedance_figure(&r.speeds_kmh, sp)?;
        super::figure(
            o,
            &format!("exceedance-{}", axle.as_str()),
            &svg,
            &format!(
                "The {} axle's load spectra (spectra.parquet, seed {}): for each rainflow-counted force and load, the cycles per km whose range is at least ΔF, against ΔF (log axes), counted on every step after the warm-up; grey dashed: the initial selection.",
                axle.as_str(),
                sp.seed
            ),
        );
    }
    let _ = writeln!(o, "</section>");
    Ok(())
}
