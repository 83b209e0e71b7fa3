//! `[vehicle]`: the quarter car's masses and tire; `[initial]`: the frequency-domain
//! selection `k0`, `c0` it gives (docs/model.md §2.3).

use super::Invalid;
use super::numbers::{damping_ratio, initial_frequency, non_negative, per_mm, positive};
use crate::scenario::Initial;
use crate::scenario::raw::{RawInitial, RawVehicle};
use crate::vehicle::corner::Corner;
use crate::vehicle::{Vehicle, initial_selection};

/// The vehicle in SI units, its corner the paper's linear one (the corner's elements are
/// checked against the plan in [`super::corner`]).
pub fn vehicle(v: &RawVehicle) -> Result<Vehicle, Invalid> {
    if v.layout == Some(crate::scenario::two_axle::raw::RawLayout::TwoAxle) {
        return Err(Invalid::new(
            "vehicle.layout",
            "a two-axle vehicle is read by its own keys (docs/model.md §10)",
        ));
    }
    let vehicle = Vehicle {
        sprung_mass_empty_kg: positive("vehicle.sprung_mass_empty_kg", v.sprung_mass_empty_kg)?,
        sprung_mass_full_kg: positive("vehicle.sprung_mass_full_kg", v.sprung_mass_full_kg)?,
        unsprung_mass_kg: positive("vehicle.unsprung_mass_kg", v.unsprung_mass_kg)?,
        tire_stiffness_n_per_m: per_mm(
            "vehicle.tire_stiffness_n_per_mm",
            positive("vehicle.tire_stiffness_n_per_mm", v.tire_stiffness_n_per_mm)?,
        )?,
        tire_damping_ns_per_m: per_mm(
            "vehicle.tire_damping_ns_per_mm",
            non_negative("vehicle.tire_damping_ns_per_mm", v.tire_damping_ns_per_mm)?,
        )?,
        corner: Corner::default(),
    };
    if vehicle.sprung_mass_full_kg < vehicle.sprung_mass_empty_kg {
        return Err(Invalid::new(
            "vehicle.sprung_mass_full_kg",
            format!(
                "{} kg is below sprung_mass_empty_kg = {} kg",
                v.sprung_mass_full_kg, v.sprung_mass_empty_kg
            ),
        ));
    }
    Ok(vehicle)
}

/// The initial selection from the full-load frequency and damping ratio.
pub fn initial(raw: &RawInitial, vehicle: &Vehicle) -> Result<Initial, Invalid> {
    let f = initial_frequency("initial.full_load_frequency_hz", raw.full_load_frequency_hz)?;
    let zeta = damping_ratio("initial.damping_ratio", raw.damping_ratio)?;
    let (k0, c0) = initial_selection(vehicle.sprung_mass_full_kg, f, zeta);
    if !(k0.is_finite() && k0 > 0.0 && c0.is_finite() && c0 > 0.0) {
        return Err(Invalid::new(
            "initial.full_load_frequency_hz",
            format!(
                "the initial selection is out of range: k0 = {k0} N/m, c0 = {c0} N·s/m from {f} Hz, damping ratio {zeta} and {} kg",
                vehicle.sprung_mass_full_kg
            ),
        ));
    }
    Ok(Initial::of(f, zeta, k0, c0))
}
