//! The page's tables: the chosen point's cells, the frequency summaries, the design, and the
//! map's intervals and Pareto front.

use std::fmt::Write;

use super::{esc, limit_text, num, unit_label};
use crate::method::indexes::INDEX_INFO;
use crate::report::view::{ChosenCell, Design, LoadFreq, MapReport};
use crate::vehicle::PerLoad;

/// Index1–7 per speed and seed, and the ISO 2631-1 weighted RMS acceleration.
pub(super) fn chosen_table(o: &mut String, cells: &[ChosenCell]) {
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
        let f = |v: Option<f64>| v.map_or("—".to_string(), |x| format!("{x:.3}"));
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
            f(c.weighted_rms_m_s2.empty),
            esc(c.comfort.empty.unwrap_or("diverged")),
            f(c.weighted_rms_m_s2.full),
            esc(c.comfort.full.unwrap_or("diverged"))
        );
    }
    let _ = writeln!(o, "</table>");
}

/// `[damage]`: per speed and seed, each counted force's pseudo-damage per km, empty and full,
/// with `speed_shares` the point's share-weighted damage over the speeds, and each over the
/// initial selection's (— where not counted or not compared).
pub(super) fn damage_table(o: &mut String, cells: &[ChosenCell]) {
    type Of = fn(&ChosenCell) -> [PerLoad<Option<f64>>; 3];
    let forces: [(&str, Of); 2] = [
        ("suspension force", |c| {
            [
                c.suspension_damage_per_km,
                c.suspension_damage_duty_per_km,
                c.suspension_damage_ratio,
            ]
        }),
        ("tire force", |c| {
            [
                c.tire_damage_per_km,
                c.tire_damage_duty_per_km,
                c.tire_damage_ratio,
            ]
        }),
    ];
    let counted: Vec<_> = forces
        .iter()
        .filter(|(_, f)| cells.iter().any(|c| f(c)[0].empty.is_some()))
        .collect();
    let duty = cells.iter().any(|c| {
        c.suspension_damage_duty_per_km.empty.is_some() || c.tire_damage_duty_per_km.empty.is_some()
    });
    let mut head = vec!["speed km/h".to_string(), "seed".to_string()];
    for (name, _) in &counted {
        let mut kinds = vec!["1/km"];
        if duty {
            kinds.push("share-weighted 1/km");
        }
        kinds.push("× initial");
        for kind in kinds {
            for load in ["empty", "full"] {
                head.push(format!("{name} {load} {kind}"));
            }
        }
    }
    let _ = writeln!(
        o,
        "<table class=\"damage\">\n<tr>{}</tr>",
        head.iter()
            .map(|h| format!("<th>{h}</th>"))
            .collect::<String>()
    );
    for c in cells {
        let e = |v: Option<f64>| v.map_or("—".to_string(), |x| format!("{x:.4e}"));
        let r = |v: Option<f64>| v.map_or("—".to_string(), |x| format!("{x:.3}"));
        let _ = write!(
            o,
            "<tr><td class=\"n\">{}</td><td class=\"n\">{}</td>",
            c.speed_kmh, c.seed
        );
        for (_, f) in &counted {
            let [d, shared, ratio] = f(c);
            let mut v = vec![e(d.empty), e(d.full)];
            if duty {
                v.extend([e(shared.empty), e(shared.full)]);
            }
            v.extend([r(ratio.empty), r(ratio.full)]);
            for v in v {
                let _ = write!(o, "<td class=\"n\">{v}</td>");
            }
        }
        let _ = writeln!(o, "</tr>");
    }
    let _ = writeln!(o, "</table>");
}

/// Partial and modal frequencies and damping ratios per load.
pub(super) fn freq_table(o: &mut String, f: &LoadFreq) {
    let _ = writeln!(
        o,
        "<table class=\"freq\">\n<tr><th>load</th><th>partial Hz</th><th>partial ζ</th><th>body Hz</th><th>body ζ</th><th>wheel-hop Hz</th><th>wheel-hop ζ</th></tr>"
    );
    for (load, x) in f.iter() {
        let od = |b: bool| if b { " (overdamped)" } else { "" };
        let _ = writeln!(
            o,
            "<tr><td>{}</td><td class=\"n\">{:.3}</td><td class=\"n\">{:.3}</td><td class=\"n\">{:.3}</td><td class=\"n\">{:.3}{}</td><td class=\"n\">{:.3}</td><td class=\"n\">{:.3}{}</td></tr>",
            load.as_str(),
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

/// The chosen design's parameters.
pub(super) fn design_table(o: &mut String, d: &Design) {
    let _ = writeln!(
        o,
        "<table class=\"kv\"><tr><th>stiffness</th><td>{:.1} N/mm</td></tr><tr><th>tension damping</th><td>{:.2} N·s/mm</td></tr><tr><th>compression damping</th><td>{:.2} N·s/mm</td></tr><tr><th>tension/compression ratio</th><td>{:.3}</td></tr></table>",
        d.stiffness_n_per_mm, d.tension_damping_ns_per_mm, d.compression_damping_ns_per_mm, d.ratio
    );
}

/// The map's feasible y intervals per x, with the limit at each edge (folded away).
pub(super) fn intervals_table(o: &mut String, mr: &MapReport) {
    let _ = writeln!(
        o,
        "<details><summary>Feasible {} intervals per {}</summary>\n<table class=\"chosen\">\n<tr><th>{} [{}]</th><th>feasible {} [{}]</th><th>low / high edge</th></tr>",
        mr.y,
        mr.x,
        mr.x,
        unit_label(mr.x_unit),
        mr.y,
        unit_label(mr.y_unit)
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
}

/// The map's Pareto front.
pub(super) fn pareto_table(o: &mut String, mr: &MapReport) {
    let damage = mr.has_damage();
    let _ = writeln!(
        o,
        "<h3>Pareto front ({} of the feasible points)</h3>\n<table class=\"chosen\">\n<tr><th>{} [{}]</th><th>{} [{}]</th><th>ride comfort</th><th>road holding</th>{}<th>objective</th></tr>",
        mr.pareto_front.len(),
        mr.x,
        unit_label(mr.x_unit),
        mr.y,
        unit_label(mr.y_unit),
        if damage {
            "<th>damage × initial</th>"
        } else {
            ""
        }
    );
    for p in &mr.pareto_front {
        let d = match p.relative_damage.filter(|_| damage) {
            Some(d) => format!("<td class=\"n\">{d:.3}</td>"),
            None => String::new(),
        };
        let _ = writeln!(
            o,
            "<tr><td class=\"n\">{}</td><td class=\"n\">{}</td><td class=\"n\">{:.4}</td><td class=\"n\">{:.4}</td>{d}<td class=\"n\">{:.4}</td></tr>",
            num(p.x, 4),
            num(p.y, 4),
            p.ride_comfort,
            p.road_holding,
            p.objective
        );
    }
    let _ = writeln!(o, "</table>");
}
