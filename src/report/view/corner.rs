//! The vehicle's corner as the report states it: its masses and tire, and its elements
//! beyond the paper's model (docs/model.md §8).

use serde::Serialize;

use crate::scenario::{PartSources, Scenario};
use crate::vehicle::corner::{Corner, Stop};
use crate::vehicle::{PerLoad, Suspension, Vehicle};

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
    /// A measured damper's curve, as given (docs/model.md §8.10).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub damper_curve: Option<MeasuredDamper>,
    /// A measured spring's curve, as given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spring_curve: Option<MeasuredSpring>,
    /// Caps of the optional limits, when set.
    pub bump_stop_force_cap_n: Option<f64>,
    pub time_off_ground_cap_s: Option<f64>,
    /// What the frequency-domain values mean on this corner.
    pub frequency_domain: String,
}

/// A measured damper as the report states it: its curve and where it is written, and the
/// equivalent coefficients read at the rating velocity.
#[derive(Debug, Clone, Serialize)]
pub struct MeasuredDamper {
    pub source: String,
    /// `[extension velocity m/s, force N]`.
    pub force_velocity_n: Vec<[f64; 2]>,
    pub rating_velocity_m_s: f64,
    /// `F(+v_r)/v_r`, `|F(−v_r)|/v_r`, N·s/mm, and their ratio.
    pub tension_ns_per_mm: f64,
    pub compression_ns_per_mm: f64,
    pub ratio: f64,
}

impl MeasuredDamper {
    /// The curve in words: where it is written, its points, its rating-point coefficients.
    pub fn describe(&self) -> String {
        format!(
            "{} ({} points), at {} m/s: c_t {:.2} N·s/mm, c_c {:.2} N·s/mm, ratio {:.3}",
            self.source,
            self.force_velocity_n.len(),
            self.rating_velocity_m_s,
            self.tension_ns_per_mm,
            self.compression_ns_per_mm,
            self.ratio
        )
    }

    /// The corner's measured damper, if it has one, written at `sources`.
    pub fn of(c: &Corner, sources: &PartSources) -> Option<Self> {
        c.damper_table.map(|t| MeasuredDamper {
            source: sources.damper.clone().unwrap_or_default(),
            force_velocity_n: t.curve.table().to_vec(),
            rating_velocity_m_s: t.rating_velocity_m_s,
            tension_ns_per_mm: t.tension_coefficient() / 1e3,
            compression_ns_per_mm: t.compression_coefficient() / 1e3,
            ratio: t.tension_coefficient() / t.compression_coefficient(),
        })
    }
}

impl MeasuredSpring {
    /// The curve in words: where it is written, its points, its nominal rate and rest.
    pub fn describe(&self) -> String {
        format!(
            "{} ({} points), nominal rate {:.1} N/mm (its tangent at the full-load static deflection {:.1} mm)",
            self.source,
            self.force_deflection_n.len(),
            self.nominal_rate_n_per_mm,
            self.static_deflection_full_mm
        )
    }

    /// The corner's measured spring, if it has one, written at `sources`, its nominal rest
    /// under `sprung_full_kg`.
    pub fn of(c: &Corner, sources: &PartSources, sprung_full_kg: f64) -> Option<Self> {
        c.spring_table.map(|t| MeasuredSpring {
            source: sources.spring.clone().unwrap_or_default(),
            force_deflection_n: t.curve.table().iter().map(|p| [p[0] * 1e3, p[1]]).collect(),
            nominal_rate_n_per_mm: t.nominal_rate_n_per_m / 1e3,
            static_deflection_full_mm: t
                .static_deflection_m(t.nominal_rate_n_per_m, sprung_full_kg)
                * 1e3,
        })
    }
}

/// A measured spring as the report states it: its curve, where it is written, and its
/// nominal rate (the tangent at its full-load static deflection, scale 1).
#[derive(Debug, Clone, Serialize)]
pub struct MeasuredSpring {
    pub source: String,
    /// `[compression mm, force N]`.
    pub force_deflection_n: Vec<[f64; 2]>,
    pub nominal_rate_n_per_mm: f64,
    pub static_deflection_full_mm: f64,
}

/// A design's measured parts as the engineer orders them (docs/model.md §8.10).
#[derive(Debug, Clone, Serialize)]
pub struct AsOrdered {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub damper: Option<DamperOrder>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spring: Option<SpringOrder>,
}

/// The measured damper curve scaled: as a whole (the geometric mean of the two sides'
/// scales), and each side, with the equivalent coefficients at the rating velocity.
#[derive(Debug, Clone, Serialize)]
pub struct DamperOrder {
    pub scale: f64,
    pub rebound_scale: f64,
    pub compression_scale: f64,
    pub rating_velocity_m_s: f64,
    pub tension_ns_per_mm: f64,
    pub compression_ns_per_mm: f64,
    pub ratio: f64,
}

/// The measured spring's force scaled, with its tangent rate and deflection at rest under
/// full load.
#[derive(Debug, Clone, Serialize)]
pub struct SpringOrder {
    pub scale: f64,
    pub tangent_rate_full_n_per_mm: f64,
    pub static_deflection_full_mm: f64,
}

impl AsOrdered {
    /// The design `d` of the corner of `v`, where it has a measured part.
    pub fn of(v: &Vehicle, d: &Suspension) -> Option<Self> {
        let c = &v.corner;
        if c.damper_table.is_none() && c.spring_table.is_none() {
            return None;
        }
        let full = v.sprung_mass_full_kg;
        Some(Self {
            damper: c.damper_table.map(|t| {
                let (ct, cc) = (d.tension_damping_ns_per_m, d.compression_damping_ns_per_m);
                let (rt, rc) = (
                    ct / t.tension_coefficient(),
                    cc / t.compression_coefficient(),
                );
                DamperOrder {
                    scale: (rt * rc).sqrt(),
                    rebound_scale: rt,
                    compression_scale: rc,
                    rating_velocity_m_s: t.rating_velocity_m_s,
                    tension_ns_per_mm: ct / 1e3,
                    compression_ns_per_mm: cc / 1e3,
                    ratio: d.ratio(),
                }
            }),
            spring: c.spring_table.map(|t| SpringOrder {
                scale: t.scale(d.stiffness_n_per_m),
                tangent_rate_full_n_per_mm: t.tangent_rate(d.stiffness_n_per_m, full) / 1e3,
                static_deflection_full_mm: t.static_deflection_m(d.stiffness_n_per_m, full) * 1e3,
            }),
        })
    }

    /// The order in words.
    pub fn line(&self) -> String {
        let mut parts = Vec::new();
        if let Some(d) = &self.damper {
            parts.push(format!(
                "damper: the measured curve × {:.3} (rebound × {:.3}, compression × {:.3}), c_t {:.2} and c_c {:.2} N·s/mm at {} m/s, ratio {:.3}",
                d.scale,
                d.rebound_scale,
                d.compression_scale,
                d.tension_ns_per_mm,
                d.compression_ns_per_mm,
                d.rating_velocity_m_s,
                d.ratio
            ));
        }
        if let Some(s) = &self.spring {
            parts.push(format!(
                "spring: the measured force × {:.3}, tangent rate {:.1} N/mm at its full-load static deflection {:.1} mm",
                s.scale, s.tangent_rate_full_n_per_mm, s.static_deflection_full_mm
            ));
        }
        parts.join("; ")
    }
}

/// The `[design]` table that runs a corner's design alone (`k` N/mm, `ct`, `cc` N·s/mm), in
/// TOML lines under `section` (`design`, `design.front`, …), every number as the report
/// holds it, in its shortest exact form (the scenario's units: a run of it may differ in the
/// last bits, from the conversion to SI): a measured part's scales in place of its
/// coefficients, which `[design]` refuses.
pub fn design_toml(
    section: &str,
    k: f64,
    ct: f64,
    cc: f64,
    ordered: Option<&AsOrdered>,
) -> Vec<String> {
    let mut lines = vec![format!("[{section}]")];
    match ordered.and_then(|o| o.spring.as_ref()) {
        Some(s) => lines.push(format!("spring_scale = {:?}", s.scale)),
        None => lines.push(format!("stiffness_n_per_mm = {k:?}")),
    }
    match ordered.and_then(|o| o.damper.as_ref()) {
        Some(d) => {
            lines.push(format!("damper_rebound_scale = {:?}", d.rebound_scale));
            lines.push(format!(
                "damper_compression_scale = {:?}",
                d.compression_scale
            ));
        }
        None => {
            lines.push(format!("tension_damping_ns_per_mm = {ct:?}"));
            lines.push(format!("compression_damping_ns_per_mm = {cc:?}"));
        }
    }
    lines
}

/// The sentence before [`design_toml`]'s lines in a report.
pub const RUN_ALONE: &str = "to run this design alone, give it in place of [initial], [matching] and [map] (and without [limits] relative_damage, which compares with the initial selection); it agrees with this run to the last bits of the unit conversions:";

/// The statement on the frequency domain of a corner with elements.
pub const FREQUENCY_DOMAIN_NOTE: &str = "partial and modal frequencies, damping ratios, the Lyapunov estimate and the transmissibility are the linearisation about static equilibrium (stops out of contact, tire on the ground, damper below its knee); with a levelled spring each load has its own stiffness";

/// What the frequency domain takes of measured parts.
pub const MEASURED_FREQUENCY_NOTE: &str = "a measured spring enters as its tangent rate at each load's own static deflection, a measured damper as its slope at zero velocity (the mean of rebound's and compression's), not its rating-point coefficients";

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
            _ if self.damper_curve.is_some() => "measured (below)".into(),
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
        if let Some(d) = &self.damper_curve {
            l.push(("measured damper", d.describe()));
        }
        if let Some(s) = &self.spring_curve {
            l.push(("measured spring", s.describe()));
        }
        l.push(("frequency domain", self.frequency_domain.clone()));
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
        spring: match c.spring_table {
            Some(_) => "measured",
            None => c.spring.as_str(),
        },
        damper_curve: MeasuredDamper::of(c, &scenario.part_sources),
        spring_curve: MeasuredSpring::of(
            c,
            &scenario.part_sources,
            scenario.vehicle.sprung_mass_full_kg,
        ),
        bump_stop_force_cap_n: scenario.bump_stop_force_cap,
        time_off_ground_cap_s: scenario.time_off_ground_cap,
        frequency_domain: if c.damper_table.is_some() || c.spring_table.is_some() {
            format!("{FREQUENCY_DOMAIN_NOTE}; {MEASURED_FREQUENCY_NOTE}")
        } else {
            FREQUENCY_DOMAIN_NOTE.to_owned()
        },
    })
}
