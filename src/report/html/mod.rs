//! `suspviz report --format html`: one self-contained page for a design review. The figures
//! of the method (Index1–7, frequencies and damping ratios against each stage's swept value,
//! the chosen design's transmissibility, the map) are inline SVG drawn with plotters
//! ([`figures`], on the helpers of [`svg`]); the tables ([`tables`]) are those of the text
//! report. No scripts, no external fonts, styles or images: the page reads the same offline
//! and prints to PDF with one stage per page.
//!
//! Reads only the report's view.

mod figures;
mod svg;
mod tables;
pub(crate) mod vehicle;
mod vehicle_stages;

use std::fmt::Write;

use super::view::{MapPoint, MapReport, Report, StageReport};
use crate::method::outcome::Limit;
use crate::method::plan::Stage;

/// The page. See the module doc.
pub(crate) fn render(report: &Report) -> anyhow::Result<String> {
    let mut o = String::new();
    let title = format!("Suspension matching report: {}", report.scenario);
    let _ = write!(
        o,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>{}</title>\n<style>{CSS}</style>\n</head>\n<body>\n",
        esc(&title)
    );
    header(&mut o, report, &title);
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
    if let Some(d) = &report.damage {
        let _ = writeln!(
            o,
            "<section class=\"damage\">\n<h2>Load cycles</h2>\n<p>{}. {}.</p>\n</section>",
            esc(&d.line()),
            esc(crate::report::view::NOT_A_LIFE)
        );
    }
    if report.from_initial {
        let i = &report.initial;
        let _ = writeln!(
            o,
            "<section class=\"initial\">\n<h2>Initial selection (frequency domain)</h2>"
        );
        let _ = writeln!(
            o,
            "<p>k<sub>0</sub> = {:.1} N/mm, c<sub>0</sub> = {:.2} N·s/mm{}.</p>",
            i.stiffness_n_per_mm,
            i.damping_ns_per_mm,
            i.targets_phrase(", from ", " and ", "")
        );
        if let Some(m) = &i.measured {
            let _ = writeln!(o, "<p>{}.</p>", esc(&m.line()));
        }
        tables::freq_table(&mut o, &i.frequency);
        let _ = writeln!(o, "</section>");
    }
    for (n, sr) in report.stages.iter().enumerate() {
        stage_section(&mut o, report, sr, n + 1)?;
    }
    if let Some(mr) = &report.map {
        map_section(&mut o, mr)?;
    }
    design_section(&mut o, report)?;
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
pre.toml { background: #f6f8fa; border: 1px solid #ccc; padding: 6px 10px; margin: 4px 0 12px; font-size: 12.5px; overflow-x: auto; }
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

/// The title, the description, the scenario at a glance, the outcome and the road.
fn header(o: &mut String, r: &Report, title: &str) {
    let _ = writeln!(o, "<header>\n<h1>{}</h1>", esc(title));
    if !r.description.is_empty() {
        let _ = writeln!(o, "<p class=\"desc\">{}</p>", esc(&r.description));
    }
    summary(o, r);
    if let Some(rd) = &r.road {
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
}

/// The scenario at a glance and the outcome.
fn summary(o: &mut String, r: &Report) {
    let v = &r.vehicle;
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
        v.sprung_mass_kg.empty, v.sprung_mass_kg.full
    );
    let _ = writeln!(
        o,
        "<tr><th>unsprung mass, tire</th><td>{:.0} kg; {:.0} N/mm, {:.2} N·s/mm</td></tr>",
        v.unsprung_mass_kg, v.tire_stiffness_n_per_mm, v.tire_damping_ns_per_mm
    );
    if let Some(l) = r.tire_contact_length_m {
        let _ = writeln!(
            o,
            "<tr><th>tire contact length</th><td>{l} m: the tire follows the road enveloped over its patch (docs/model.md §3.5)</td></tr>"
        );
    }
    let cap = r.tire_load_cap.map_or(String::new(), |c| {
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
        .map(|s| s.stage.as_str())
        .collect();
    if !infeasible.is_empty() {
        let _ = writeln!(
            o,
            "<div class=\"warn\">No feasible point in stage(s) {}: the least-violating point was carried on.</div>",
            infeasible.join(", ")
        );
    }
}

/// One stage: its facts, its two figures and the chosen point's table.
fn stage_section(o: &mut String, r: &Report, sr: &StageReport, n: usize) -> anyhow::Result<()> {
    let _ = writeln!(
        o,
        "<section class=\"stage\" id=\"stage-{0}\" data-stage=\"{0}\">",
        sr.stage.as_str()
    );
    let head = match sr.stage {
        Stage::Design => "One design".to_string(),
        _ => format!("Stage {n}: {}", sr.parameter),
    };
    let _ = writeln!(o, "<h2>{} [{}]</h2>", esc(&head), unit_label(sr.unit));
    stage_facts(o, r, sr);
    let svg = figures::index_figure(r, sr)?;
    figure(
        o,
        "indexes",
        &svg,
        &format!(
            "Index1–7 against {}: one curve per speed{}; red dashed: the limits; green band: the feasible range for all speeds and seeds; black dashed: the chosen point.",
            esc(x_label(sr.stage)),
            if r.seeds.len() > 1 {
                " and seed (marker)"
            } else {
                ""
            }
        ),
    );
    let svg = figures::frequency_figure(sr)?;
    let (empty, full) = if sr.points.len() < 2 {
        ("(circle)", "(triangle)")
    } else {
        ("(dashed)", "(solid)")
    };
    figure(
        o,
        "frequencies",
        &svg,
        &format!(
            "Partial (uncoupled body) and modal frequencies and damping ratios of the linearised corner, empty {empty} and full {full}; {}.",
            linear_damping(r)
        ),
    );
    let _ = writeln!(
        o,
        "<h3>Chosen point: Index1–7 per speed and seed, ISO 2631-1 weighted RMS acceleration</h3>"
    );
    tables::chosen_table(o, &sr.chosen_indexes);
    if r.damage.is_some() && sr.stage != Stage::Design {
        let svg = figures::damage_figure(r, sr)?;
        figure(
            o,
            "damage",
            &svg,
            "Each rainflow-counted force's pseudo-damage per km over the initial selection's at the same speed and seed (with speed shares: the share-weighted damage over the speeds), against the swept value; red dashed: limits.relative_damage.",
        );
    }
    if r.damage.is_some() {
        let _ = writeln!(
            o,
            "<h3>Chosen point: pseudo-damage per km of the rainflow-counted forces, and over the initial selection's</h3>"
        );
        tables::damage_table(o, &sr.chosen_indexes);
    }
    let _ = writeln!(o, "</section>");
    Ok(())
}

/// A stage's facts: what it holds, its grid, the feasible ranges (per seed too), the choice.
fn stage_facts(o: &mut String, r: &Report, sr: &StageReport) {
    let grid: Vec<String> = sr.grid.iter().map(|g| num(*g, 4)).collect();
    let _ = writeln!(o, "<ul class=\"facts\">\n<li>{}</li>", esc(&sr.held));
    let points = if sr.grid.len() == 1 {
        "point"
    } else {
        "points"
    };
    let u = esc(&unit_suffix(sr.unit));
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
            let t = if t.is_empty() {
                "none".into()
            } else {
                t.join(", ")
            };
            let _ = writeln!(o, "<li>seed {seed}: {t}</li>");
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
}

/// The map: its facts, the objective over the map with the feasible region, the limits'
/// contours, the stages' path and the best point, the Pareto front, the region per x.
fn map_section(o: &mut String, mr: &MapReport) -> anyhow::Result<()> {
    let _ = writeln!(
        o,
        "<section class=\"stage\" id=\"stage-map\" data-stage=\"map\">"
    );
    let _ = writeln!(
        o,
        "<h2>Map: {} [{}] × {} [{}]</h2>\n<ul class=\"facts\">",
        mr.x,
        unit_label(mr.x_unit),
        mr.y,
        unit_label(mr.y_unit)
    );
    map_facts(o, mr);
    let _ = writeln!(o, "</ul>");
    let svg = figures::map_figure(mr)?;
    figure(
        o,
        "map",
        &svg,
        &format!(
            "Left: the objective over the map (lower is better); infeasible points pale, the feasible region outlined in black; dashed: where each limit's margin is zero; blue: the stages' path to their choice; magenta: the map's best point. Right: ride comfort (mean of normalised Index1 and Index2) against road holding (normalised Index3) of the feasible points, the Pareto front in orange.{}",
            if mr.has_damage() {
                " Below: the worst pseudo-damage ratio to the initial selection's over the map, and ride comfort against it; the Pareto front is of all three (comfort, road holding, damage), its points in orange."
            } else {
                ""
            }
        ),
    );
    tables::intervals_table(o, mr);
    tables::pareto_table(o, mr);
    let _ = writeln!(o, "</section>");
    Ok(())
}

/// The map's facts: its grid, the feasible share, the best point against the stages' choice,
/// the boundary.
fn map_facts(o: &mut String, mr: &MapReport) {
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
    let pt = |p: &MapPoint| {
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
}

/// What damping the frequency domain's linear corner takes: the mean of the tension and
/// compression coefficients, or a measured damper's slope at zero velocity (docs/model.md
/// §8.10).
fn linear_damping(r: &Report) -> &'static str {
    if r.corner.as_ref().is_some_and(|c| c.damper_curve.is_some()) {
        "the damping is the measured damper's at zero velocity, the mean of its rebound and compression slopes there"
    } else {
        "damping taken as the mean of tension and compression"
    }
}

/// The sentence and the `[design]` tables that run a report's design alone, as the text
/// report gives them ([`crate::report::view::corner::design_toml`]'s lines).
pub(super) fn run_alone(o: &mut String, toml: &[String]) {
    let sentence = crate::report::view::corner::RUN_ALONE;
    let mut first = sentence.chars();
    let capital: String = first
        .next()
        .into_iter()
        .flat_map(char::to_uppercase)
        .collect();
    let _ = writeln!(
        o,
        "<p class=\"run-alone\">{}{}</p>\n<pre class=\"toml\" data-design-toml><code>{}</code></pre>",
        esc(&capital),
        esc(first.as_str()),
        esc(&toml.join("\n"))
    );
}

/// The chosen design: its parameters, frequencies and transmissibility.
fn design_section(o: &mut String, r: &Report) -> anyhow::Result<()> {
    let _ = writeln!(
        o,
        "<section class=\"design\" data-stage=\"design-summary\">\n<h2>Chosen design</h2>"
    );
    tables::design_table(o, &r.design);
    if let Some(a) = &r.design.as_ordered {
        let _ = writeln!(
            o,
            "<p class=\"as-ordered\">As ordered: {}.</p>",
            esc(&a.line())
        );
    }
    let d = &r.design;
    run_alone(
        o,
        &crate::report::view::corner::design_toml(
            "design",
            d.stiffness_n_per_mm,
            d.tension_damping_ns_per_mm,
            d.compression_damping_ns_per_mm,
            d.as_ordered.as_ref(),
        ),
    );
    if let Some(svg) = figures::parts_figure(r) {
        figure(
            o,
            "parts",
            &svg?,
            "The measured parts as given (their points, dashed) and as the chosen design scales them: the damper's rebound and compression sides each by its own scale, the spring's force by one; the frequency domain takes the spring's tangent at each load's static deflection and the damper's slope at zero velocity.",
        );
    }
    tables::freq_table(o, &r.design.frequency);
    let svg = figures::transmissibility_figure(&r.transmissibility)?;
    figure(
        o,
        "transmissibility",
        &svg,
        &format!(
            "Transmissibility of the linearised corner from road displacement, empty and full load (log axes); {}.",
            linear_damping(r)
        ),
    );
    if let Some(sp) = &r.spectra {
        let svg = figures::exceedance_figure(&r.speeds_kmh, sp)?;
        figure(
            o,
            "exceedance",
            &svg,
            &format!(
                "Load spectra of the recorded runs (spectra.parquet, seed {}): for each rainflow-counted force and load, the cycles per km whose range is at least ΔF, against ΔF (log axes), counted on every step after the warm-up; grey dashed: the initial selection.",
                sp.seed
            ),
        );
    }
    let _ = writeln!(o, "</section>");
    Ok(())
}

pub(super) fn figure(o: &mut String, kind: &str, svg: &str, caption: &str) {
    let _ = writeln!(
        o,
        "<figure class=\"fig\" data-figure=\"{kind}\">\n{svg}\n<figcaption>{caption}</figcaption>\n</figure>"
    );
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

/// A unit in brackets: "–" for a ratio.
fn unit_label(unit: &str) -> &str {
    if unit == "-" { "–" } else { unit }
}

/// " N/mm" after a value; nothing for a ratio.
fn unit_suffix(unit: &str) -> String {
    if unit == "-" {
        String::new()
    } else {
        format!(" {unit}")
    }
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
