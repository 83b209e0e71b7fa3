//! Colours, markers, names and ids shared by the drawings, and the series styles.

use rerun::components::MarkerShape;
use rerun::{EntityPath, EntityPathPart, RecordingStream, SeriesLines, SeriesPoints};

use crate::method::outcome::Range;
use crate::method::plan::{Role, Stage};
use crate::method::sink::TraceRun;
use crate::vehicle::Suspension;

pub(super) type Rgba = [u8; 4];

pub(super) const LIMIT_COLOR: Rgba = [255, 70, 70, 255];
pub(super) const FEASIBLE_COLOR: Rgba = [70, 210, 110, 150];
pub(super) const CHOSEN_COLOR: Rgba = [255, 255, 255, 255];
pub(super) const ROAD_COLOR: Rgba = [165, 165, 165, 255];
pub(super) const START_COLOR: Rgba = [90, 150, 240, 255];
pub(super) const CHOSEN_RUN_COLOR: Rgba = [255, 150, 40, 255];
/// Markers of the sweep curves, one per seed (the diamond is the chosen point).
pub(super) const SEED_MARKERS: [MarkerShape; 8] = [
    MarkerShape::Circle,
    MarkerShape::Square,
    MarkerShape::Up,
    MarkerShape::Down,
    MarkerShape::Cross,
    MarkerShape::Plus,
    MarkerShape::Left,
    MarkerShape::Right,
];

pub(super) fn path(parts: &[&str]) -> EntityPath {
    EntityPath::new(parts.iter().map(|p| EntityPathPart::new(*p)).collect())
}

/// FNV-1a, 64 bit.
pub(super) fn fnv(text: &str, seed: u64) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64 ^ seed;
    for b in text.bytes() {
        h = (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// A UUID (version 4 layout) derived from a name, so blueprints are reproducible.
pub(super) fn name_uuid(name: &str) -> [u8; 16] {
    let mut b = [0u8; 16];
    b[..8].copy_from_slice(&fnv(name, 0).to_be_bytes());
    b[8..].copy_from_slice(&fnv(name, 0x9e37_79b9_7f4a_7c15).to_be_bytes());
    b[6] = (b[6] & 0x0f) | 0x40;
    b[8] = (b[8] & 0x3f) | 0x80;
    b
}

pub(super) fn uuid_string(b: [u8; 16]) -> String {
    rerun::external::uuid::Uuid::from_bytes(b).to_string()
}

pub(super) fn lerp_color(stops: &[[u8; 3]], t: f64) -> Rgba {
    let t = t.clamp(0.0, 1.0) * (stops.len() - 1) as f64;
    let i = (t.floor() as usize).min(stops.len() - 2);
    let f = t - i as f64;
    let c = |k: usize| (stops[i][k] as f64 * (1.0 - f) + stops[i + 1][k] as f64 * f).round() as u8;
    [c(0), c(1), c(2), 255]
}

/// Sequential colours from the lowest speed (blue) to the highest (red).
pub(super) fn speed_color(i: usize, n: usize) -> Rgba {
    const STOPS: [[u8; 3]; 4] = [
        [66, 133, 244],
        [52, 190, 100],
        [250, 200, 20],
        [240, 70, 55],
    ];
    if n <= 1 {
        [66, 133, 244, 255]
    } else {
        lerp_color(&STOPS, i as f64 / (n - 1) as f64)
    }
}

pub(super) fn lighten(c: Rgba, f: f64) -> Rgba {
    let m = |v: u8| (v as f64 + (255.0 - v as f64) * f).round() as u8;
    [m(c[0]), m(c[1]), m(c[2]), c[3]]
}

pub(super) fn speed_tag(speed_kmh: f64, seed: u64, n_seeds: usize) -> String {
    if n_seeds > 1 {
        format!("{speed_kmh}kmh_seed{seed}")
    } else {
        format!("{speed_kmh}kmh")
    }
}

pub(super) fn speed_title(speed_kmh: f64, seed: u64, n_seeds: usize) -> String {
    if n_seeds > 1 {
        format!("{speed_kmh} km/h · seed {seed}")
    } else {
        format!("{speed_kmh} km/h")
    }
}

/// The swept value of a design as written in reports, with its unit.
pub(super) fn value_label(stage: Stage, s: &Suspension) -> String {
    let v = stage.value(s);
    match stage {
        Stage::Stiffness => format!("{v:.0} N/mm"),
        Stage::Damping => format!("{v:.2} N·s/mm"),
        Stage::Ratio => format!("r = {v:.2}"),
        Stage::Design => format!("{v:.0} N/mm"),
        // Two parameters vary on a map: the whole design.
        Stage::Map => format!(
            "{v:.0} N/mm, {:.1}/{:.1} N·s/mm",
            s.tension_damping_ns_per_m / 1e3,
            s.compression_damping_ns_per_m / 1e3
        ),
    }
}

pub(super) fn stage_value_text(stage: Stage, v: f64) -> String {
    match stage {
        Stage::Stiffness | Stage::Design | Stage::Map => format!("{v:.0}"),
        Stage::Damping => format!("{v:.2}"),
        Stage::Ratio => format!("{v:.2}"),
    }
}

pub(super) fn ranges_text(stage: Stage, ranges: &[Range]) -> String {
    let unit = match stage {
        Stage::Ratio => String::new(),
        s => format!(" {}", s.unit()),
    };
    let parts: Vec<String> = ranges
        .iter()
        .map(|r| {
            if (r.high - r.low).abs() < 1e-12 {
                stage_value_text(stage, r.low)
            } else {
                format!(
                    "{}–{}",
                    stage_value_text(stage, r.low),
                    stage_value_text(stage, r.high)
                )
            }
        })
        .collect();
    format!("{}{unit}", parts.join(", "))
}

/// The damage plots' quantity: with `damage.speed_shares` (`shares`) a point's ratio is
/// the share-weighted damage's over the speeds, one value for all of them.
pub(super) fn damage_title(shares: bool) -> &'static str {
    if shares {
        "Share-weighted pseudo-damage"
    } else {
        "Pseudo-damage"
    }
}

pub(super) fn capitalise(s: &str) -> String {
    let mut c = s.chars();
    c.next()
        .map(|f| f.to_uppercase().collect::<String>() + c.as_str())
        .unwrap_or_default()
}

pub(super) fn limit_name(l: Option<crate::method::outcome::Limit>) -> &'static str {
    l.map_or("grid end", |l| l.short_name())
}

/// How a traced run is named in legends: its role and its design.
pub(super) fn role_label(r: &TraceRun) -> String {
    let role = match r.role {
        Role::StartChosen => "start = chosen".to_string(),
        Role::Other => format!("point {}", r.point),
        other => other.as_str().to_string(),
    };
    if r.stage == Stage::Design {
        let s = &r.suspension;
        format!(
            "design ({:.0} N/mm, {:.2} / {:.2} N·s/mm)",
            s.stiffness_n_per_m / 1e3,
            s.tension_damping_ns_per_m / 1e3,
            s.compression_damping_ns_per_m / 1e3
        )
    } else {
        format!("{role} ({})", value_label(r.stage, &r.suspension))
    }
}

/// A traced run's colour: blue the start, orange the choice, else by its place `i` of `n`.
pub(super) fn role_color(r: &TraceRun, i: usize, n: usize) -> Rgba {
    match r.role {
        Role::Start => START_COLOR,
        Role::Chosen | Role::StartChosen => CHOSEN_RUN_COLOR,
        Role::Other => speed_color(i, n),
    }
}

pub(super) fn send_series_style(
    rec: &RecordingStream,
    p: &EntityPath,
    names: &[String],
    colors: &[Rgba],
    width: f32,
    marker: Option<(MarkerShape, f32)>,
) -> anyhow::Result<()> {
    rec.log_static(
        p.clone(),
        &SeriesLines::new()
            .with_names(names.iter().cloned())
            .with_colors(colors.iter().copied())
            .with_widths(vec![width; names.len()]),
    )?;
    if let Some((shape, size)) = marker {
        send_points_style(rec, p, names, colors, shape, size)?;
    }
    Ok(())
}

pub(super) fn send_points_style(
    rec: &RecordingStream,
    p: &EntityPath,
    names: &[String],
    colors: &[Rgba],
    shape: MarkerShape,
    size: f32,
) -> anyhow::Result<()> {
    rec.log_static(
        p.clone(),
        &SeriesPoints::new()
            .with_names(names.iter().cloned())
            .with_colors(colors.iter().copied())
            .with_markers(vec![shape; names.len()])
            .with_marker_sizes(vec![size; names.len()]),
    )?;
    Ok(())
}
