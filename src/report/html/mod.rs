//! `suspviz report --format html`: one self-contained page for a design review. The figures
//! of the method (Index1–7, frequencies and damping ratios against each stage's swept value,
//! the chosen design's transmissibility) are inline SVG drawn with plotters; the tables are
//! those of the text report. No scripts, no external fonts, styles or images: the page reads
//! the same offline and prints to PDF with one stage per page.
//!
//! Reads only the scenario, the rebuilt stages and the report built from them, and the
//! frequency-domain functions of [`crate::vehicle`].

use std::fmt::Write;

use anyhow::anyhow;
use plotters::coord::Shift;
use plotters::coord::combinators::{LogCoord, WithKeyPoints};
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::view::{ChosenCell, LoadFreq, MapReport, Report, StageReport};
use crate::method::indexes::{INDEX_INFO, engineering_units};
use crate::method::outcome::{Cell, Limit, Segment, StageResult};
use crate::method::plan::Stage;
use crate::scenario::Scenario;
use crate::vehicle::{LinearCorner, Load, Suspension};

/// One colour per speed, in the scenario's order, in every figure (no red: red is a limit).
const SPEED_COLORS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(23, 190, 207),
    RGBColor(227, 119, 194),
    RGBColor(188, 189, 34),
];
const LIMIT_COLOR: RGBColor = RGBColor(192, 0, 0);
const BAND_COLOR: RGBColor = RGBColor(120, 200, 120);
const BAND_ALPHA: f64 = 0.25;
const CHOSEN_COLOR: RGBColor = RGBColor(0, 0, 0);
const START_COLOR: RGBColor = RGBColor(150, 150, 150);
const GRID_COLOR: RGBColor = RGBColor(232, 232, 232);
/// Partial (uncoupled body), body mode, wheel-hop mode.
const MODE_COLORS: [RGBColor; 3] = [
    RGBColor(42, 157, 143),
    RGBColor(31, 59, 115),
    RGBColor(170, 51, 119),
];
const DESIGN_COLOR: RGBColor = RGBColor(31, 59, 115);
const INITIAL_COLOR: RGBColor = RGBColor(160, 160, 160);

const FONT: &str = "sans-serif";
/// Font sizes as plotters takes them (its SVG writes size / 1.24 as the CSS size).
const CAPTION: f64 = 20.0;
const AXIS_DESC: f64 = 17.0;
const TICKS: f64 = 16.0;
const LEGEND: f64 = 17.0;

/// Width of every figure in CSS pixels; panels are laid out two across.
const FIG_W: u32 = 960;
const PANEL_H: u32 = 300;
/// Transmissibility grid: log-spaced from 0.1 to 30 Hz, as the Rerun recording draws it.
const TRANSMISSIBILITY_POINTS: usize = 200;
const F_MIN: f64 = 0.1;
const F_MAX: f64 = 30.0;

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// The page. See the module doc.
pub(crate) fn render(
    sc: &Scenario,
    stages: &[StageResult],
    report: &Report,
) -> anyhow::Result<String> {
    let swept = stages.iter().filter(|st| st.stage != Stage::Map).count();
    if swept != report.stages.len() {
        return Err(anyhow!(
            "the report has {} stages, the recording {swept}",
            report.stages.len()
        ));
    }
    let design = crate::vehicle::Suspension {
        stiffness_n_per_m: report.design.stiffness_n_per_mm * 1e3,
        tension_damping_ns_per_m: report.design.tension_damping_ns_per_mm * 1e3,
        compression_damping_ns_per_m: report.design.compression_damping_ns_per_mm * 1e3,
    };
    let mut o = String::new();
    let title = format!("Suspension matching report: {}", report.scenario);
    let _ = write!(
        o,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>{}</title>\n<style>{CSS}</style>\n</head>\n<body>\n",
        esc(&title)
    );
    let _ = writeln!(o, "<header>\n<h1>{}</h1>", esc(&title));
    if !report.description.is_empty() {
        let _ = writeln!(o, "<p class=\"desc\">{}</p>", esc(&report.description));
    }
    summary(&mut o, sc, report);
    if let Some(rd) = &report.road {
        let _ = writeln!(
            o,
            "<p class=\"road\">Road: <b>{}</b> ({}, {:.1} m, contact length {} m): {}</p>",
            esc(&rd.file),
            esc(rd.format.as_str()),
            rd.length_m,
            rd.contact_length_m,
            esc(&rd.describe)
        );
        for n in &rd.notes {
            let _ = writeln!(o, "<p class=\"road\">Note: {}</p>", esc(n));
        }
    }
    let _ = writeln!(o, "</header>");
    if let Some(c) = &report.corner {
        let _ = writeln!(
            o,
            "<section class=\"corner\">\n<h2>Corner at its limits</h2>\n<table class=\"kv\">"
        );
        for (label, value) in c.lines() {
            let _ = writeln!(
                o,
                "<tr><th>{}</th><td>{}</td></tr>",
                esc(label),
                esc(&value)
            );
        }
        let _ = writeln!(o, "</table>\n</section>");
    }

    if stages[0].stage != Stage::Design {
        let i = &report.initial;
        let _ = writeln!(
            o,
            "<section class=\"initial\">\n<h2>Initial selection (frequency domain)</h2>"
        );
        let _ = writeln!(
            o,
            "<p>k<sub>0</sub> = {:.1} N/mm, c<sub>0</sub> = {:.2} N·s/mm, from a full-load body frequency of {:.2} Hz and a damping ratio ζ = {:.4}.</p>",
            i.stiffness_n_per_mm, i.damping_ns_per_mm, i.full_load_frequency_hz, i.damping_ratio
        );
        freq_table(&mut o, &i.frequency);
        let _ = writeln!(o, "</section>");
    }

    for (n, (st, sr)) in stages
        .iter()
        .filter(|st| st.stage != Stage::Map)
        .zip(&report.stages)
        .enumerate()
    {
        stage_section(&mut o, sc, report, st, sr, n + 1)?;
    }
    if let (Some(st), Some(mr)) = (stages.iter().find(|st| st.stage == Stage::Map), &report.map) {
        map_section(&mut o, st, mr)?;
    }

    let d = &report.design;
    let _ = writeln!(
        o,
        "<section class=\"design\" data-stage=\"design-summary\">\n<h2>Chosen design</h2>"
    );
    let _ = writeln!(
        o,
        "<table class=\"kv\"><tr><th>stiffness</th><td>{:.1} N/mm</td></tr><tr><th>tension damping</th><td>{:.2} N·s/mm</td></tr><tr><th>compression damping</th><td>{:.2} N·s/mm</td></tr><tr><th>tension/compression ratio</th><td>{:.3}</td></tr></table>",
        d.stiffness_n_per_mm, d.tension_damping_ns_per_mm, d.compression_damping_ns_per_mm, d.ratio
    );
    freq_table(&mut o, &d.frequency);
    let initial = (stages[0].stage != Stage::Design)
        .then(|| Suspension::symmetric(sc.initial.stiffness_n_per_m, sc.initial.damping_ns_per_m));
    let svg = transmissibility_figure(sc, &design, initial.as_ref())?;
    figure(
        &mut o,
        "transmissibility",
        &svg,
        "Transmissibility of the linearised corner from road displacement, empty and full load (log axes); the damping used is the mean of tension and compression.",
    );
    let _ = writeln!(o, "</section>");
    let _ = writeln!(
        o,
        "<footer>suspviz {} · computed from the recording's Parquet tables</footer>\n</body>\n</html>",
        env!("CARGO_PKG_VERSION")
    );
    Ok(o)
}

const CSS: &str = r#"
:root { color-scheme: light; }
body { font-family: "Liberation Sans", Arial, Helvetica, "DejaVu Sans", sans-serif; color: #1a1a1a; background: #fff;
  max-width: 1000px; margin: 0 auto; padding: 16px 20px 40px; font-size: 14px; line-height: 1.4; }
h1 { font-size: 24px; margin: 8px 0 4px; }
h2 { font-size: 19px; margin: 28px 0 8px; padding-bottom: 4px; border-bottom: 2px solid #1f3b73; }
h3 { font-size: 15px; margin: 16px 0 6px; }
p.desc { margin: 0 0 10px; color: #444; }
table { border-collapse: collapse; margin: 6px 0 12px; font-size: 13px; font-variant-numeric: tabular-nums; }
th, td { border: 1px solid #ccc; padding: 3px 7px; }
th { background: #f0f3f8; text-align: left; font-weight: 600; }
td.n { text-align: right; }
table.kv th { width: 14em; }
tr.bad td { background: #fde8e8; }
.ok { color: #17662a; font-weight: 600; }
.no { color: #b00000; font-weight: 600; }
.key { background: #f0f3f8; border-left: 4px solid #1f3b73; padding: 8px 12px; margin: 10px 0; }
.warn { background: #fff4e0; border-left: 4px solid #d08000; padding: 6px 10px; margin: 8px 0; }
ul.facts { margin: 6px 0; padding-left: 20px; }
figure { margin: 12px 0; break-inside: avoid; page-break-inside: avoid; }
figure svg { display: block; max-width: 100%; height: auto; }
/* The figures' text in the page's font (CSS overrides SVG presentation attributes); plotters
   lays labels out for an Arial-like width. */
figure svg text { font-family: "Liberation Sans", Arial, Helvetica, "DejaVu Sans", sans-serif; }
figcaption { font-size: 12.5px; color: #444; margin-top: 4px; }
footer { margin-top: 30px; font-size: 12px; color: #666; }
@page { size: A4; margin: 12mm; }
@media print {
  body { max-width: none; padding: 0; font-size: 11px; }
  section.stage, section.design { break-before: page; page-break-before: always; }
  h2, h3 { break-after: avoid; page-break-after: avoid; }
  table, .key { break-inside: avoid; page-break-inside: avoid; }
  figure { break-inside: avoid; page-break-inside: avoid; }
  /* Index1-7 fit on the stage's first page, under its heading and facts. */
  figure[data-figure="indexes"] svg { width: auto; max-height: 200mm; margin: 0 auto; }
}
"#;

/// The scenario at a glance and the outcome.
fn summary(o: &mut String, sc: &Scenario, r: &Report) {
    let v = &sc.vehicle;
    let speeds: Vec<String> = r.speeds_kmh.iter().map(|s| format!("{s}")).collect();
    let seeds: Vec<String> = r.seeds.iter().map(|s| s.to_string()).collect();
    let _ = writeln!(o, "<table class=\"kv\">");
    let _ = writeln!(
        o,
        "<tr><th>speeds</th><td>{} km/h</td></tr>",
        speeds.join(", ")
    );
    let _ = writeln!(
        o,
        "<tr><th>seeds (road realisations)</th><td>{}</td></tr>",
        seeds.join(", ")
    );
    let _ = writeln!(
        o,
        "<tr><th>sprung mass per corner</th><td>{:.0} kg empty, {:.0} kg full</td></tr>",
        v.sprung_mass_empty_kg, v.sprung_mass_full_kg
    );
    let _ = writeln!(
        o,
        "<tr><th>unsprung mass, tire</th><td>{:.0} kg; {:.0} N/mm, {:.2} N·s/mm</td></tr>",
        v.unsprung_mass_kg,
        v.tire_stiffness_n_per_m / 1e3,
        v.tire_damping_ns_per_m / 1e3
    );
    if let Some(l) = r.tire_contact_length_m {
        let _ = writeln!(
            o,
            "<tr><th>tire contact length</th><td>{l} m: the tire follows the road enveloped over its patch (docs/model.md §3.5)</td></tr>"
        );
    }
    let cap = sc.tire_load_cap.map_or(String::new(), |c| {
        format!("; Index3 &lt; {c} (tire load cap)")
    });
    let _ = writeln!(
        o,
        "<tr><th>limits</th><td>Index4 &lt; 0 mm (no top-out, empty); Index5 &gt; −{} mm (bump stop, full){cap}</td></tr>",
        r.travel_limit_mm
    );
    let _ = writeln!(o, "</table>");
    let d = &r.design;
    let _ = writeln!(
        o,
        "<div class=\"key\"><b>Chosen design:</b> stiffness {:.1} N/mm, tension damping {:.2} N·s/mm, compression damping {:.2} N·s/mm (ratio {:.3}); body frequency {:.2} Hz empty, {:.2} Hz full.</div>",
        d.stiffness_n_per_mm,
        d.tension_damping_ns_per_mm,
        d.compression_damping_ns_per_mm,
        d.ratio,
        d.frequency.empty.body_frequency_hz,
        d.frequency.full.body_frequency_hz
    );
    let infeasible: Vec<&str> = r
        .stages
        .iter()
        .filter(|s| !s.any_feasible)
        .map(|s| s.stage)
        .collect();
    if !infeasible.is_empty() {
        let _ = writeln!(
            o,
            "<div class=\"warn\">No feasible point in stage(s) {}: the least-violating point was carried on.</div>",
            infeasible.join(", ")
        );
    }
}

fn limit_text(l: Option<Limit>) -> String {
    l.map_or("grid end".to_string(), |l| esc(l.describe()))
}

/// Axis title of a stage's swept value.
fn x_label(stage: Stage) -> &'static str {
    match stage {
        Stage::Stiffness | Stage::Design | Stage::Map => "stiffness k [N/mm]",
        Stage::Damping => "damping √(c_t·c_c) [N·s/mm]",
        Stage::Ratio => "ratio c_t / c_c [–]",
    }
}

fn stage_section(
    o: &mut String,
    sc: &Scenario,
    r: &Report,
    st: &StageResult,
    sr: &StageReport,
    n: usize,
) -> anyhow::Result<()> {
    let unit = sr.unit;
    let _ = writeln!(
        o,
        "<section class=\"stage\" id=\"stage-{0}\" data-stage=\"{0}\">",
        sr.stage
    );
    let head = match st.stage {
        Stage::Design => "One design".to_string(),
        _ => format!("Stage {n}: {}", sr.parameter),
    };
    let _ = writeln!(
        o,
        "<h2>{} [{}]</h2>",
        esc(&head),
        if unit == "-" { "–" } else { unit }
    );
    let p0 = &st.points[0].suspension;
    let fixed = match st.stage {
        Stage::Stiffness => format!(
            "damping fixed at {:.2} N·s/mm (symmetric)",
            p0.equivalent_damping_ns_per_m() / 1e3
        ),
        Stage::Damping => format!(
            "stiffness fixed at {:.1} N/mm, symmetric damping",
            p0.stiffness_n_per_m / 1e3
        ),
        Stage::Ratio => format!(
            "stiffness fixed at {:.1} N/mm, damping at {:.2} N·s/mm (geometric mean of tension and compression)",
            p0.stiffness_n_per_m / 1e3,
            (p0.tension_damping_ns_per_m * p0.compression_damping_ns_per_m).sqrt() / 1e3
        ),
        Stage::Design | Stage::Map => format!(
            "tension damping {:.2} N·s/mm, compression damping {:.2} N·s/mm",
            p0.tension_damping_ns_per_m / 1e3,
            p0.compression_damping_ns_per_m / 1e3
        ),
    };
    let grid: Vec<String> = sr.grid.iter().map(|g| num(*g, 4)).collect();
    let _ = writeln!(o, "<ul class=\"facts\">\n<li>{}</li>", esc(&fixed));
    let points = if sr.grid.len() == 1 {
        "point"
    } else {
        "points"
    };
    let u = esc(&unit_suffix(unit));
    let _ = writeln!(
        o,
        "<li>grid ({} {points}): {}{u}</li>",
        sr.grid.len(),
        grid.join(", ")
    );
    if sr.feasible_ranges.is_empty() {
        let _ = writeln!(
            o,
            "<li><span class=\"no\">feasible: none</span> — binding limit: {}; the least-violating point was carried on</li>",
            limit_text(sr.binding_limit)
        );
    }
    for (rg, lim) in sr.feasible_ranges.iter().zip(&sr.range_limits) {
        let _ = writeln!(
            o,
            "<li><span class=\"ok\">feasible: {} – {}{u}</span> (low edge: {}; high edge: {})</li>",
            num(rg[0], 4),
            num(rg[1], 4),
            limit_text(lim[0]),
            limit_text(lim[1])
        );
    }
    if let Some(rd) = &r.road {
        let _ = writeln!(
            o,
            "<li>on the road {}: {}</li>",
            esc(&rd.file),
            esc(&rd.describe)
        );
    }
    if r.seeds.len() > 1 {
        for (seed, rs) in &sr.feasible_ranges_per_seed {
            let t: Vec<String> = rs
                .iter()
                .map(|x| format!("{} – {}", num(x[0], 4), num(x[1], 4)))
                .collect();
            let _ = writeln!(
                o,
                "<li>seed {}: {}</li>",
                esc(seed),
                if t.is_empty() {
                    "none".into()
                } else {
                    t.join(", ")
                }
            );
        }
    }
    let _ = writeln!(
        o,
        "<li>start {}{u}, <b>chosen {}{u}</b> (point {})</li>\n</ul>",
        num(sr.start, 4),
        num(sr.chosen, 4),
        sr.chosen_point
    );
    for d in &sr.diverged {
        let _ = writeln!(o, "<div class=\"warn\">DIVERGED: {}</div>", esc(d));
    }

    let svg = index_figure(sc, st, sr)?;
    figure(
        o,
        "indexes",
        &svg,
        &format!(
            "Index1–7 against {}: one curve per speed{}; red dashed: the limits; green band: the feasible range for all speeds and seeds; black dashed: the chosen point.",
            esc(x_label(st.stage)),
            if r.seeds.len() > 1 {
                " and seed (marker)"
            } else {
                ""
            }
        ),
    );
    let svg = frequency_figure(st, sr)?;
    figure(
        o,
        "frequencies",
        &svg,
        &format!(
            "Partial (uncoupled body) and modal frequencies and damping ratios of the linearised corner, empty {} and full {}; damping taken as the mean of tension and compression.",
            if st.points.len() < 2 {
                "(circle)"
            } else {
                "(dashed)"
            },
            if st.points.len() < 2 {
                "(triangle)"
            } else {
                "(solid)"
            }
        ),
    );

    let _ = writeln!(
        o,
        "<h3>Chosen point: Index1–7 per speed and seed, ISO 2631-1 weighted RMS acceleration</h3>"
    );
    chosen_table(o, &sr.chosen_indexes);
    let _ = writeln!(o, "</section>");
    Ok(())
}

/// The map: its facts, the objective over the map with the feasible region, the limits'
/// contours, the stages' path and the best point, the Pareto front, the region per x.
fn map_section(o: &mut String, st: &StageResult, mr: &MapReport) -> anyhow::Result<()> {
    let unit = |u: &str| {
        if u == "-" {
            "–".to_string()
        } else {
            u.to_string()
        }
    };
    let _ = writeln!(
        o,
        "<section class=\"stage\" id=\"stage-map\" data-stage=\"map\">"
    );
    let _ = writeln!(
        o,
        "<h2>Map: {} [{}] × {} [{}]</h2>\n<ul class=\"facts\">",
        mr.x,
        unit(mr.x_unit),
        mr.y,
        unit(mr.y_unit)
    );
    let _ = writeln!(
        o,
        "<li>{} × {} points, {} fixed at {}{}</li>",
        mr.x_values.len(),
        mr.y_values.len(),
        mr.fixed,
        num(mr.fixed_value, 4),
        esc(&unit_suffix(mr.fixed_unit))
    );
    let _ = writeln!(
        o,
        "<li><span class=\"{}\">feasible: {:.1} % of the grid</span> (at least {:.0} % of the seeds meet every limit at each speed)</li>",
        if mr.best.is_some() { "ok" } else { "no" },
        100.0 * mr.feasible_fraction,
        100.0 * mr.feasible_share_required
    );
    let pt = |p: &super::view::MapPoint| {
        format!(
            "{} {}, {} {} (k {:.1} N/mm, c<sub>t</sub> {:.2} / c<sub>c</sub> {:.2} N·s/mm): objective {:.4}",
            mr.x,
            num(p.x, 4),
            mr.y,
            num(p.y, 4),
            p.stiffness_n_per_mm,
            p.tension_damping_ns_per_mm,
            p.compression_damping_ns_per_mm,
            p.objective
        )
    };
    match (&mr.best, &mr.least_violating) {
        (Some(b), _) => {
            let _ = writeln!(o, "<li><b>map's best feasible point</b>: {}</li>", pt(b));
        }
        (None, Some(l)) => {
            let _ = writeln!(
                o,
                "<li><span class=\"no\">no feasible point</span>: binding {}; least violating {}</li>",
                limit_text(mr.binding_limit),
                pt(l)
            );
        }
        _ => {}
    }
    if let Some(q) = &mr.sequential {
        let _ = writeln!(
            o,
            "<li>sequential (three-stage) choice: {} {}, {} {}, objective {:.4}{}</li>",
            mr.x,
            num(q.choice[0], 4),
            mr.y,
            num(q.choice[1], 4),
            q.objective,
            if q.feasible {
                ""
            } else {
                " — <span class=\"no\">not feasible</span>"
            }
        );
        if let Some(d) = q.best_vs_sequential_percent {
            let _ = writeln!(
                o,
                "<li><b>map's best against the sequential choice: objective {d:+.2} %</b></li>"
            );
        }
    }
    for b in &mr.boundary {
        let _ = writeln!(
            o,
            "<li>{} edge over {} {} – {}{}: {}</li>",
            b.edge,
            mr.x,
            num(b.x_from, 4),
            num(b.x_to, 4),
            esc(&unit_suffix(mr.x_unit)),
            limit_text(b.limit)
        );
    }
    let _ = writeln!(o, "</ul>");
    let svg = map_figure(st, mr)?;
    figure(
        o,
        "map",
        &svg,
        "Left: the objective over the map (lower is better); infeasible points pale, the feasible region outlined in black; dashed: where each limit's margin is zero; blue: the stages' path to their choice; magenta: the map's best point. Right: ride comfort (mean of normalised Index1 and Index2) against road holding (normalised Index3) of the feasible points, the Pareto front in orange.",
    );
    let _ = writeln!(
        o,
        "<details><summary>Feasible {} intervals per {}</summary>\n<table class=\"chosen\">\n<tr><th>{} [{}]</th><th>feasible {} [{}]</th><th>low / high edge</th></tr>",
        mr.y,
        mr.x,
        mr.x,
        unit(mr.x_unit),
        mr.y,
        unit(mr.y_unit)
    );
    for c in &mr.columns {
        let iv: Vec<String> = c
            .intervals
            .iter()
            .map(|i| format!("{} – {}", num(i[0], 4), num(i[1], 4)))
            .collect();
        let ed: Vec<String> = c
            .limits
            .iter()
            .map(|l| format!("{} / {}", limit_text(l[0]), limit_text(l[1])))
            .collect();
        let _ = writeln!(
            o,
            "<tr><td class=\"n\">{}</td><td>{}</td><td>{}</td></tr>",
            num(c.x, 4),
            if iv.is_empty() {
                "none".into()
            } else {
                iv.join(", ")
            },
            ed.join("; ")
        );
    }
    let _ = writeln!(o, "</table>\n</details>");
    let _ = writeln!(
        o,
        "<h3>Pareto front ({} of the feasible points)</h3>\n<table class=\"chosen\">\n<tr><th>{} [{}]</th><th>{} [{}]</th><th>ride comfort</th><th>road holding</th><th>objective</th></tr>",
        mr.pareto_front.len(),
        mr.x,
        unit(mr.x_unit),
        mr.y,
        unit(mr.y_unit)
    );
    for p in &mr.pareto_front {
        let _ = writeln!(
            o,
            "<tr><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{:.4}</td><td class=\"n\">{:.4}</td><td class=\"n\">{:.4}</td></tr>",
            num(p.x, 4),
            num(p.y, 4),
            p.ride_comfort,
            p.road_holding,
            p.objective
        );
    }
    let _ = writeln!(o, "</table>\n</section>");
    Ok(())
}

/// The map's two panels (see [`map_section`]).
fn map_figure(st: &StageResult, mr: &MapReport) -> anyhow::Result<String> {
    let m = st
        .map
        .as_ref()
        .ok_or_else(|| anyhow!("a map stage carries its map"))?;
    let g = &m.grid;
    let (nx, ny) = (g.nx(), g.ny());
    let (ex, ey) = (
        crate::method::outcome::cell_edges(&g.x_values),
        crate::method::outcome::cell_edges(&g.y_values),
    );
    let obj: Vec<f64> = st.points.iter().map(|p| p.objective).collect();
    let (lo, hi) = obj
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let (lo, hi) = if lo.is_finite() && hi > lo {
        (lo, hi)
    } else {
        (0.0, 1.0)
    };
    let xl = format!(
        "{} [{}]",
        mr.x,
        if mr.x_unit == "-" { "–" } else { mr.x_unit }
    );
    let yl = format!(
        "{} [{}]",
        mr.y,
        if mr.y_unit == "-" { "–" } else { mr.y_unit }
    );
    svg_doc(
        FIG_W,
        460,
        "The objective over the map and the Pareto front",
        |root| {
            let (left, right) = root.split_horizontally(560);
            let (heat, bar) = left.split_horizontally(500);
            let mut chart = ChartBuilder::on(&heat)
                .caption("Objective over the map", (FONT, CAPTION))
                .margin(8)
                .x_label_area_size(46)
                .y_label_area_size(60)
                .build_cartesian_2d(ex[0]..ex[nx], ey[0]..ey[ny])
                .map_err(plot_err)?;
            mesh(
                &mut chart,
                &xl,
                &yl,
                (ex[0], ex[nx]),
                (ey[0], ey[ny]),
                false,
            )?;
            chart
                .draw_series(
                    (0..nx)
                        .flat_map(|i| (0..ny).map(move |j| (i, j)))
                        .map(|(i, j)| {
                            let p = g.point(i, j);
                            let c = super::scale_color((obj[p] - lo) / (hi - lo));
                            // Infeasible: pale (mixed towards white).
                            let pale = |v: u8| {
                                if st.points[p].feasible {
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
                    m.outline
                        .iter()
                        .map(|s| PathElement::new(seg(s), shape(BLACK, 2))),
                )
                .map_err(plot_err)?;
            for (k, (l, segs)) in m.contours.iter().enumerate() {
                let color = SPEED_COLORS[(k + 3) % SPEED_COLORS.len()];
                chart
                    .draw_series(segs.iter().map(|s| {
                        DashedPathElement::new(
                            seg(s),
                            4,
                            3,
                            shape(if k == 0 { LIMIT_COLOR } else { color }, 2),
                        )
                    }))
                    .map_err(plot_err)?
                    .label(l.short_name())
                    .legend(move |(x, y)| {
                        PathElement::new(
                            [(x, y), (x + 20, y)],
                            shape(if k == 0 { LIMIT_COLOR } else { color }, 2),
                        )
                    });
            }
            if let Some(q) = &m.sequential {
                chart
                    .draw_series(LineSeries::new(q.path.clone(), shape(DESIGN_COLOR, 3)))
                    .map_err(plot_err)?;
                chart
                    .draw_series(
                        q.path
                            .iter()
                            .map(|&p| Circle::new(p, 4, DESIGN_COLOR.filled())),
                    )
                    .map_err(plot_err)?
                    .label("stages' path")
                    .legend(|(x, y)| Circle::new((x + 10, y), 4, DESIGN_COLOR.filled()));
            }
            if mr.best.is_some() {
                let b = st.chosen_point();
                let at = (g.x.value(&b.suspension), g.y.value(&b.suspension));
                chart
                    .draw_series(std::iter::once(Circle::new(
                        at,
                        7,
                        RGBColor(220, 0, 160).filled(),
                    )))
                    .map_err(plot_err)?
                    .label("map's best")
                    .legend(|(x, y)| Circle::new((x + 10, y), 6, RGBColor(220, 0, 160).filled()));
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font((FONT, LEGEND * 0.8))
                .position(SeriesLabelPosition::UpperLeft)
                .draw()
                .map_err(plot_err)?;
            // The colour bar.
            let mut cb = ChartBuilder::on(&bar)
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
                let c = super::scale_color((k as f64 + 0.5) / 64.0);
                Rectangle::new([(0.0, a), (1.0, b)], RGBColor(c[0], c[1], c[2]).filled())
            }))
            .map_err(plot_err)?;
            // The Pareto front.
            let feasible: Vec<&crate::method::outcome::Point> =
                st.points.iter().filter(|p| p.feasible).collect();
            let (cx0, cx1) = span(feasible.iter().map(|p| p.comfort()));
            let (cy0, cy1) = span(feasible.iter().map(|p| p.road_holding()));
            let mut pc = ChartBuilder::on(&right)
                .caption("Ride comfort vs road holding", (FONT, CAPTION))
                .margin(8)
                .x_label_area_size(46)
                .y_label_area_size(60)
                .build_cartesian_2d(cx0..cx1, cy0..cy1)
                .map_err(plot_err)?;
            mesh(
                &mut pc,
                "ride comfort (norm. Index1, 2)",
                "road holding (norm. Index3)",
                (cx0, cx1),
                (cy0, cy1),
                true,
            )?;
            pc.draw_series(feasible.iter().map(|p| {
                Circle::new(
                    (p.comfort(), p.road_holding()),
                    2,
                    RGBColor(150, 150, 150).filled(),
                )
            }))
            .map_err(plot_err)?;
            let front: Vec<(f64, f64)> = m
                .pareto
                .iter()
                .map(|&i| (st.points[i].comfort(), st.points[i].road_holding()))
                .collect();
            pc.draw_series(LineSeries::new(
                front.clone(),
                shape(RGBColor(255, 127, 14), 2),
            ))
            .map_err(plot_err)?;
            pc.draw_series(
                front
                    .iter()
                    .map(|&q| Circle::new(q, 4, RGBColor(255, 127, 14).filled())),
            )
            .map_err(plot_err)?;
            Ok(())
        },
    )
}

fn chosen_table(o: &mut String, cells: &[ChosenCell]) {
    let indexes: Vec<String> = INDEX_INFO
        .iter()
        .map(|i| format!("{} {}", i.name(), i.symbol))
        .collect();
    let head = [
        "speed km/h",
        "seed",
        &indexes[0],
        &indexes[1],
        &indexes[2],
        &indexes[3],
        &indexes[4],
        &indexes[5],
        &indexes[6],
        "feasible",
        "a<sub>w</sub> empty m/s²",
        "comfort empty",
        "a<sub>w</sub> full m/s²",
        "comfort full",
    ];
    let _ = writeln!(
        o,
        "<table class=\"chosen\">\n<tr>{}</tr>",
        head.iter()
            .map(|h| format!("<th>{h}</th>"))
            .collect::<String>()
    );
    for c in cells {
        let f = |v: Option<f64>, p: usize| v.map_or("—".to_string(), |x| format!("{x:.p$}"));
        let cols = [format!("{}", c.speed_kmh), c.seed.to_string()]
            .into_iter()
            .chain(c.index_texts("—"));
        let _ = write!(o, "<tr{}>", if c.feasible { "" } else { " class=\"bad\"" });
        for v in cols {
            let _ = write!(o, "<td class=\"n\">{v}</td>");
        }
        let _ = write!(
            o,
            "{}",
            if c.feasible {
                "<td class=\"ok\">yes</td>"
            } else {
                "<td class=\"no\">NO</td>"
            }
        );
        let _ = writeln!(
            o,
            "<td class=\"n\">{}</td><td>{}</td><td class=\"n\">{}</td><td>{}</td></tr>",
            f(c.weighted_rms_empty_m_s2, 3),
            esc(c.comfort_empty.unwrap_or("diverged")),
            f(c.weighted_rms_full_m_s2, 3),
            esc(c.comfort_full.unwrap_or("diverged"))
        );
    }
    let _ = writeln!(o, "</table>");
}

fn freq_table(o: &mut String, f: &LoadFreq) {
    let _ = writeln!(
        o,
        "<table class=\"freq\">\n<tr><th>load</th><th>partial Hz</th><th>partial ζ</th><th>body Hz</th><th>body ζ</th><th>wheel-hop Hz</th><th>wheel-hop ζ</th></tr>"
    );
    for (name, x) in [("empty", &f.empty), ("full", &f.full)] {
        let od = |b: bool| if b { " (overdamped)" } else { "" };
        let _ = writeln!(
            o,
            "<tr><td>{name}</td><td class=\"n\">{:.3}</td><td class=\"n\">{:.3}</td><td class=\"n\">{:.3}</td><td class=\"n\">{:.3}{}</td><td class=\"n\">{:.3}</td><td class=\"n\">{:.3}{}</td></tr>",
            x.partial_frequency_hz,
            x.partial_damping_ratio,
            x.body_frequency_hz,
            x.body_damping_ratio,
            od(x.body_overdamped),
            x.wheel_hop_frequency_hz,
            x.wheel_hop_damping_ratio,
            od(x.wheel_hop_overdamped)
        );
    }
    let _ = writeln!(o, "</table>");
}

fn figure(o: &mut String, kind: &str, svg: &str, caption: &str) {
    let _ = writeln!(
        o,
        "<figure class=\"fig\" data-figure=\"{kind}\">\n{svg}\n<figcaption>{caption}</figcaption>\n</figure>"
    );
}

/// Text for HTML element content and attribute values.
fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&#39;"),
            c => o.push(c),
        }
    }
    o
}

/// A number with at most `p` decimals, trailing zeros dropped.
fn num(v: f64, p: usize) -> String {
    let s = format!("{v:.p$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Tick label: decimals from the axis span, so neighbouring ticks differ.
fn tick(v: f64, span: f64) -> String {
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

// ---------------------------------------------------------------------------------------
// Figures

/// A curve in a panel; NaN values break it.
struct Curve {
    points: Vec<(f64, f64)>,
    color: RGBColor,
    dashed: bool,
    /// Marker shape at every point (0 circle, 1 triangle, 2 square, 3 cross).
    marker: Option<usize>,
    /// Marker radius, px.
    size: i32,
}

/// A legend entry's symbol.
enum Swatch {
    Line { color: RGBColor, dashed: bool },
    Marker(usize),
    Band,
}

/// A shaded area: (x, low, high) per point, and its colour.
type Area2 = (Vec<(f64, f64, f64)>, RGBColor);

struct Panel<'a> {
    title: String,
    x_label: &'a str,
    y_label: String,
    x: (f64, f64),
    curves: Vec<Curve>,
    /// Horizontal limit lines.
    limits: Vec<f64>,
    /// Feasible ranges of the swept value.
    bands: Vec<(f64, f64)>,
    /// Shaded areas between two curves: (x, low, high) and a colour.
    areas: Vec<Area2>,
    start: Option<f64>,
    chosen: Option<f64>,
}

fn svg_doc(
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

fn plot_err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> anyhow::Error {
    anyhow!("drawing a figure: {e}")
}

/// Lower and upper bound of the finite values, padded by 6 %.
fn span(values: impl Iterator<Item = f64>) -> (f64, f64) {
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
fn segments(points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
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

fn shape(color: RGBColor, width: u32) -> ShapeStyle {
    ShapeStyle {
        color: color.to_rgba(),
        filled: false,
        stroke_width: width,
    }
}

fn linear_panel(area: &Area, p: &Panel) -> anyhow::Result<()> {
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
fn mesh<'a>(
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

fn draw_curves<'a, X, Y>(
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
fn legend(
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
    e.push((
        Swatch::Band,
        if sr.feasible_ranges.is_empty() {
            "feasible range (none)".into()
        } else {
            "feasible range".into()
        },
    ));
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

/// " N/mm" after a value; nothing for a ratio.
fn unit_suffix(unit: &str) -> String {
    if unit == "-" {
        String::new()
    } else {
        format!(" {unit}")
    }
}

fn x_span(st: &StageResult) -> (f64, f64) {
    let (lo, hi) = st
        .points
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.value), b.max(p.value))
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
fn index_figure(sc: &Scenario, st: &StageResult, sr: &StageReport) -> anyhow::Result<String> {
    let many_seeds = sc.seeds.len() > 1;
    let band = sc.seeds.len() > super::view::SEED_CURVES;
    let value = |c: &Cell, i: usize| -> f64 {
        if c.diverged {
            f64::NAN
        } else {
            engineering_units(&c.indexes)[i]
        }
    };
    let bands: Vec<(f64, f64)> = st.ranges.iter().map(|r| (r.low, r.high)).collect();
    let rows = 4;
    let h = rows * PANEL_H;
    svg_doc(
        FIG_W,
        h,
        &format!("Index1 to Index7 against {}", x_label(st.stage)),
        |root| {
            let cells = root.split_evenly((rows as usize, 2));
            for (i, info) in INDEX_INFO.iter().enumerate() {
                let mut curves = vec![];
                let mut areas = vec![];
                for (si, &speed) in sc.speeds_kmh.iter().enumerate().filter(|_| band) {
                    // Many seeds: per speed the band between the seeds' min and max, and their median.
                    let color = SPEED_COLORS[si % SPEED_COLORS.len()];
                    let mut edge = vec![];
                    let mut median = vec![];
                    for p in &st.points {
                        let s = crate::method::outcome::Spread::of(
                            p.cells
                                .iter()
                                .filter(|c| c.speed_kmh == speed)
                                .map(|c| value(c, i)),
                        );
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
                for (si, &speed) in sc.speeds_kmh.iter().enumerate().filter(|_| !band) {
                    for (ki, &seed) in sc.seeds.iter().enumerate() {
                        let points: Vec<(f64, f64)> = st
                            .points
                            .iter()
                            .map(|p| {
                                let v = p
                                    .cells
                                    .iter()
                                    .find(|c| c.speed_kmh == speed && c.seed == seed)
                                    .map_or(f64::NAN, |c| value(c, i));
                                (p.value, v)
                            })
                            .collect();
                        let marker = if many_seeds { Some(ki) } else { Some(0) };
                        let size = if st.points.len() < 2 { 5 } else { 3 };
                        curves.push(Curve {
                            points,
                            color: SPEED_COLORS[si % SPEED_COLORS.len()],
                            dashed: false,
                            marker,
                            size,
                        });
                    }
                }
                let limits: Vec<f64> = Limit::on_index(sc, i)
                    .and_then(|l| l.bound(sc))
                    .map(|b| b.1)
                    .into_iter()
                    .collect();
                let panel = Panel {
                    title: format!("{}: {}", info.name(), info.title),
                    x_label: x_label(st.stage),
                    y_label: format!("{} [{}]", info.name(), info.symbol),
                    x: x_span(st),
                    curves,
                    limits,
                    bands: bands.clone(),
                    areas,
                    start: (st.points.len() > 1).then_some(sr.start),
                    chosen: Some(sr.chosen),
                };
                linear_panel(&cells[i], &panel)?;
            }
            let mut entries: Vec<(Swatch, String)> = sc
                .speeds_kmh
                .iter()
                .enumerate()
                .map(|(i, s)| {
                    (
                        Swatch::Line {
                            color: SPEED_COLORS[i % SPEED_COLORS.len()],
                            dashed: false,
                        },
                        format!("{s} km/h"),
                    )
                })
                .collect();
            if band {
                entries.push((
                    Swatch::Band,
                    format!("shade: min–max of {} seeds; line: median", sc.seeds.len()),
                ));
            } else if many_seeds {
                entries.extend(
                    sc.seeds
                        .iter()
                        .enumerate()
                        .map(|(i, s)| (Swatch::Marker(i), format!("seed {s}"))),
                );
            }
            entries.extend(sweep_entries(sr, true));
            let cols = if entries.len() > 8 { 2 } else { 1 };
            legend(&cells[7], Some("Legend"), &entries, cols, 40, 40)
        },
    )
}

/// Partial and modal frequencies and damping ratios of every point, empty and full.
fn frequency_figure(st: &StageResult, sr: &StageReport) -> anyhow::Result<String> {
    // A single design shows as points: a circle empty, a triangle full.
    let single = st.points.len() < 2;
    let bands: Vec<(f64, f64)> = st.ranges.iter().map(|r| (r.low, r.high)).collect();
    let summaries: Vec<(f64, [crate::vehicle::FrequencySummary; 2])> = st
        .points
        .iter()
        .map(|p| (p.value, p.frequency().loads))
        .collect();
    type Get = fn(&crate::vehicle::FrequencySummary) -> f64;
    /// Title, y axis, and the (mode colour, value) of each curve.
    type Spec<'a> = (&'a str, &'a str, &'a [(usize, Get)]);
    let panels: [Spec; 4] = [
        (
            "Body: partial and modal frequency",
            "frequency [Hz]",
            &[
                (0, |s| s.partial_frequency_hz),
                (1, |s| s.modes.body.frequency_hz),
            ],
        ),
        (
            "Wheel hop: modal frequency",
            "frequency [Hz]",
            &[(2, |s| s.modes.wheel_hop.frequency_hz)],
        ),
        (
            "Body: partial and modal damping ratio",
            "damping ratio ζ [–]",
            &[
                (0, |s| s.partial_damping_ratio),
                (1, |s| s.modes.body.damping_ratio),
            ],
        ),
        (
            "Wheel hop: modal damping ratio",
            "damping ratio ζ [–]",
            &[(2, |s| s.modes.wheel_hop.damping_ratio)],
        ),
    ];
    let legend_h = 96;
    let h = 2 * PANEL_H + legend_h;
    svg_doc(
        FIG_W,
        h,
        &format!(
            "Frequencies and damping ratios against {}",
            x_label(st.stage)
        ),
        |root| {
            let (top, bottom) = root.split_vertically(2 * PANEL_H);
            let cells = top.split_evenly((2, 2));
            for (i, (title, y_label, series)) in panels.iter().enumerate() {
                let mut curves = vec![];
                for &(mode, get) in series.iter() {
                    for (li, _) in Load::BOTH.iter().enumerate() {
                        curves.push(Curve {
                            points: summaries.iter().map(|(x, s)| (*x, get(&s[li]))).collect(),
                            color: MODE_COLORS[mode],
                            dashed: li == 0,
                            marker: single.then_some(li),
                            size: 5,
                        });
                    }
                }
                let panel = Panel {
                    title: title.to_string(),
                    x_label: x_label(st.stage),
                    y_label: y_label.to_string(),
                    x: x_span(st),
                    curves,
                    limits: vec![],
                    bands: bands.clone(),
                    areas: vec![],
                    start: (!single).then_some(sr.start),
                    chosen: Some(sr.chosen),
                };
                linear_panel(&cells[i], &panel)?;
            }
            let mut entries = vec![
                (
                    Swatch::Line {
                        color: MODE_COLORS[0],
                        dashed: false,
                    },
                    "partial (body on its spring)".to_string(),
                ),
                (
                    Swatch::Line {
                        color: MODE_COLORS[1],
                        dashed: false,
                    },
                    "body mode".to_string(),
                ),
                (
                    Swatch::Line {
                        color: MODE_COLORS[2],
                        dashed: false,
                    },
                    "wheel-hop mode".to_string(),
                ),
                (
                    Swatch::Band,
                    if sr.feasible_ranges.is_empty() {
                        "feasible range (none)".into()
                    } else {
                        "feasible range".into()
                    },
                ),
                if single {
                    (Swatch::Marker(0), "empty load".to_string())
                } else {
                    (
                        Swatch::Line {
                            color: BLACK,
                            dashed: true,
                        },
                        "empty load: dashed".to_string(),
                    )
                },
                if single {
                    (Swatch::Marker(1), "full load".to_string())
                } else {
                    (
                        Swatch::Line {
                            color: BLACK,
                            dashed: false,
                        },
                        "full load: solid".to_string(),
                    )
                },
            ];
            entries.extend(
                sweep_entries(sr, false)
                    .into_iter()
                    .filter(|(s, _)| !matches!(s, Swatch::Band)),
            );
            legend(&bottom, None, &entries, 4, 80, 22)
        },
    )
}

/// Body acceleration, suspension deflection and tire load over road displacement, log axes.
fn transmissibility_figure(
    sc: &Scenario,
    design: &Suspension,
    initial: Option<&Suspension>,
) -> anyhow::Result<String> {
    let fs: Vec<f64> = (0..TRANSMISSIBILITY_POINTS)
        .map(|i| F_MIN * (F_MAX / F_MIN).powf(i as f64 / (TRANSMISSIBILITY_POINTS - 1) as f64))
        .collect();
    type Get = fn(&crate::vehicle::Transmissibility) -> f64;
    let quantities: [(&str, &str, Get); 3] = [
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
    let mut designs = vec![(design, DESIGN_COLOR, "chosen")];
    if let Some(i) = initial {
        designs.push((i, INITIAL_COLOR, "initial"));
    }
    let rows = 2;
    svg_doc(
        FIG_W,
        rows * PANEL_H,
        "Transmissibility of the chosen design against frequency",
        |root| {
            let cells = root.split_evenly((rows as usize, 2));
            for (qi, (title, y_label, get)) in quantities.iter().enumerate() {
                let mut curves = vec![];
                // The initial design underneath, the chosen one on top.
                for (d, color, _) in designs.iter().rev() {
                    for (li, load) in Load::BOTH.iter().enumerate() {
                        let c = LinearCorner::new(&sc.vehicle, d, *load);
                        curves.push(Curve {
                            points: fs
                                .iter()
                                .map(|&f| (f, get(&c.transmissibility(f))))
                                .collect(),
                            color: *color,
                            dashed: li == 0,
                            marker: None,
                            size: 0,
                        });
                    }
                }
                let ys = curves
                    .iter()
                    .flat_map(|c| c.points.iter().map(|p| p.1))
                    .filter(|v| v.is_finite() && *v > 0.0);
                let (lo, hi) = ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(v), b.max(v))
                });
                let (lo, hi) = if lo.is_finite() && hi > lo {
                    (lo / 1.5, hi * 1.5)
                } else {
                    (1e-3, 1.0)
                };
                let mut chart = ChartBuilder::on(&cells[qi])
                    .caption(*title, (FONT, CAPTION))
                    .margin_top(6)
                    .margin_left(8)
                    .margin_right(18)
                    .margin_bottom(4)
                    .x_label_area_size(46)
                    .y_label_area_size(66)
                    .build_cartesian_2d(
                        log_axis(F_MIN, F_MAX, true),
                        log_axis(lo, hi, hi / lo < 1e3),
                    )
                    .map_err(plot_err)?;
                let label = |v: &f64| log_tick(*v);
                chart
                    .configure_mesh()
                    .x_desc("frequency [Hz]")
                    .y_desc(*y_label)
                    .light_line_style(RGBColor(244, 244, 244))
                    .bold_line_style(GRID_COLOR)
                    .label_style((FONT, TICKS))
                    .axis_desc_style((FONT, AXIS_DESC))
                    .x_label_formatter(&label)
                    .y_label_formatter(&label)
                    .draw()
                    .map_err(plot_err)?;
                draw_curves(&mut chart, &curves)?;
            }
            let mut entries = vec![];
            for (_, color, name) in &designs {
                for (li, load) in Load::BOTH.iter().enumerate() {
                    entries.push((
                        Swatch::Line {
                            color: *color,
                            dashed: li == 0,
                        },
                        format!("{name}, {}", load.as_str()),
                    ));
                }
            }
            legend(&cells[3], Some("Legend"), &entries, 1, 40, 40)
        },
    )
}

/// A log axis from `lo` to `hi` with labelled ticks at 1, 2, 5 × 10ⁿ (`dense`) or 10ⁿ, and
/// light grid lines at every integer multiple of 10ⁿ.
fn log_axis(lo: f64, hi: f64, dense: bool) -> WithKeyPoints<LogCoord<f64>> {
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
fn log_tick(v: f64) -> String {
    if (1e-3..1e5).contains(&v) {
        let s = format!("{v:.3}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{v:.0e}")
    }
}
