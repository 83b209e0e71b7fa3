//! `[road]`: the keys each kind takes, the generated kinds (docs/model.md §3.3) and the
//! tire's contact length (§3.5). A profile road is read in [`super::profile`].

use std::path::Path;

use super::Invalid;
use super::numbers::{MAX_ROAD_INPUT_MM, Num, in_m, non_negative, positive, within};
use super::profile::profile_road;
use super::run::Step;
use crate::road::roughness::Summary;
use crate::road::{Grade, Pulse, PulseShape, PulseTrain, Road, RoadKind, Segment};
use crate::scenario::RoadFiles;
use crate::scenario::raw::{RawRoad, RawRoadKind};
use crate::units::{self, Speed};

/// The road, the simulated time at each speed, and a profile road's description.
pub struct RoadSection {
    pub road: Road,
    pub durations_s: Vec<f64>,
    pub summary: Option<Summary>,
    /// The key that sets a generated road's duration (`road.duration_s`, or a hybrid road's
    /// `road.segments`); `None` for a measured road, whose duration is its length's.
    pub duration_key: Option<&'static str>,
}

/// The road driven at `speeds_kmh` with the step `step`; a profile's file is found as
/// `files` says (relative to the scenario file `path`).
pub fn road(
    r: &RawRoad,
    speeds_kmh: &[f64],
    step: &Step,
    path: &Path,
    files: &RoadFiles,
) -> Result<RoadSection, Invalid> {
    let contact_length_m =
        non_negative("road.contact_length_m", r.contact_length_m.unwrap_or(0.0))?;
    if r.kind == RawRoadKind::Profile {
        // A profile's contact length is its exact moving average (§3.6), not the envelope.
        let (kind, durations_s, summary) = profile_road(r, speeds_kmh, path, files)?;
        return Ok(RoadSection {
            road: Road {
                kind,
                contact_length_m,
            },
            durations_s,
            summary,
            duration_key: None,
        });
    }
    let min_speed_m_s = units::min_m_s(speeds_kmh);
    let (kind, d) = generated(r, min_speed_m_s)?;
    if contact_length_m > 0.0 {
        // The envelope's time constant L/(2V) must span a step at the highest speed: RK4 of
        // e' = (z − e)/τ is accurate for dt ≤ τ and unstable beyond dt ≈ 2.8·τ.
        let dt = step.dt_s;
        let v_max = units::max_m_s(speeds_kmh);
        let shortest = 2.0 * v_max * dt;
        if contact_length_m < shortest {
            return Err(Invalid::new(
                "road.contact_length_m",
                format!(
                    "{} m is too short for dt_s = {dt} s at {} km/h: the envelope's time constant L/(2V) must be at least dt_s, \
                     so give at least {shortest:.4} m, or 0 for a point follower",
                    Num(contact_length_m),
                    Num(Speed::from_m_s(v_max).kmh())
                ),
            ));
        }
    }
    Ok(RoadSection {
        road: Road {
            kind,
            contact_length_m,
        },
        durations_s: vec![d; speeds_kmh.len()],
        summary: None,
        duration_key: Some(if r.kind == RawRoadKind::Hybrid {
            "road.segments"
        } else {
            "road.duration_s"
        }),
    })
}

/// The kind as the file writes it.
fn kind_name(kind: RawRoadKind) -> &'static str {
    match kind {
        RawRoadKind::Random => "random",
        RawRoadKind::Hybrid => "hybrid",
        RawRoadKind::SinglePulse => "single_pulse",
        RawRoadKind::Sine => "sine",
        RawRoadKind::PulseTrain => "pulse_train",
        RawRoadKind::RandomPulse => "random_pulse",
        RawRoadKind::Profile => "profile",
    }
}

/// Every key given in `[road]` applies to its kind.
pub fn check_road_keys(r: &RawRoad) -> Result<(), Invalid> {
    use RawRoadKind as K;
    // Which optional keys each kind takes.
    let present: [(&str, bool); 16] = [
        ("grade", r.grade.is_some()),
        ("duration_s", r.duration_s.is_some()),
        ("segments", r.segments.is_some()),
        ("shape", r.shape.is_some()),
        ("height_mm", r.height_mm.is_some()),
        ("length_m", r.length_m.is_some()),
        ("start_m", r.start_m.is_some()),
        ("spacing_m", r.spacing_m.is_some()),
        ("count", r.count.is_some()),
        ("amplitude_mm", r.amplitude_mm.is_some()),
        ("wavelength_m", r.wavelength_m.is_some()),
        ("file", r.file.is_some()),
        ("lateral_m", r.lateral_m.is_some()),
        ("distance_column", r.distance_column.is_some()),
        ("elevation_column", r.elevation_column.is_some()),
        ("kind", true),
    ];
    let pulse_keys = ["shape", "height_mm", "length_m", "start_m"];
    let allowed: Vec<&str> = match r.kind {
        K::Random => vec!["grade", "duration_s"],
        K::Hybrid => vec!["segments"],
        K::SinglePulse => [&pulse_keys[..], &["duration_s"]].concat(),
        K::Sine => vec!["amplitude_mm", "wavelength_m", "duration_s"],
        K::PulseTrain => [&pulse_keys[..], &["spacing_m", "count", "duration_s"]].concat(),
        K::RandomPulse => [
            &pulse_keys[..],
            &["grade", "spacing_m", "count", "duration_s"],
        ]
        .concat(),
        K::Profile => vec![
            "file",
            "lateral_m",
            "contact_length_m",
            "duration_s",
            "distance_column",
            "elevation_column",
        ],
    };
    for (key, is) in present {
        if is && key != "kind" && !allowed.contains(&key) {
            return Err(Invalid::new(
                format!("road.{key}"),
                format!(
                    "does not apply to kind = \"{}\" (it takes: {})",
                    kind_name(r.kind),
                    allowed.join(", ")
                ),
            ));
        }
    }
    Ok(())
}

/// A generated road and its duration, s (`min_speed_m_s`: the lowest speed, which drives
/// the shortest road).
fn generated(r: &RawRoad, min_speed_m_s: f64) -> Result<(RoadKind, f64), Invalid> {
    use RawRoadKind as K;
    check_road_keys(r)?;
    Ok(match r.kind {
        K::Random => (RoadKind::Random { grade: grade(r)? }, duration(r)?),
        K::Hybrid => hybrid(r)?,
        K::SinglePulse => {
            let (p, d) = (pulse(r)?, duration(r)?);
            fits(&p, d, min_speed_m_s)?;
            (RoadKind::SinglePulse { pulse: p }, d)
        }
        K::Sine => {
            let a = in_m(
                "road.amplitude_mm",
                within(
                    "road.amplitude_mm",
                    positive(
                        "road.amplitude_mm",
                        need(r, "amplitude_mm", r.amplitude_mm)?,
                    )?,
                    MAX_ROAD_INPUT_MM,
                    "mm",
                    "a metre is beyond any road's waviness",
                )?,
            )?;
            let l = positive(
                "road.wavelength_m",
                need(r, "wavelength_m", r.wavelength_m)?,
            )?;
            (
                RoadKind::Sine {
                    amplitude_m: a,
                    wavelength_m: l,
                },
                duration(r)?,
            )
        }
        K::PulseTrain => {
            let (p, d) = (pulse(r)?, duration(r)?);
            fits(&p, d, min_speed_m_s)?;
            (
                RoadKind::PulseTrain {
                    train: train(r, p)?,
                },
                d,
            )
        }
        K::RandomPulse => {
            let g = grade(r)?;
            let (p, d) = (pulse(r)?, duration(r)?);
            fits(&p, d, min_speed_m_s)?;
            (
                RoadKind::RandomPulse {
                    grade: g,
                    train: train(r, p)?,
                },
                d,
            )
        }
        K::Profile => unreachable!("profile roads are validated by profile_road"),
    })
}

/// A key the kind needs.
fn need(r: &RawRoad, key: &str, v: Option<f64>) -> Result<f64, Invalid> {
    v.ok_or_else(|| {
        Invalid::new(
            format!("road.{key}"),
            format!("missing: kind = \"{}\" needs road.{key}", kind_name(r.kind)),
        )
    })
}

fn duration(r: &RawRoad) -> Result<f64, Invalid> {
    positive("road.duration_s", need(r, "duration_s", r.duration_s)?)
}

fn grade(r: &RawRoad) -> Result<Grade, Invalid> {
    r.grade.ok_or_else(|| {
        Invalid::new(
            "road.grade",
            format!(
                "missing: kind = \"{}\" needs road.grade (A to H)",
                kind_name(r.kind)
            ),
        )
    })
}

fn hybrid(r: &RawRoad) -> Result<(RoadKind, f64), Invalid> {
    let segs = r.segments.as_ref().ok_or_else(|| {
        Invalid::new(
            "road.segments",
            "missing: kind = \"hybrid\" needs road.segments",
        )
    })?;
    if segs.is_empty() {
        return Err(Invalid::new(
            "road.segments",
            "a hybrid road needs at least one segment",
        ));
    }
    let mut segments = Vec::new();
    for (i, segment) in segs.iter().enumerate() {
        segments.push(Segment {
            grade: segment.grade,
            duration_s: positive(
                &format!("road.segments[{i}].duration_s"),
                segment.duration_s,
            )?,
        });
    }
    let total = segments.iter().map(|s| s.duration_s).sum();
    Ok((RoadKind::Hybrid { segments }, total))
}

fn pulse(r: &RawRoad) -> Result<Pulse, Invalid> {
    let height = within(
        "road.height_mm",
        need(r, "height_mm", r.height_mm)?,
        MAX_ROAD_INPUT_MM,
        "mm",
        "a metre is beyond any obstacle a wheel is driven over",
    )?;
    if height == 0.0 {
        return Err(Invalid::new(
            "road.height_mm",
            "0 mm is not a pulse: give a height (negative for a pothole)",
        ));
    }
    Ok(Pulse {
        shape: r.shape.unwrap_or(PulseShape::Cosine),
        height_m: in_m("road.height_mm", height)?,
        length_m: positive("road.length_m", need(r, "length_m", r.length_m)?)?,
        start_m: non_negative("road.start_m", r.start_m.unwrap_or(10.0))?,
    })
}

/// The pulse ends on the road of duration `d` at the lowest speed.
fn fits(p: &Pulse, d: f64, min_speed_m_s: f64) -> Result<(), Invalid> {
    let road_m = min_speed_m_s * d;
    if p.start_m + p.length_m > road_m {
        return Err(Invalid::new(
            "road.length_m",
            format!(
                "the pulse ends at {} m, beyond the road's end at the lowest speed ({:.1} m = {:.2} m/s × {} s)",
                p.start_m + p.length_m,
                road_m,
                min_speed_m_s,
                d
            ),
        ));
    }
    Ok(())
}

fn train(r: &RawRoad, p: Pulse) -> Result<PulseTrain, Invalid> {
    let spacing = positive("road.spacing_m", need(r, "spacing_m", r.spacing_m)?)?;
    if spacing < p.length_m {
        return Err(Invalid::new(
            "road.spacing_m",
            format!(
                "{spacing} m is shorter than the pulse length {} m: pulses would overlap",
                p.length_m
            ),
        ));
    }
    if r.count == Some(0) {
        return Err(Invalid::new(
            "road.count",
            "0 pulses is not a train: give at least 1 or leave it out",
        ));
    }
    Ok(PulseTrain {
        pulse: p,
        spacing_m: spacing,
        count: r.count,
    })
}
