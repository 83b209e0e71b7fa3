//! `[limits]`: the travel to the bump stop and the optional caps (docs/model.md §4.3, §8.7).

use super::Invalid;
use super::numbers::{Num, in_m, positive};
use crate::scenario::raw::RawLimits;

/// The limits in SI units.
pub struct Limits {
    pub travel_limit_m: f64,
    pub tire_load_cap: Option<f64>,
    pub bump_stop_force_cap: Option<f64>,
    pub time_off_ground_cap: Option<f64>,
    pub relative_damage_cap: Option<f64>,
}

/// `has_bump_stop`: the scenario has a `[bump_stop]` (a cap on its force needs one).
pub fn limits(raw: &RawLimits, has_bump_stop: bool) -> Result<Limits, Invalid> {
    let travel_limit_m = in_m(
        "limits.travel_mm",
        positive("limits.travel_mm", raw.travel_mm)?,
    )?;
    let cap = |key: &str, v: Option<f64>| v.map(|c| positive(key, c)).transpose();
    let tire_load_cap = cap("limits.tire_load_coefficient", raw.tire_load_coefficient)?;
    let bump_stop_force_cap = cap("limits.bump_stop_force_n", raw.bump_stop_force_n)?;
    if let (Some(c), false) = (bump_stop_force_cap, has_bump_stop) {
        return Err(Invalid::new(
            "limits.bump_stop_force_n",
            format!(
                "{} N caps a bump-stop force, but the scenario has no [bump_stop]",
                Num(c)
            ),
        ));
    }
    let time_off_ground_cap = cap("limits.time_off_ground_s", raw.time_off_ground_s)?;
    let relative_damage_cap = cap("limits.relative_damage", raw.relative_damage)?;
    Ok(Limits {
        travel_limit_m,
        tire_load_cap,
        bump_stop_force_cap,
        time_off_ground_cap,
        relative_damage_cap,
    })
}
