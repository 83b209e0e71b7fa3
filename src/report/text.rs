//! `report --format table` and `--format markdown`: the report model as text.

use super::model::{LoadFreq, Report};
use crate::model::Limit;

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
    let _ = writeln!(o, "speeds {:?} km/h, seeds {:?}, travel limit {} mm", r.speeds_kmh, r.seeds, r.travel_limit_mm);
    if let Some(l) = r.tire_contact_length_m {
        let _ = writeln!(o, "the tire follows the road enveloped over its {l} m contact patch (docs/model.md §3.5)");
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
        r.initial.stiffness_n_per_mm, r.initial.damping_ns_per_mm, r.initial.full_load_frequency_hz, r.initial.damping_ratio
    );
    freq_table(&mut o, &r.initial.frequency, markdown);
    for s in &r.stages {
        h(&mut o, &format!("Stage {}: {} [{}]", s.stage, s.parameter, s.unit));
        let grid: Vec<String> = s.grid.iter().map(|g| format!("{g:.4}")).collect();
        let _ = writeln!(o, "grid ({} points): {}", s.grid.len(), grid.join(", "));
        if s.feasible_ranges.is_empty() {
            let _ = writeln!(o, "feasible: NONE — binding limit: {}; carried on the least-violating point", limit_name(&s.binding_limit));
        }
        for (rg, lim) in s.feasible_ranges.iter().zip(&s.range_limits) {
            let _ = writeln!(o, "feasible: {:.4} – {:.4} {}  (low edge: {}; high edge: {})", rg[0], rg[1], s.unit, limit_name(&lim[0]), limit_name(&lim[1]));
        }
        if r.seeds.len() > 1 {
            for (seed, rs) in &s.feasible_ranges_per_seed {
                let t: Vec<String> = rs.iter().map(|r| format!("{:.4} – {:.4}", r[0], r[1])).collect();
                let _ = writeln!(o, "  seed {seed}: {}", if t.is_empty() { "none".into() } else { t.join(", ") });
            }
        }
        let _ = writeln!(o, "start {:.4}, chosen {:.4} {} (point {})", s.start, s.chosen, s.unit, s.chosen_point);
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
            let f = |v: Option<f64>, unit: &str, p: usize| v.map_or("–".to_string(), |x| format!("{x:.p$} {unit}"));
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
            .chain(crate::indexes::INDEX_INFO.iter().map(|i| format!("{} {}", i.name(), i.symbol)))
            .chain(["ok", "a_w E m/s²", "a_w F m/s²"].map(String::from))
            .collect();
        if markdown {
            let _ = writeln!(o, "\n| {} |\n|{}|", head.join(" | "), vec!["---"; head.len()].join("|"));
        } else {
            let _ = writeln!(o, "{}", head.iter().map(|c| format!("{c:>11}")).collect::<Vec<_>>().join(" "));
        }
        for c in &s.chosen_indexes {
            let f = |v: Option<f64>, p: usize| v.map_or("null".to_string(), |x| format!("{x:.p$}"));
            let cells: Vec<String> = [format!("{}", c.speed_kmh), c.seed.to_string()]
                .into_iter()
                .chain(c.index_texts("null"))
                .chain([
                    if c.feasible { "yes".into() } else { "NO".into() },
                    f(c.weighted_rms_empty_m_s2, 3),
                    f(c.weighted_rms_full_m_s2, 3),
                ])
                .collect();
            if markdown {
                let _ = writeln!(o, "| {} |", cells.join(" | "));
            } else {
                let _ = writeln!(o, "{}", cells.iter().map(|c| format!("{c:>11}")).collect::<Vec<_>>().join(sep));
            }
        }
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
        let _ = writeln!(o, "\n| load | partial Hz | partial ζ | body Hz | body ζ | wheel-hop Hz | wheel-hop ζ |\n|---|---|---|---|---|---|---|");
    } else {
        let _ = writeln!(o, "{:>6} {:>11} {:>10} {:>8} {:>7} {:>13} {:>12}", "load", "partial Hz", "partial ζ", "body Hz", "body ζ", "wheel-hop Hz", "wheel-hop ζ");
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
            format!("{:.3}{}", x.wheel_hop_damping_ratio, od(x.wheel_hop_overdamped)),
        ];
        if markdown {
            let _ = writeln!(o, "| {} |", c.join(" | "));
        } else {
            let _ = writeln!(o, "{:>6} {:>11} {:>10} {:>8} {:>7} {:>13} {:>12}", c[0], c[1], c[2], c[3], c[4], c[5], c[6]);
        }
    }
}

