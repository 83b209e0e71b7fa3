//! `[matching]` and `[design]`: the stages of the plan (docs/model.md §5), the weights of the
//! objective and the share of seeds a feasible point needs (§9.2).

use super::Invalid;
use super::numbers::{Num, finite, grid, non_negative, per_mm, positive};
use super::parts::Measured;
use crate::scenario::Plan;
use crate::scenario::raw::{RawDesign, RawMatching, RawScenario, RawWeights};
use crate::vehicle::Suspension;

/// The plan and its feasible share: three stages (`[matching]`), one design (`[design]`),
/// or none (`[map]` alone). [`super::map::map`] has checked `[map]` against the others.
pub fn plan(raw: &RawScenario, measured: &Measured) -> Result<(Plan, f64), Invalid> {
    let feasible_share = match (&raw.matching, &raw.map) {
        (Some(m), _) => share("matching.feasible_share", m.feasible_share)?,
        (None, Some(m)) => share("map.feasible_share", m.feasible_share)?,
        (None, None) => 1.0,
    };
    let plan = match (&raw.matching, &raw.design) {
        (Some(_), Some(_)) => {
            return Err(Invalid::new(
                "design",
                "give [matching] or [design], not both",
            ));
        }
        (None, None) => match &raw.map {
            Some(m) => Plan::MapOnly {
                weights: weights("map", &m.weights.clone().unwrap_or_default())?,
            },
            None => {
                return Err(Invalid::new(
                    "matching",
                    "missing: give [matching] (the three-stage sweep), [design] (one design) or [map] (a design-space map)",
                ));
            }
        },
        (Some(m), None) => matching(m)?,
        (None, Some(d)) => Plan::Design(design(d, measured)?),
    };
    Ok((plan, feasible_share))
}

fn matching(m: &RawMatching) -> Result<Plan, Invalid> {
    let weights = weights("matching", &m.weights)?;
    let ratios = grid("matching.ratios", &m.ratios)?;
    Ok(Plan::Matching {
        stiffness_coefficients: grid("matching.stiffness_coefficients", &m.stiffness_coefficients)?,
        damping_coefficients: grid("matching.damping_coefficients", &m.damping_coefficients)?,
        ratios,
        weights,
    })
}

fn design(d: &RawDesign, measured: &Measured) -> Result<Suspension, Invalid> {
    design_at("design", d, measured)
}

/// A design under `key` (`design`, or `design.front` on a two-axle vehicle): the
/// coefficients, or for a measured part its scale (default 1, the part as measured), the
/// coefficients then refused.
pub fn design_at(key: &str, d: &RawDesign, measured: &Measured) -> Result<Suspension, Invalid> {
    let given = |name: &str, v: Option<f64>, part: &str, scale: &str| -> Result<(), Invalid> {
        match v {
            Some(v) => Err(Invalid::new(
                format!("{key}.{name}"),
                format!(
                    "{} is not allowed: the {part} is measured (its curve is the part); give {key}.{scale} (default 1, as measured)",
                    Num(v)
                ),
            )),
            None => Ok(()),
        }
    };
    let required = |name: &str, v: Option<f64>| -> Result<f64, Invalid> {
        v.ok_or_else(|| Invalid::new(format!("{key}.{name}"), "missing"))
    };
    let scale = |name: &str, v: Option<f64>, part: Option<&str>| -> Result<f64, Invalid> {
        match (v, part) {
            (Some(v), Some(_)) => positive(&format!("{key}.{name}"), v),
            (Some(v), None) => Err(Invalid::new(
                format!("{key}.{name}"),
                format!(
                    "{} scales a measured part, but the scenario gives no curve for it",
                    Num(v)
                ),
            )),
            (None, _) => Ok(1.0),
        }
    };
    let spring_scale = scale(
        "spring_scale",
        d.spring_scale,
        measured.spring.map(|_| "spring"),
    )?;
    let damper = measured.damper.map(|_| "damper");
    let damper_scale = scale("damper_scale", d.damper_scale, damper)?;
    let rebound = scale("damper_rebound_scale", d.damper_rebound_scale, damper)?;
    let compression = scale(
        "damper_compression_scale",
        d.damper_compression_scale,
        damper,
    )?;
    // One scale for the whole curve, or one per side: both sides' together, as a row of
    // indexes.parquet orders a design that the ratio stage split.
    if let Some(v) = d.damper_scale
        && (d.damper_rebound_scale.is_some() || d.damper_compression_scale.is_some())
    {
        return Err(Invalid::new(
            format!("{key}.damper_scale"),
            format!(
                "{} is not allowed with a side's scale ({key}.damper_rebound_scale, {key}.damper_compression_scale): give the whole curve's scale or both sides', not both",
                Num(v)
            ),
        ));
    }
    let sides = match (d.damper_rebound_scale, d.damper_compression_scale) {
        (None, None) => None,
        (Some(_), Some(_)) => Some((rebound, compression)),
        (Some(v), None) | (None, Some(v)) => {
            let (given, other) = if d.damper_rebound_scale.is_some() {
                ("damper_rebound_scale", "damper_compression_scale")
            } else {
                ("damper_compression_scale", "damper_rebound_scale")
            };
            return Err(Invalid::new(
                format!("{key}.{other}"),
                format!(
                    "missing: {key}.{given} = {} scales one side of the damper; give both sides' scales, or {key}.damper_scale for the whole curve",
                    Num(v)
                ),
            ));
        }
    };
    let (rebound, compression) = sides.unwrap_or((damper_scale, damper_scale));
    let stiffness_n_per_m = match &measured.spring {
        Some(t) => {
            given(
                "stiffness_n_per_mm",
                d.stiffness_n_per_mm,
                "spring",
                "spring_scale",
            )?;
            t.nominal_rate_n_per_m * spring_scale
        }
        None => {
            let k = required("stiffness_n_per_mm", d.stiffness_n_per_mm)?;
            per_mm(
                &format!("{key}.stiffness_n_per_mm"),
                positive(&format!("{key}.stiffness_n_per_mm"), k)?,
            )?
        }
    };
    let (tension_damping_ns_per_m, compression_damping_ns_per_m) = match &measured.damper {
        Some(t) => {
            for (name, v) in [
                ("tension_damping_ns_per_mm", d.tension_damping_ns_per_mm),
                (
                    "compression_damping_ns_per_mm",
                    d.compression_damping_ns_per_mm,
                ),
            ] {
                given(name, v, "damper", "damper_scale")?;
            }
            (
                t.tension_coefficient() * rebound,
                t.compression_coefficient() * compression,
            )
        }
        None => {
            let c = |name: &str, v: Option<f64>| -> Result<f64, Invalid> {
                let k = format!("{key}.{name}");
                per_mm(&k, non_negative(&k, required(name, v)?)?)
            };
            (
                c("tension_damping_ns_per_mm", d.tension_damping_ns_per_mm)?,
                c(
                    "compression_damping_ns_per_mm",
                    d.compression_damping_ns_per_mm,
                )?,
            )
        }
    };
    Ok(Suspension {
        stiffness_n_per_m,
        tension_damping_ns_per_m,
        compression_damping_ns_per_m,
    })
}

/// The weights of the normalised Index1–3 given in `section`: >= 0, not all 0.
pub(super) fn weights(section: &str, w: &RawWeights) -> Result<[f64; 3], Invalid> {
    let weights = [
        non_negative(&format!("{section}.weights.index1"), w.index1)?,
        non_negative(&format!("{section}.weights.index2"), w.index2)?,
        non_negative(&format!("{section}.weights.index3"), w.index3)?,
    ];
    if weights.iter().sum::<f64>() <= 0.0 {
        return Err(Invalid::new(
            format!("{section}.weights"),
            "all weights are 0: at least one must be > 0",
        ));
    }
    Ok(weights)
}

/// The share of seeds that must meet the limits, > 0 and <= 1 (default 1).
pub(super) fn share(key: &str, v: Option<f64>) -> Result<f64, Invalid> {
    let Some(v) = v else { return Ok(1.0) };
    finite(key, v)?;
    if v > 0.0 && v <= 1.0 {
        Ok(v)
    } else {
        Err(Invalid::new(
            key,
            format!(
                "{} is not allowed: the share of seeds that must meet the limits is > 0 and <= 1",
                Num(v)
            ),
        ))
    }
}
