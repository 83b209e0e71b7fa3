//! `[damage]`: the forces whose rainflow cycles are counted and the S–N slope
//! (docs/model.md §11).

use super::Invalid;
use super::numbers::{Num, non_negative, positive};
use crate::damage::Signal;
use crate::scenario::Damage;
use crate::scenario::raw::RawDamage;

/// The forces `[damage]` can count, as the file names them.
const SIGNALS: [&str; 2] = [Signal::SuspensionForce.as_str(), Signal::TireForce.as_str()];

/// Largest S–N slope: beyond it one cycle's weight overflows long before it means anything.
const MAX_EXPONENT: f64 = 20.0;

/// `n_speeds`: the number of `run.speeds_kmh`, one share each.
pub fn damage(raw: &RawDamage, n_speeds: usize) -> Result<Damage, Invalid> {
    let exponent = positive("damage.exponent", raw.exponent)?;
    if exponent > MAX_EXPONENT {
        return Err(Invalid::new(
            "damage.exponent",
            format!(
                "{} is not allowed: an S–N slope is at most {MAX_EXPONENT}",
                Num(exponent)
            ),
        ));
    }
    let (mut suspension_force, mut tire_force) = (raw.signals.is_none(), raw.signals.is_none());
    if let Some(list) = &raw.signals {
        if list.is_empty() {
            return Err(Invalid::new(
                "damage.signals",
                format!(
                    "[] counts nothing: give one or both of {SIGNALS:?}, or leave it out for both"
                ),
            ));
        }
        for (i, name) in list.iter().enumerate() {
            let key = format!("damage.signals[{i}]");
            let on = match Signal::parse(name) {
                Some(Signal::SuspensionForce) => &mut suspension_force,
                Some(Signal::TireForce) => &mut tire_force,
                None => {
                    return Err(Invalid::new(
                        key,
                        format!("{name:?} is not a signal: give one of {SIGNALS:?}"),
                    ));
                }
            };
            if *on {
                return Err(Invalid::new(key, format!("{name:?} is given twice")));
            }
            *on = true;
        }
    }
    let speed_shares = raw
        .speed_shares
        .as_ref()
        .map(|s| speed_shares(s, n_speeds))
        .transpose()?;
    Ok(Damage {
        exponent,
        suspension_force,
        tire_force,
        speed_shares,
    })
}

/// How far the shares' sum may be from 1: shares written to a few decimals still pass.
const SHARE_SUM_TOLERANCE: f64 = 1e-6;

fn speed_shares(shares: &[f64], n_speeds: usize) -> Result<Vec<f64>, Invalid> {
    for (i, &w) in shares.iter().enumerate() {
        non_negative(&format!("damage.speed_shares[{i}]"), w)?;
    }
    if shares.len() != n_speeds {
        return Err(Invalid::new(
            "damage.speed_shares",
            format!(
                "{} shares for {n_speeds} speeds: give one share per speed of run.speeds_kmh, in its order",
                shares.len()
            ),
        ));
    }
    let sum: f64 = shares.iter().sum();
    if (sum - 1.0).abs() > SHARE_SUM_TOLERANCE {
        return Err(Invalid::new(
            "damage.speed_shares",
            format!(
                "the shares sum to {}: they are shares of the distance and must sum to 1",
                Num(sum)
            ),
        ));
    }
    Ok(shares.to_vec())
}

/// `limits.relative_damage`, where given, needs `[damage]` and an initial selection to
/// compare with (`design_alone`: the plan is one design).
pub fn relative_cap(
    cap: Option<f64>,
    damage: Option<&Damage>,
    design_alone: bool,
) -> Result<(), Invalid> {
    let Some(c) = cap else {
        return Ok(());
    };
    if damage.is_none() {
        return Err(Invalid::new(
            "limits.relative_damage",
            format!(
                "{} caps the pseudo-damage against the initial selection's, but the scenario counts none: add [damage]",
                Num(c)
            ),
        ));
    }
    if design_alone {
        return Err(Invalid::new(
            "limits.relative_damage",
            "a [design] alone has no initial selection to compare with: give [matching] or [map], or leave the cap out and read the design's damage per km",
        ));
    }
    Ok(())
}
