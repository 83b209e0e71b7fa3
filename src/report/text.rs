//! `report --format table` and `--format markdown`: the report model as text.

use super::view::{LoadFreq, MapPoint, MapReport, Report};
use crate::method::outcome::Limit;

fn limit_name(l: &Option<Limit>) -> &'static str {
    l.map_or("grid end", |l| l.describe())
}

/// The report as plain text (`markdown = false`) or Markdown.
pub fn render(r: &Report, markdown: bool) -> String {
    use std::fmt::Write;
    let mut o = String::new();
    let h = |o: &mut String, t: &str| {
        if markdown {
            let _ = writeln!(o, "\n## {t}\n");
        } else {
            let _ = writeln!(o, "\n{t}\n{}", "-".repeat(t.chars().count()));
        }
    };
    if markdown {
        let _ = writeln!(o, "# suspviz report: {}", r.scenario);
    } else {
        let _ = writeln!(o, "suspviz report: {}", r.scenario);
    }
    if !r.description.is_empty() {
        let _ = writeln!(o, "{}", r.description);
    }
    let _ = writeln!(
        o,
        "speeds {:?} km/h, seeds {:?}, travel limit {} mm",
        r.speeds_kmh, r.seeds, r.travel_limit_mm
    );
    if let Some(rd) = &r.road {
        let lateral = if rd.format.is_crg() {
            format!(", lateral {} m", rd.lateral_m)
        } else {
            String::new()
        };
        let _ = writeln!(
            o,
            "road: {} ({}{lateral}, {:.1} m, contact length {} m, sha256 {}): {}",
            rd.file, rd.format, rd.length_m, rd.contact_length_m, rd.sha256, rd.describe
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
    if let Some(c) = &r.corner {
        h(&mut o, "Corner at its limits (docs/model.md §8)");
        for (label, value) in c.lines() {
            let _ = writeln!(o, "{label}: {value}");
        }
    }
    h(&mut o, "Initial selection (frequency domain)");
    let _ = writeln!(
        o,
        "k0 = {:.1} N/mm, c0 = {:.2} N·s/mm (full-load {:.2} Hz, ζ = {:.4})",
        r.initial.stiffness_n_per_mm,
        r.initial.damping_ns_per_mm,
        r.initial.full_load_frequency_hz,
        r.initial.damping_ratio
    );
    freq_table(&mut o, &r.initial.frequency, markdown);
    for s in &r.stages {
        h(
            &mut o,
            &format!("Stage {}: {} [{}]", s.stage, s.parameter, s.unit),
        );
        let grid: Vec<String> = s.grid.iter().map(|g| format!("{g:.4}")).collect();
        let _ = writeln!(o, "grid ({} points): {}", s.grid.len(), grid.join(", "));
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
        for (k, e) in s.edge_spread.iter().enumerate() {
            let f = |sp: &Option<crate::method::outcome::Spread>| {
                sp.map_or("no seed has a range there".to_string(), |x| {
                    format!(
                        "min {:.4}, median {:.4}, max {:.4} ({} seeds)",
                        x.min, x.median, x.max, x.seeds
                    )
                })
            };
            let _ = writeln!(
                o,
                "range {} over the seeds: low edge {}; high edge {}",
                k + 1,
                f(&e.low),
                f(&e.high)
            );
        }
        if r.seeds.len() > 1 && r.seeds.len() <= 10 {
            for (seed, rs) in &s.feasible_ranges_per_seed {
                let t: Vec<String> = rs
                    .iter()
                    .map(|r| format!("{:.4} – {:.4}", r[0], r[1]))
                    .collect();
                let _ = writeln!(
                    o,
                    "  seed {seed}: {}",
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
                c.comfort_empty.unwrap_or("diverged"),
                c.comfort_full.unwrap_or("diverged")
            );
        }
        if let Some(c) = s.chosen_indexes.last().filter(|_| r.corner.is_some()) {
            let f = |v: Option<f64>, unit: &str, p: usize| {
                v.map_or("–".to_string(), |x| format!("{x:.p$} {unit}"))
            };
            let _ = writeln!(
                o,
                "at {} km/h: bump-stop contact {} / {} (peak {} / {}), rebound-stop contact {} / {} (peak {} / {}), off the ground {} / {}, peak tire force {} / {} (empty / full)",
                c.speed_kmh,
                f(c.bump_stop_contact_empty_s, "s", 3),
                f(c.bump_stop_contact_full_s, "s", 3),
                f(c.peak_bump_stop_force_empty_n, "N", 0),
                f(c.peak_bump_stop_force_full_n, "N", 0),
                f(c.rebound_stop_contact_empty_s, "s", 3),
                f(c.rebound_stop_contact_full_s, "s", 3),
                f(c.peak_rebound_stop_force_empty_n, "N", 0),
                f(c.peak_rebound_stop_force_full_n, "N", 0),
                f(c.time_off_ground_empty_s, "s", 3),
                f(c.time_off_ground_full_s, "s", 3),
                f(c.peak_tire_force_empty_n, "N", 0),
                f(c.peak_tire_force_full_n, "N", 0),
            );
        }
        let sep = if markdown { "|" } else { " " };
        let head: Vec<String> = ["speed km/h".to_string(), "seed".to_string()]
            .into_iter()
            .chain(
                crate::method::indexes::INDEX_INFO
                    .iter()
                    .map(|i| format!("{} {}", i.name(), i.symbol)),
            )
            .chain(["ok", "a_w E m/s²", "a_w F m/s²"].map(String::from))
            .collect();
        if markdown {
            let _ = writeln!(
                o,
                "\n| {} |\n|{}|",
                head.join(" | "),
                vec!["---"; head.len()].join("|")
            );
        } else {
            let _ = writeln!(
                o,
                "{}",
                head.iter()
                    .map(|c| format!("{c:>11}"))
                    .collect::<Vec<_>>()
                    .join(" ")
            );
        }
        for c in &s.chosen_indexes {
            let f = |v: Option<f64>, p: usize| v.map_or("null".to_string(), |x| format!("{x:.p$}"));
            let cells: Vec<String> = [format!("{}", c.speed_kmh), c.seed.to_string()]
                .into_iter()
                .chain(c.index_texts("null"))
                .chain([
                    if c.feasible {
                        "yes".into()
                    } else {
                        "NO".into()
                    },
                    f(c.weighted_rms_empty_m_s2, 3),
                    f(c.weighted_rms_full_m_s2, 3),
                ])
                .collect();
            if markdown {
                let _ = writeln!(o, "| {} |", cells.join(" | "));
            } else {
                let _ = writeln!(
                    o,
                    "{}",
                    cells
                        .iter()
                        .map(|c| format!("{c:>11}"))
                        .collect::<Vec<_>>()
                        .join(sep)
                );
            }
        }
    }
    if let Some(m) = &r.map {
        map_section(&mut o, m, markdown, &h);
    }
    h(&mut o, "Design");
    let d = &r.design;
    let _ = writeln!(
        o,
        "stiffness {:.1} N/mm, tension damping {:.2} N·s/mm, compression damping {:.2} N·s/mm, ratio {:.3}",
        d.stiffness_n_per_mm, d.tension_damping_ns_per_mm, d.compression_damping_ns_per_mm, d.ratio
    );
    freq_table(&mut o, &d.frequency, markdown);
    o
}

fn freq_table(o: &mut String, f: &LoadFreq, markdown: bool) {
    use std::fmt::Write;
    let rows = [("empty", &f.empty), ("full", &f.full)];
    if markdown {
        let _ = writeln!(
            o,
            "\n| load | partial Hz | partial ζ | body Hz | body ζ | wheel-hop Hz | wheel-hop ζ |\n|---|---|---|---|---|---|---|"
        );
    } else {
        let _ = writeln!(
            o,
            "{:>6} {:>11} {:>10} {:>8} {:>7} {:>13} {:>12}",
            "load", "partial Hz", "partial ζ", "body Hz", "body ζ", "wheel-hop Hz", "wheel-hop ζ"
        );
    }
    for (name, x) in rows {
        let od = |b: bool| if b { " (overdamped)" } else { "" };
        let c = [
            name.to_string(),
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
        if markdown {
            let _ = writeln!(o, "| {} |", c.join(" | "));
        } else {
            let _ = writeln!(
                o,
                "{:>6} {:>11} {:>10} {:>8} {:>7} {:>13} {:>12}",
                c[0], c[1], c[2], c[3], c[4], c[5], c[6]
            );
        }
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

/// The map: region, boundary, best point against the stages' choice, Pareto front.
fn map_section(o: &mut String, m: &MapReport, markdown: bool, h: &dyn Fn(&mut String, &str)) {
    use std::fmt::Write;
    h(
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
    if let Some(q) = &m.sequential {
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
    if markdown {
        let _ = writeln!(
            o,
            "\n| {} [{}] | feasible {} [{}] | edges |\n|---|---|---|",
            m.x, m.x_unit, m.y, m.y_unit
        );
    } else {
        let _ = writeln!(
            o,
            "\n{:>12}  feasible {} intervals [{}]",
            m.x, m.y, m.y_unit
        );
    }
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
        if markdown {
            let _ = writeln!(o, "| {:.4} | {iv} | {} |", c.x, ed.join("; "));
        } else {
            let _ = writeln!(o, "{:>12.4}  {iv}  ({})", c.x, ed.join("; "));
        }
    }
    let _ = writeln!(
        o,
        "\nPareto front, ride comfort (mean of normalised Index1 and Index2) against road holding (normalised Index3), feasible points ({}):",
        m.pareto_front.len()
    );
    for p in &m.pareto_front {
        let _ = writeln!(
            o,
            "  comfort {:.4}, road holding {:.4} at {} {:.4}, {} {:.4}",
            p.ride_comfort, p.road_holding, m.x, p.x, m.y, p.y
        );
    }
}
