//! `report --format table`: the report's view as plain text. The document is the one
//! [`super::markdown`] writes too; a [`Layout`] says how its headings and tables look.

use std::fmt::Write;

use super::view::{ChosenCell, LoadFreq, MapPoint, MapReport, Report, StageReport};
use crate::method::indexes::INDEX_INFO;
use crate::method::outcome::{Limit, Spread};
use crate::vehicle::PerLoad;

/// How a text format writes the document's title, headings and tables.
pub(super) trait Layout {
    fn title(&self, o: &mut String, text: &str);
    fn heading(&self, o: &mut String, text: &str);
    /// A table's header; `widths` are the columns' widths where the layout aligns them.
    fn table_head(&self, o: &mut String, head: &[String], widths: &[usize]);
    fn table_row(&self, o: &mut String, cells: &[String], widths: &[usize]);
    /// The map's feasible intervals per x: the header, then one row per x.
    fn intervals_head(&self, o: &mut String, m: &MapReport);
    fn intervals_row(&self, o: &mut String, x: f64, intervals: &str, edges: &str);
    /// Lines to copy as they are (TOML): indented, or a fenced block.
    fn code(&self, o: &mut String, lines: &[String]);
}

/// Plain text: underlined headings, right-aligned columns.
struct Plain;

impl Layout for Plain {
    fn title(&self, o: &mut String, text: &str) {
        let _ = writeln!(o, "{text}");
    }

    fn heading(&self, o: &mut String, text: &str) {
        let _ = writeln!(o, "\n{text}\n{}", "-".repeat(text.chars().count()));
    }

    fn table_head(&self, o: &mut String, head: &[String], widths: &[usize]) {
        self.table_row(o, head, widths);
    }

    fn table_row(&self, o: &mut String, cells: &[String], widths: &[usize]) {
        let cells: Vec<String> = cells
            .iter()
            .zip(widths)
            .map(|(c, &w)| format!("{c:>w$}"))
            .collect();
        let _ = writeln!(o, "{}", cells.join(" "));
    }

    fn intervals_head(&self, o: &mut String, m: &MapReport) {
        let _ = writeln!(
            o,
            "\n{:>12}  feasible {} intervals [{}]",
            m.x, m.y, m.y_unit
        );
    }

    fn intervals_row(&self, o: &mut String, x: f64, intervals: &str, edges: &str) {
        let _ = writeln!(o, "{x:>12.4}  {intervals}  ({edges})");
    }

    fn code(&self, o: &mut String, lines: &[String]) {
        code_block(o, lines, false);
    }
}

/// Lines to copy as they are (TOML): indented in text, a fenced block in Markdown. For
/// either layout's report.
pub(crate) fn code_block(o: &mut String, lines: &[String], markdown: bool) {
    if markdown {
        let _ = writeln!(o, "\n```toml\n{}\n```\n", lines.join("\n"));
    } else {
        for l in lines {
            let _ = writeln!(o, "    {l}");
        }
    }
}

/// The report as plain text.
pub fn render(r: &Report) -> String {
    document(r, &Plain)
}

fn limit_name(l: &Option<Limit>) -> &'static str {
    l.map_or("grid end", |l| l.describe())
}

/// The report in `layout`: its setting, the initial selection, each stage, the map and the
/// design.
pub(super) fn document(r: &Report, layout: &dyn Layout) -> String {
    let mut o = String::new();
    setting(&mut o, r, layout);
    layout.heading(&mut o, "Initial selection (frequency domain)");
    let i = &r.initial;
    let _ = writeln!(
        o,
        "k0 = {:.1} N/mm, c0 = {:.2} N·s/mm{}",
        i.stiffness_n_per_mm,
        i.damping_ns_per_mm,
        i.targets_phrase(" (", ", ", ")")
    );
    if let Some(m) = &i.measured {
        let _ = writeln!(o, "{}", m.line());
    }
    freq_table(&mut o, &i.frequency, layout);
    for s in &r.stages {
        stage(&mut o, r, s, layout);
    }
    if let Some(m) = &r.map {
        map_section(&mut o, m, layout);
    }
    layout.heading(&mut o, "Design");
    let d = &r.design;
    let _ = writeln!(
        o,
        "stiffness {:.1} N/mm, tension damping {:.2} N·s/mm, compression damping {:.2} N·s/mm, ratio {:.3}",
        d.stiffness_n_per_mm, d.tension_damping_ns_per_mm, d.compression_damping_ns_per_mm, d.ratio
    );
    if let Some(a) = &d.as_ordered {
        let _ = writeln!(o, "as ordered: {}", a.line());
    }
    use crate::report::view::corner::{RUN_ALONE, design_toml};
    let _ = writeln!(o, "{RUN_ALONE}");
    layout.code(
        &mut o,
        &design_toml(
            "design",
            d.stiffness_n_per_mm,
            d.tension_damping_ns_per_mm,
            d.compression_damping_ns_per_mm,
            d.as_ordered.as_ref(),
        ),
    );
    freq_table(&mut o, &d.frequency, layout);
    o
}

/// The title, the run's speeds and seeds, the road and the corner.
fn setting(o: &mut String, r: &Report, layout: &dyn Layout) {
    layout.title(o, &format!("suspviz report: {}", r.scenario));
    if !r.description.is_empty() {
        let _ = writeln!(o, "{}", r.description);
    }
    let _ = writeln!(
        o,
        "speeds {:?} km/h, seeds {:?}, travel limit {} mm",
        r.speeds_kmh, r.seeds, r.travel_limit_mm
    );
    if let Some(rd) = &r.road {
        let lateral = rd
            .crg_lateral_m
            .map_or(String::new(), |l| format!(", lateral {l} m"));
        let _ = writeln!(
            o,
            "road: {} ({}{lateral}, {:.1} m, contact length {} m, sha256 {}): {}",
            rd.file,
            rd.format.as_str(),
            rd.length_m,
            rd.contact_length_m,
            rd.sha256,
            rd.describe
        );
        for n in &rd.notes {
            let _ = writeln!(o, "note: {n}");
        }
    }
    if let Some(l) = r.tire_contact_length_m {
        let _ = writeln!(
            o,
            "the tire follows the road enveloped over its {l} m contact patch (docs/model.md §3.5)"
        );
    }
    if let Some(d) = &r.damage {
        let _ = writeln!(o, "load cycles (docs/model.md §11): {}", d.line());
        let _ = writeln!(o, "{}", crate::report::view::NOT_A_LIFE);
    }
    if let Some(c) = &r.corner {
        layout.heading(o, "Corner at its limits (docs/model.md §8)");
        for (label, value) in c.lines() {
            let _ = writeln!(o, "{label}: {value}");
        }
    }
}

fn stage(o: &mut String, r: &Report, s: &StageReport, layout: &dyn Layout) {
    layout.heading(
        o,
        &format!("Stage {}: {} [{}]", s.stage.as_str(), s.parameter, s.unit),
    );
    let grid: Vec<String> = s.grid.iter().map(|g| format!("{g:.4}")).collect();
    let _ = writeln!(o, "grid ({} points): {}", s.grid.len(), grid.join(", "));
    if !s.relative_damage.is_empty() {
        let d: Vec<String> = s
            .relative_damage
            .iter()
            .map(|d| d.map_or("–".into(), |d| format!("{d:.3}")))
            .collect();
        let cap = r
            .damage
            .as_ref()
            .and_then(|d| d.relative_damage_cap)
            .map_or(String::new(), |c| format!(" (limit < {c})"));
        let _ = writeln!(
            o,
            "damage over the initial selection's per point (worst over speeds, seeds, loads, forces): {}{cap}",
            d.join(", ")
        );
    }
    if s.feasible_ranges.is_empty() {
        let _ = writeln!(
            o,
            "feasible: NONE — binding limit: {}; carried on the least-violating point",
            limit_name(&s.binding_limit)
        );
    }
    for (rg, lim) in s.feasible_ranges.iter().zip(&s.range_limits) {
        let _ = writeln!(
            o,
            "feasible: {:.4} – {:.4} {}  (low edge: {}; high edge: {})",
            rg[0],
            rg[1],
            s.unit,
            limit_name(&lim[0]),
            limit_name(&lim[1])
        );
    }
    if let Some(rd) = &r.road {
        let _ = writeln!(o, "on the road {}: {}", rd.file, rd.describe);
    }
    seeds(o, r, s);
    let _ = writeln!(
        o,
        "start {:.4}, chosen {:.4} {} (point {})",
        s.start, s.chosen, s.unit, s.chosen_point
    );
    for d in &s.diverged {
        let _ = writeln!(o, "DIVERGED: {d}");
    }
    if let Some(c) = s.chosen_indexes.last() {
        let _ = writeln!(
            o,
            "ride comfort at {} km/h (ISO 2631-1 a_w): empty {}, full {}",
            c.speed_kmh,
            c.comfort.empty.unwrap_or("diverged"),
            c.comfort.full.unwrap_or("diverged")
        );
    }
    if let Some(c) = s.chosen_indexes.last().filter(|_| r.corner.is_some()) {
        corner_line(o, c);
    }
    if let Some(c) = s.chosen_indexes.last() {
        damage_line(o, c);
    }
    chosen_table(o, &s.chosen_indexes, layout);
}

/// `[damage]`: the chosen point's pseudo-damage per km at its last cell, empty / full, with
/// each over the initial selection's; with `speed_shares` the share-weighted damage over the
/// speeds too, which the ratios then compare.
fn damage_line(o: &mut String, c: &ChosenCell) {
    let duty = c.suspension_damage_duty_per_km.empty.is_some()
        || c.tire_damage_duty_per_km.empty.is_some();
    let forces = |duty_line: bool| -> Vec<String> {
        let per_force = [
            (
                "suspension force",
                if duty_line {
                    &c.suspension_damage_duty_per_km
                } else {
                    &c.suspension_damage_per_km
                },
                &c.suspension_damage_ratio,
            ),
            (
                "tire force",
                if duty_line {
                    &c.tire_damage_duty_per_km
                } else {
                    &c.tire_damage_per_km
                },
                &c.tire_damage_ratio,
            ),
        ];
        per_force
            .iter()
            .filter(|(_, v, _)| v.empty.is_some() || v.full.is_some())
            .map(|(name, v, ratio)| {
                let f = |v: &Option<f64>| v.map_or("–".to_string(), |x| format!("{x:.4e}"));
                let g = |v: &Option<f64>| v.map_or("–".to_string(), |x| format!("{x:.3}"));
                // The ratios compare what the limit compares: the per-speed damage, or the
                // share-weighted one.
                let ratio = if duty == duty_line && (ratio.empty.is_some() || ratio.full.is_some())
                {
                    format!(
                        " (× {} / {} the initial selection's)",
                        g(&ratio.empty),
                        g(&ratio.full)
                    )
                } else {
                    String::new()
                };
                format!("{name} {} / {}{ratio}", f(&v.empty), f(&v.full))
            })
            .collect()
    };
    let counted = forces(false);
    if !counted.is_empty() {
        let _ = writeln!(
            o,
            "pseudo-damage per km at {} km/h (rainflow, Σ n·(ΔF/1 kN)^m; empty / full): {}",
            c.speed_kmh,
            counted.join(", ")
        );
    }
    if duty {
        let _ = writeln!(
            o,
            "pseudo-damage per km over the speeds, share-weighted (damage.speed_shares; empty / full): {}",
            forces(true).join(", ")
        );
    }
}

/// The spread of the range edges over the seeds, and each seed's own ranges (up to ten seeds).
fn seeds(o: &mut String, r: &Report, s: &StageReport) {
    let spread = |sp: &Option<Spread>| {
        sp.map_or("no seed has a range there".to_string(), |x| {
            format!(
                "min {:.4}, median {:.4}, max {:.4} ({} seeds)",
                x.min, x.median, x.max, x.seeds
            )
        })
    };
    for (k, e) in s.edge_spread.iter().enumerate() {
        let _ = writeln!(
            o,
            "range {} over the seeds: low edge {}; high edge {}",
            k + 1,
            spread(&e.low),
            spread(&e.high)
        );
    }
    if r.seeds.len() > 1 && r.seeds.len() <= 10 {
        for (seed, rs) in &s.feasible_ranges_per_seed {
            let t: Vec<String> = rs
                .iter()
                .map(|r| format!("{:.4} – {:.4}", r[0], r[1]))
                .collect();
            let t = if t.is_empty() {
                "none".into()
            } else {
                t.join(", ")
            };
            let _ = writeln!(o, "  seed {seed}: {t}");
        }
    }
}

/// The corner's elements at the chosen point's last cell, empty / full.
fn corner_line(o: &mut String, c: &ChosenCell) {
    let pair = |v: &PerLoad<Option<f64>>, unit: &str, p: usize| {
        let f = |v: &Option<f64>| v.map_or("–".to_string(), |x| format!("{x:.p$} {unit}"));
        format!("{} / {}", f(&v.empty), f(&v.full))
    };
    let _ = writeln!(
        o,
        "at {} km/h: bump-stop contact {} (peak {}), rebound-stop contact {} (peak {}), off the ground {}, peak tire force {} (empty / full)",
        c.speed_kmh,
        pair(&c.bump_stop_contact_s, "s", 3),
        pair(&c.peak_bump_stop_force_n, "N", 0),
        pair(&c.rebound_stop_contact_s, "s", 3),
        pair(&c.peak_rebound_stop_force_n, "N", 0),
        pair(&c.time_off_ground_s, "s", 3),
        pair(&c.peak_tire_force_n, "N", 0),
    );
}

/// Index1–7 and the weighted RMS of every cell of the chosen point.
fn chosen_table(o: &mut String, cells: &[ChosenCell], layout: &dyn Layout) {
    let head: Vec<String> = ["speed km/h".to_string(), "seed".to_string()]
        .into_iter()
        .chain(
            INDEX_INFO
                .iter()
                .map(|i| format!("{} {}", i.name(), i.symbol)),
        )
        .chain(["ok", "a_w E m/s²", "a_w F m/s²"].map(String::from))
        .collect();
    let widths = vec![11; head.len()];
    layout.table_head(o, &head, &widths);
    for c in cells {
        let f = |v: Option<f64>| v.map_or("null".to_string(), |x| format!("{x:.3}"));
        let row: Vec<String> = [format!("{}", c.speed_kmh), c.seed.to_string()]
            .into_iter()
            .chain(c.index_texts("null"))
            .chain([
                if c.feasible { "yes" } else { "NO" }.to_string(),
                f(c.weighted_rms_m_s2.empty),
                f(c.weighted_rms_m_s2.full),
            ])
            .collect();
        layout.table_row(o, &row, &widths);
    }
}

fn freq_table(o: &mut String, f: &LoadFreq, layout: &dyn Layout) {
    const WIDTHS: [usize; 7] = [6, 11, 10, 8, 7, 13, 12];
    let head = [
        "load",
        "partial Hz",
        "partial ζ",
        "body Hz",
        "body ζ",
        "wheel-hop Hz",
        "wheel-hop ζ",
    ]
    .map(String::from);
    layout.table_head(o, &head, &WIDTHS);
    for (load, x) in f.iter() {
        let od = |b: bool| if b { " (overdamped)" } else { "" };
        let row = [
            load.as_str().to_string(),
            format!("{:.3}", x.partial_frequency_hz),
            format!("{:.3}", x.partial_damping_ratio),
            format!("{:.3}", x.body_frequency_hz),
            format!("{:.3}{}", x.body_damping_ratio, od(x.body_overdamped)),
            format!("{:.3}", x.wheel_hop_frequency_hz),
            format!(
                "{:.3}{}",
                x.wheel_hop_damping_ratio,
                od(x.wheel_hop_overdamped)
            ),
        ];
        layout.table_row(o, &row, &WIDTHS);
    }
}

fn point_text(p: &MapPoint, m: &MapReport) -> String {
    format!(
        "{} {:.4} {}, {} {:.4} {} (stiffness {:.1} N/mm, tension {:.2} / compression {:.2} N·s/mm), objective {:.4}, ride comfort {:.4}, road holding {:.4}, seed share {:.2}",
        m.x,
        p.x,
        m.x_unit,
        m.y,
        p.y,
        m.y_unit,
        p.stiffness_n_per_mm,
        p.tension_damping_ns_per_mm,
        p.compression_damping_ns_per_mm,
        p.objective,
        p.ride_comfort,
        p.road_holding,
        p.seed_share
    )
}

/// The map: region, best point against the stages' choice, boundary, intervals, Pareto front.
fn map_section(o: &mut String, m: &MapReport, layout: &dyn Layout) {
    layout.heading(
        o,
        &format!("Map: {} [{}] × {} [{}]", m.x, m.x_unit, m.y, m.y_unit),
    );
    let _ = writeln!(
        o,
        "{} × {} points at {} {:.4}{}; feasible: {:.1} % of the grid (a point is feasible when at least {:.0} % of the seeds meet every limit at each speed)",
        m.x_values.len(),
        m.y_values.len(),
        m.fixed,
        m.fixed_value,
        if m.fixed_unit == "-" {
            String::new()
        } else {
            format!(" {}", m.fixed_unit)
        },
        100.0 * m.feasible_fraction,
        100.0 * m.feasible_share_required
    );
    let _ = writeln!(
        o,
        "reference point (the objective is normalised by its indexes): {}",
        point_text(&m.reference, m)
    );
    match (&m.best, &m.least_violating) {
        (Some(b), _) => {
            let _ = writeln!(o, "best feasible point: {}", point_text(b, m));
        }
        (None, Some(l)) => {
            let _ = writeln!(
                o,
                "best feasible point: NONE — binding limit {}; least violating: {}",
                limit_name(&m.binding_limit),
                point_text(l, m)
            );
        }
        (None, None) => {}
    }
    sequential(o, m);
    let _ = writeln!(o, "\nboundary of the feasible region (y edges along x):");
    for b in &m.boundary {
        let _ = writeln!(
            o,
            "  {} edge over {} {:.4} – {:.4} {}: {}",
            b.edge,
            m.x,
            b.x_from,
            b.x_to,
            m.x_unit,
            limit_name(&b.limit)
        );
    }
    layout.intervals_head(o, m);
    for c in &m.columns {
        let iv: Vec<String> = c
            .intervals
            .iter()
            .map(|i| format!("{:.4} – {:.4}", i[0], i[1]))
            .collect();
        let ed: Vec<String> = c
            .limits
            .iter()
            .map(|l| format!("{} / {}", limit_name(&l[0]), limit_name(&l[1])))
            .collect();
        let iv = if iv.is_empty() {
            "none".to_string()
        } else {
            iv.join(", ")
        };
        layout.intervals_row(o, c.x, &iv, &ed.join("; "));
    }
    let damage = m.has_damage();
    let _ = writeln!(
        o,
        "\nPareto front, ride comfort (mean of normalised Index1 and Index2) against road holding (normalised Index3){}, feasible points ({}):",
        if damage {
            " and the relative damage (worst ratio to the initial selection's)"
        } else {
            ""
        },
        m.pareto_front.len()
    );
    for p in &m.pareto_front {
        let d = p
            .relative_damage
            .filter(|_| damage)
            .map_or(String::new(), |d| format!(", damage × {d:.3}"));
        let _ = writeln!(
            o,
            "  comfort {:.4}, road holding {:.4}{d} at {} {:.4}, {} {:.4}",
            p.ride_comfort, p.road_holding, m.x, p.x, m.y, p.y
        );
    }
}

/// The stages' path and choice on the map, against the map's best point.
fn sequential(o: &mut String, m: &MapReport) {
    let Some(q) = &m.sequential else {
        return;
    };
    let path: Vec<String> = q
        .path
        .iter()
        .map(|p| format!("({:.4}, {:.4})", p[0], p[1]))
        .collect();
    let _ = writeln!(
        o,
        "stages' path on the map ({}, {}): {}",
        m.x,
        m.y,
        path.join(" → ")
    );
    let verdict = if q.feasible {
        "feasible"
    } else {
        "NOT feasible"
    };
    let _ = writeln!(
        o,
        "sequential choice ({:.4}, {:.4}): objective {:.4} on the map's normalisation, {verdict}",
        q.choice[0], q.choice[1], q.objective
    );
    if let Some(d) = q.best_vs_sequential_percent {
        let word = if d < 0.0 {
            "lower: the map's best is better"
        } else if d > 0.0 {
            "higher"
        } else {
            "equal"
        };
        let _ = writeln!(
            o,
            "map's best against the sequential choice: objective {:+.2} % ({word})",
            d
        );
    }
}
