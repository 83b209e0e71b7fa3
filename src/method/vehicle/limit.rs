//! The requirements a two-axle design is judged by (docs/model.md §10.5): the quarter car's
//! limits on each axle with that axle's travel and the caps, and the seat's a_w.

use super::VehicleCell;
use crate::scenario::two_axle::VehicleScenario;
use crate::vehicle::{Axle, Load};

/// A requirement of the two-axle vehicle: the quarter car's limits per axle, and the seat.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case", tag = "limit", content = "axle")]
pub enum VehicleLimit {
    /// Index4 < 0 on the axle: it must not top out when empty.
    TopOut(Axle),
    /// Index5 > −travel of the axle: it must not reach its bump stop when full.
    BumpStop(Axle),
    /// The axle's Index3 below `limits.tire_load_coefficient`.
    TireLoad(Axle),
    /// The axle's peak bump-stop force, either load, below `limits.bump_stop_force_n`.
    BumpStopForce(Axle),
    /// The axle's time off the ground, either load, below `limits.time_off_ground_s`.
    TimeOffGround(Axle),
    /// The axle's pseudo-damage per km, either load and each force counted, below
    /// `limits.relative_damage` times the initial selection's (docs/model.md §11.3).
    RelativeDamage(Axle),
    /// The seat's a_w, empty and full, below `limits.seat_weighted_rms_m_s2`.
    SeatComfort,
}

impl VehicleLimit {
    /// In words, naming the axle: `Index5 > −travel (bump stop, rear, full)`.
    pub fn describe(self) -> String {
        match self {
            VehicleLimit::TopOut(a) => format!("Index4 < 0 (tops out, {}, empty)", a.as_str()),
            VehicleLimit::BumpStop(a) => {
                format!("Index5 > −travel (bump stop, {}, full)", a.as_str())
            }
            VehicleLimit::TireLoad(a) => format!("Index3 < tire load cap ({})", a.as_str()),
            VehicleLimit::BumpStopForce(a) => {
                format!("peak bump-stop force < cap ({}, either load)", a.as_str())
            }
            VehicleLimit::TimeOffGround(a) => {
                format!("time off the ground < cap ({}, either load)", a.as_str())
            }
            VehicleLimit::RelativeDamage(a) => format!(
                "pseudo-damage per km < cap × the initial selection's ({}, either load, each force)",
                a.as_str()
            ),
            VehicleLimit::SeatComfort => "seat a_w < cap (either load)".into(),
        }
    }

    /// The limits a scenario checks, in margin order.
    pub fn of(s: &VehicleScenario) -> Vec<VehicleLimit> {
        let mut out = Vec::new();
        for a in Axle::ALL {
            out.push(VehicleLimit::TopOut(a));
            out.push(VehicleLimit::BumpStop(a));
            if s.limits.tire_load_cap.is_some() {
                out.push(VehicleLimit::TireLoad(a));
            }
            if s.limits.bump_stop_force_cap.is_some()
                && s.vehicle.axle(a).corner.bump_stop.is_some()
            {
                out.push(VehicleLimit::BumpStopForce(a));
            }
            if s.limits.time_off_ground_cap.is_some() {
                out.push(VehicleLimit::TimeOffGround(a));
            }
            if s.limits.relative_damage_cap.is_some() {
                out.push(VehicleLimit::RelativeDamage(a));
            }
        }
        if s.limits.seat_weighted_rms_m_s2.is_some() {
            out.push(VehicleLimit::SeatComfort);
        }
        out
    }

    /// The normalised margin of a cell (> 0: met).
    pub(super) fn margin(self, s: &VehicleScenario, c: &VehicleCell) -> f64 {
        if c.diverged {
            return f64::NEG_INFINITY;
        }
        let worst = |a: Axle, f: fn(&crate::sim::RunStats) -> f64| {
            let cell = c.axle(a);
            f(&cell.empty).max(f(&cell.full))
        };
        match self {
            VehicleLimit::TopOut(a) => -c.axle(a).indexes.index4 / s.vehicle.axle(a).travel_m,
            VehicleLimit::BumpStop(a) => {
                let t = s.vehicle.axle(a).travel_m;
                (c.axle(a).indexes.index5 + t) / t
            }
            VehicleLimit::TireLoad(a) => {
                let cap = s.limits.tire_load_cap.unwrap_or(f64::INFINITY);
                (cap - c.axle(a).indexes.index3) / cap
            }
            VehicleLimit::BumpStopForce(a) => {
                let cap = s.limits.bump_stop_force_cap.unwrap_or(f64::INFINITY);
                (cap - worst(a, |r| r.peak_bump_stop_force_n.unwrap_or(0.0))) / cap
            }
            VehicleLimit::TimeOffGround(a) => {
                let cap = s.limits.time_off_ground_cap.unwrap_or(f64::INFINITY);
                (cap - worst(a, |r| r.time_off_ground_s)) / cap
            }
            VehicleLimit::RelativeDamage(a) => {
                let cap = s.limits.relative_damage_cap.unwrap_or(f64::INFINITY);
                // No ratio known (a shard's rows before the merge): nothing to cap.
                c.axle(a)
                    .worst_relative_damage()
                    .map_or(f64::INFINITY, |worst| (cap - worst) / cap)
            }
            VehicleLimit::SeatComfort => {
                let cap = s.limits.seat_weighted_rms_m_s2.unwrap_or(f64::INFINITY);
                let aw = Load::BOTH.map(|l| c.stats[l].seat.map_or(0.0, |x| x.weighted_rms_m_s2));
                (cap - aw[0].max(aw[1])) / cap
            }
        }
    }
}
