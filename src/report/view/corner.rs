//! The vehicle's corner as the report states it: its masses and tire, and its elements
//! beyond the paper's model (docs/model.md §8).

use serde::Serialize;

use crate::scenario::Scenario;
use crate::vehicle::corner::Stop;
use crate::vehicle::{PerLoad, Vehicle};

/// The parts of the vehicle the design does not change, in the page's units.
#[derive(Debug, Clone)]
pub struct VehicleReport {
    /// Per corner.
    pub sprung_mass_kg: PerLoad<f64>,
    pub unsprung_mass_kg: f64,
    pub tire_stiffness_n_per_mm: f64,
    pub tire_damping_ns_per_mm: f64,
}

impl VehicleReport {
    pub(super) fn of(v: &Vehicle) -> Self {
        Self {
            sprung_mass_kg: PerLoad::from_fn(|l| v.sprung_mass_kg(l)),
            unsprung_mass_kg: v.unsprung_mass_kg,
            tire_stiffness_n_per_mm: v.tire_stiffness_n_per_m / 1e3,
            tire_damping_ns_per_mm: v.tire_damping_ns_per_m / 1e3,
        }
    }
}

/// A stop as the report states it.
#[derive(Debug, Clone, Serialize)]
pub struct StopReport {
    pub clearance_mm: f64,
    /// `[penetration mm, force N]`.
    pub force_n: Vec<[f64; 2]>,
}

/// The corner's elements beyond the paper's model (docs/model.md §8).
#[derive(Debug, Clone, Serialize)]
pub struct CornerReport {
    pub lift_off: bool,
    pub bump_stop: Option<StopReport>,
    pub rebound_stop: Option<StopReport>,
    /// Tension knee, compression knee (m/s), slope after the knee (–).
    pub damper_knees_m_s: Option<[f64; 2]>,
    pub damper_slope_after_knee: Option<f64>,
    pub spring: &'static str,
    /// Caps of the optional limits, when set.
    pub bump_stop_force_cap_n: Option<f64>,
    pub time_off_ground_cap_s: Option<f64>,
    /// What the frequency-domain values mean on this corner.
    pub frequency_domain: &'static str,
}

/// The statement on the frequency domain of a corner with elements.
pub const FREQUENCY_DOMAIN_NOTE: &str = "partial and modal frequencies, damping ratios, the Lyapunov estimate and the transmissibility are the linearisation about static equilibrium (stops out of contact, tire on the ground, damper below its knee); with a levelled spring each load has its own stiffness";

impl CornerReport {
    /// The corner as (label, value) lines, as every renderer shows it.
    pub fn lines(&self) -> Vec<(&'static str, String)> {
        let stop = |s: &Option<StopReport>| {
            s.as_ref().map_or("none".to_string(), |s| {
                let t: Vec<String> = s
                    .force_n
                    .iter()
                    .map(|p| format!("{} mm {} N", p[0], p[1]))
                    .collect();
                format!("clearance {} mm, {}", s.clearance_mm, t.join(", "))
            })
        };
        let damper = match (self.damper_knees_m_s, self.damper_slope_after_knee) {
            (Some(k), Some(s)) => format!(
                "blow-off, knees {} m/s tension, {} m/s compression, slope after the knee {s}",
                k[0], k[1]
            ),
            _ => "linear in each direction".into(),
        };
        let lift_off = if self.lift_off {
            "yes"
        } else {
            "no (linear tire)"
        };
        let mut l = vec![
            ("tire lift-off", lift_off.to_string()),
            ("bump stop", stop(&self.bump_stop)),
            ("rebound stop", stop(&self.rebound_stop)),
            ("damper", damper),
            ("spring", self.spring.to_string()),
        ];
        if let Some(cap) = self.bump_stop_force_cap_n {
            l.push(("limit", format!("peak bump-stop force < {cap} N")));
        }
        if let Some(cap) = self.time_off_ground_cap_s {
            l.push(("limit", format!("time off the ground < {cap} s")));
        }
        l.push(("frequency domain", self.frequency_domain.to_string()));
        l
    }
}

/// The corner's elements, when the scenario has any.
pub(super) fn corner_report(scenario: &Scenario) -> Option<CornerReport> {
    let c = &scenario.vehicle.corner;
    if c.is_paper() {
        return None;
    }
    let stop = |s: &Stop| StopReport {
        clearance_mm: s.clearance_m * 1e3,
        force_n: s.table().iter().map(|p| [p[0] * 1e3, p[1]]).collect(),
    };
    Some(CornerReport {
        lift_off: c.lift_off,
        bump_stop: c.bump_stop.as_ref().map(stop),
        rebound_stop: c.rebound_stop.as_ref().map(stop),
        damper_knees_m_s: c
            .damper
            .map(|d| [d.tension_knee_m_s, d.compression_knee_m_s]),
        damper_slope_after_knee: c.damper.map(|d| d.slope_after_knee),
        spring: c.spring.as_str(),
        bump_stop_force_cap_n: scenario.bump_stop_force_cap,
        time_off_ground_cap_s: scenario.time_off_ground_cap,
        frequency_domain: FREQUENCY_DOMAIN_NOTE,
    })
}
