//! The corner's elements (docs/model.md §8): `[tire]`, `[bump_stop]`, `[rebound_stop]`,
//! `[damper]` and `[spring]`, each checked against the vehicle and the plan.

use super::Invalid;
use super::numbers::{Num, finite, non_negative, positive};
use super::parts::Measured;
use crate::scenario::raw::{RawDamper, RawScenario, RawSpring, RawSpringKind, RawStop, RawTire};
use crate::vehicle::corner::{BlowOff, Corner, MAX_STOP_POINTS, SpringKind, Stop};
use crate::vehicle::{G, Vehicle};

/// The sections that describe a corner's elements, as written.
pub struct CornerSections<'a> {
    pub tire: Option<&'a RawTire>,
    pub bump_stop: Option<&'a RawStop>,
    pub rebound_stop: Option<&'a RawStop>,
    pub damper: Option<&'a RawDamper>,
    pub spring: Option<&'a RawSpring>,
}

/// The quarter car's corner sections.
pub fn sections(raw: &RawScenario) -> CornerSections<'_> {
    CornerSections {
        tire: raw.tire.as_ref(),
        bump_stop: raw.bump_stop.as_ref(),
        rebound_stop: raw.rebound_stop.as_ref(),
        damper: raw.damper.as_ref(),
        spring: raw.spring.as_ref(),
    }
}

/// The quarter car's corner; `k_min` is the plan's softest spring, N/m (a bump stop must not
/// carry the load at rest with it).
pub fn corner(
    raw: &RawScenario,
    vehicle: &Vehicle,
    k_min: f64,
    measured: &Measured,
) -> Result<Corner, Invalid> {
    corner_of(
        "",
        &sections(raw),
        vehicle.sprung_mass_full_kg,
        k_min,
        measured,
    )
}

/// A corner from its sections, their keys under `prefix` (`""`, or `axle.rear.` on a
/// two-axle vehicle); `sprung_full_kg` is the corner's sprung mass at full load and `k_min`
/// the softest spring it is run with, N/m.
pub fn corner_of(
    prefix: &str,
    raw: &CornerSections,
    sprung_full_kg: f64,
    k_min: f64,
    measured: &Measured,
) -> Result<Corner, Invalid> {
    let spring = match raw.spring.and_then(|s| s.kind) {
        None | Some(RawSpringKind::Linear) => SpringKind::Linear,
        Some(RawSpringKind::Levelled) => SpringKind::Levelled,
    };
    // The softest spring of the plan sags most at full load.
    let static_full = match &measured.spring {
        Some(t) => t.static_deflection_m(k_min, sprung_full_kg),
        None => sprung_full_kg * G / k_min,
    };
    let bump_stop = raw
        .bump_stop
        .map(|b| {
            stop(&format!("{prefix}bump_stop"), b, static_full, &|mm| {
                format!(
                    "the clearance must exceed the static deflection at full load, {mm:.1} mm (msF·g/ks with the plan's softest spring, {:.1} N/mm): the stop would carry the load at rest",
                    k_min / 1e3
                )
            })
        })
        .transpose()?;
    let rebound_stop = raw
        .rebound_stop
        .map(|r| {
            stop(&format!("{prefix}rebound_stop"), r, 0.0, &|_| {
                "the rebound clearance is counted from the free length and must be >= 0".into()
            })
        })
        .transpose()?;
    // A measured damper is the damper (its knee keys were refused with it).
    let damper = match measured.damper {
        Some(_) => None,
        None => raw.damper.map(|d| damper(prefix, d)).transpose()?,
    };
    Ok(Corner {
        lift_off: raw.tire.is_some_and(|t| t.lift_off),
        bump_stop,
        rebound_stop,
        damper,
        spring,
        damper_table: measured.damper,
        spring_table: measured.spring,
    })
}

/// A stop in section `key`: its clearance beyond `min_clearance_m` (`why` says why, given the
/// minimum in mm), and a force table from `[0, 0]`, both columns increasing.
fn stop(
    key: &str,
    r: &RawStop,
    min_clearance_m: f64,
    why: &dyn Fn(f64) -> String,
) -> Result<Stop, Invalid> {
    let ckey = format!("{key}.clearance_mm");
    let clearance_mm = finite(&ckey, r.clearance_mm)?;
    let beyond = clearance_mm / 1e3 > min_clearance_m;
    // A stop whose minimum is 0 (the rebound stop) may touch at the free length.
    let at_zero = min_clearance_m == 0.0 && clearance_mm == 0.0;
    if !(beyond || at_zero) {
        return Err(Invalid::new(
            ckey,
            format!(
                "{} mm is not allowed: {}",
                Num(clearance_mm),
                why(min_clearance_m * 1e3)
            ),
        ));
    }
    let tkey = format!("{key}.force_n");
    let t = &r.force_n;
    if t.len() < 2 || t.len() > MAX_STOP_POINTS {
        return Err(Invalid::new(
            tkey,
            format!(
                "{} points: a force table needs 2 to {MAX_STOP_POINTS} [penetration mm, force N] points",
                t.len()
            ),
        ));
    }
    let show = |p: &[f64; 2]| format!("[{}, {}]", Num(p[0]), Num(p[1]));
    for (i, p) in t.iter().enumerate() {
        let pkey = format!("{tkey}[{i}]");
        finite(&pkey, p[0])?;
        finite(&pkey, p[1])?;
        if i == 0 && (p[0] != 0.0 || p[1] != 0.0) {
            return Err(Invalid::new(
                pkey,
                format!(
                    "{} is not allowed: the table starts at [0.0, 0.0] (no force before contact)",
                    show(p)
                ),
            ));
        }
        if i > 0 {
            let q = &t[i - 1];
            if !(p[0] > q[0]) {
                return Err(Invalid::new(
                    pkey,
                    format!(
                        "{} is not allowed: penetrations must increase (the point before is {})",
                        show(p),
                        show(q)
                    ),
                ));
            }
            if !(p[1] > q[1]) {
                return Err(Invalid::new(
                    pkey,
                    format!(
                        "{} is not allowed: the force must increase with penetration, the table is not monotonic (the point before is {})",
                        show(p),
                        show(q)
                    ),
                ));
            }
        }
    }
    let si: Vec<[f64; 2]> = t.iter().map(|p| [p[0] / 1e3, p[1]]).collect();
    Ok(Stop::new(clearance_mm / 1e3, &si))
}

/// A blow-off damper: a knee velocity for each direction (its own, or the common one) and
/// the slope after the knee, a fraction of the coefficient.
fn damper(prefix: &str, d: &RawDamper) -> Result<BlowOff, Invalid> {
    if let Some(k) = d.knee_velocity_m_s {
        positive(&format!("{prefix}damper.knee_velocity_m_s"), k)?;
    }
    let knee = |key: &str, own: Option<f64>| -> Result<f64, Invalid> {
        match (own, d.knee_velocity_m_s) {
            (Some(k), _) => positive(&format!("{prefix}damper.{key}"), k),
            (None, Some(k)) => Ok(k),
            (None, None) => Err(Invalid::new(
                format!("{prefix}damper.knee_velocity_m_s"),
                format!("missing: give knee_velocity_m_s, or {key}"),
            )),
        }
    };
    let slope_key = format!("{prefix}damper.slope_after_knee");
    let slope = non_negative(
        &slope_key,
        d.slope_after_knee.ok_or_else(|| {
            Invalid::new(
                &slope_key,
                "missing: a blow-off damper needs its slope after the knee (0 to 1), or give the measured curve (force_velocity_n or file)",
            )
        })?,
    )?;
    if slope > 1.0 {
        return Err(Invalid::new(
            format!("{prefix}damper.slope_after_knee"),
            format!(
                "{} is not allowed: a blow-off damper's slope after the knee is a fraction of the coefficient, 0 to 1",
                Num(slope)
            ),
        ));
    }
    Ok(BlowOff {
        tension_knee_m_s: knee("tension_knee_velocity_m_s", d.tension_knee_velocity_m_s)?,
        compression_knee_m_s: knee(
            "compression_knee_velocity_m_s",
            d.compression_knee_velocity_m_s,
        )?,
        slope_after_knee: slope,
    })
}
