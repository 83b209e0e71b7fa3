//! One cell (speed and seed) of a stage's chosen point, as the report gives it.

use crate::method::indexes::engineering_units;
use crate::method::outcome::Cell;
use crate::sim::RunStats;
use crate::sim::comfort::comfort_band;
use crate::vehicle::{Load, PerLoad};

/// The values that come in pairs are one [`PerLoad`] each; the JSON keeps the flat keys of
/// earlier versions (`weighted_rms_empty_m_s2`, …), see [`crate::report::json`].
#[derive(Debug, Clone)]
pub struct ChosenCell {
    pub speed_kmh: f64,
    pub seed: u64,
    /// Index1–7 in table units (None: the cell diverged).
    pub indexes: [Option<f64>; 7],
    pub feasible: bool,
    /// ISO 2631-1 Wk-weighted RMS acceleration and its comfort band.
    pub weighted_rms_m_s2: PerLoad<Option<f64>>,
    pub comfort: PerLoad<Option<&'static str>>,
    pub peak_tire_load_coefficient_empty: Option<f64>,
    /// The full load's only when the scenario's corner can lift off (docs/model.md §8).
    pub time_off_ground_s: PerLoad<Option<f64>>,
    /// The corner's elements (docs/model.md §8): present only when the scenario has them.
    pub bump_stop_contact_s: PerLoad<Option<f64>>,
    pub peak_bump_stop_force_n: PerLoad<Option<f64>>,
    pub rebound_stop_contact_s: PerLoad<Option<f64>>,
    pub peak_rebound_stop_force_n: PerLoad<Option<f64>>,
    pub peak_tire_force_n: PerLoad<Option<f64>>,
    /// `[damage]` (docs/model.md §11): pseudo-damage per km of each force counted.
    pub suspension_damage_per_km: PerLoad<Option<f64>>,
    pub tire_damage_per_km: PerLoad<Option<f64>>,
    /// Each over the initial selection's at this speed and seed, or with `speed_shares` the
    /// share-weighted damage's (docs/model.md §11.3).
    pub suspension_damage_ratio: PerLoad<Option<f64>>,
    pub tire_damage_ratio: PerLoad<Option<f64>>,
    /// With `speed_shares`: the point's share-weighted damage per km over the speeds.
    pub suspension_damage_duty_per_km: PerLoad<Option<f64>>,
    pub tire_damage_duty_per_km: PerLoad<Option<f64>>,
}

impl ChosenCell {
    /// The cell as the report gives it; a diverged cell has no values (`paper`: the
    /// scenario's corner is the paper's, without elements).
    pub(super) fn of(c: &Cell, paper: bool) -> Self {
        let kept = !c.diverged;
        let per_load =
            |f: fn(&RunStats) -> Option<f64>| PerLoad::from_fn(|l| f(c.stats(l)).filter(|_| kept));
        let mut time_off_ground_s = per_load(|s| Some(s.time_off_ground_s));
        if paper {
            time_off_ground_s.full = None;
        }
        let weighted_rms_m_s2 = per_load(|s| Some(s.weighted_rms_m_s2));
        Self {
            speed_kmh: c.speed_kmh,
            seed: c.seed,
            indexes: engineering_units(&c.indexes).map(|x| kept.then_some(x)),
            feasible: c.feasible,
            comfort: weighted_rms_m_s2.map(|v| v.map(comfort_band)),
            weighted_rms_m_s2,
            peak_tire_load_coefficient_empty: kept
                .then_some(c.stats(Load::Empty).peak_tire_load_coefficient),
            time_off_ground_s,
            bump_stop_contact_s: per_load(|s| s.bump_stop_contact_s),
            peak_bump_stop_force_n: per_load(|s| s.peak_bump_stop_force_n),
            rebound_stop_contact_s: per_load(|s| s.rebound_stop_contact_s),
            peak_rebound_stop_force_n: per_load(|s| s.peak_rebound_stop_force_n),
            peak_tire_force_n: per_load(|s| s.peak_tire_force_n),
            suspension_damage_per_km: per_load(|s| s.suspension_damage_per_km),
            tire_damage_per_km: per_load(|s| s.tire_damage_per_km),
            suspension_damage_ratio: PerLoad::new(c.relative_damage[0], c.relative_damage[1]),
            tire_damage_ratio: PerLoad::new(c.relative_damage[2], c.relative_damage[3]),
            suspension_damage_duty_per_km: PerLoad::new(
                c.duty_damage_per_km[0],
                c.duty_damage_per_km[1],
            ),
            tire_damage_duty_per_km: PerLoad::new(c.duty_damage_per_km[2], c.duty_damage_per_km[3]),
        }
    }

    /// Index1–7 as the tables print them (4 decimals for the accelerations and Index3, 2 for
    /// the millimetres, [`fixed`](crate::report::fixed)), `null` where a value is missing.
    pub fn index_texts(&self, null: &str) -> [String; 7] {
        std::array::from_fn(|i| {
            self.indexes[i].map_or(null.to_string(), |x| {
                crate::report::fixed(x, if i < 3 { 4 } else { 2 })
            })
        })
    }
}
