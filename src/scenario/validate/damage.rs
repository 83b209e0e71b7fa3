//! `[damage]`: the forces whose rainflow cycles are counted and the S–N slope
//! (docs/model.md §11).

use super::Invalid;
use super::numbers::{Num, positive};
use crate::scenario::Damage;
use crate::scenario::raw::RawDamage;

/// The forces `[damage]` can count, as the file names them.
pub const SIGNALS: [&str; 2] = ["suspension_force", "tire_force"];

/// Largest S–N slope: beyond it one cycle's weight overflows long before it means anything.
const MAX_EXPONENT: f64 = 20.0;

pub fn damage(raw: &RawDamage) -> Result<Damage, Invalid> {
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
            let on = match name.as_str() {
                "suspension_force" => &mut suspension_force,
                "tire_force" => &mut tire_force,
                _ => {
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
    Ok(Damage {
        exponent,
        suspension_force,
        tire_force,
    })
}
