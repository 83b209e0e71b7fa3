//! What a two-axle scenario runs (docs/model.md §10.7): `[design.front]`/`[design.rear]`, or
//! `[initial]` with `[matching]` and/or `[map]`; the objective, weights and feasible share;
//! and each axle's span of designs over the whole plan (its softest spring for the bump
//! stop's clearance, its most extreme designs for the step).

use super::Invalid;
use super::extremes::{MapAxis, Span};
use super::numbers::{Num, damping_ratio, grid, initial_frequency, positive};
use super::parts::Measured;
use super::stages::{design_at, share, weights};
use crate::scenario::Initial;
use crate::scenario::Plan;
use crate::scenario::two_axle::raw::{
    RawAxleName, RawObjective, RawVehicleInitial, RawVehicleMap, RawVehicleMatching,
    RawVehicleScenario,
};
use crate::scenario::two_axle::{
    AxleInitial, Objective, VehicleMapSpec, VehicleMatching, VehiclePlan,
};
use crate::vehicle::two_axle::{AxleDesigns, TwoAxle};
use crate::vehicle::{Axle, AxleParam, Param, Suspension, initial_selection};

/// The plan of a two-axle scenario, validated.
pub struct VehiclePlanned {
    pub plan: VehiclePlan,
    /// The design given, else the initial selection (where the stages and a map start).
    pub designs: AxleDesigns,
    pub initial: Option<AxleInitial>,
    pub map: Option<VehicleMapSpec>,
    pub objective: Objective,
    pub weights: [f64; 3],
    pub feasible_share: f64,
}

/// The plan: `[design]`, or `[initial]` with `[matching]`, `[map]` or both.
pub fn plan(
    raw: &RawVehicleScenario,
    vehicle: &TwoAxle,
    measured: &[Measured; 2],
) -> Result<VehiclePlanned, Invalid> {
    let has_seat = vehicle.seat.is_some();
    if let Some(d) = &raw.design {
        let tables = match (&d.front, &d.rear) {
            (Some(_), None) => "[design.front]",
            (None, Some(_)) => "[design.rear]",
            (None, None) => "[design]",
            (Some(_), Some(_)) => "[design.front] and [design.rear]",
        };
        for (key, given) in [
            ("matching", raw.matching.is_some()),
            ("map", raw.map.is_some()),
            ("initial", raw.initial.is_some()),
        ] {
            if given {
                return Err(Invalid::new(
                    key,
                    format!(
                        "[{key}] is not allowed with {tables}: a design is evaluated as given; the stages and a map start from [initial]"
                    ),
                ));
            }
        }
        if d.front.is_none() && d.rear.is_none() {
            return Err(Invalid::new(
                "design",
                "missing: a two-axle design gives [design.front] and [design.rear], per corner, with the quarter car's [design] keys",
            ));
        }
        let axle = |a: Axle, given: &Option<_>| {
            let (key, other) = match a {
                Axle::Front => ("design.front", "design.rear"),
                Axle::Rear => ("design.rear", "design.front"),
            };
            match given {
                Some(d) => design_at(key, d, &measured[a as usize]),
                None => Err(Invalid::new(
                    key,
                    format!(
                        "missing: [{other}] is given without [{key}]; a two-axle design gives both, per corner, with the quarter car's [design] keys"
                    ),
                )),
            }
        };
        return Ok(VehiclePlanned {
            plan: VehiclePlan::Design,
            designs: AxleDesigns {
                front: axle(Axle::Front, &d.front)?,
                rear: axle(Axle::Rear, &d.rear)?,
            },
            initial: None,
            map: None,
            objective: default_objective(has_seat),
            weights: [1.0; 3],
            feasible_share: 1.0,
        });
    }
    if raw.matching.is_none() && raw.map.is_none() {
        return Err(Invalid::new(
            "design",
            "missing: a two-axle scenario gives [design.front] and [design.rear] (one design), or [initial] with [matching] (the stages per axle) or [map]",
        ));
    }
    let Some(ri) = &raw.initial else {
        return Err(Invalid::new(
            "initial",
            "missing: [matching] and [map] start from each axle's initial selection; give [initial] with front_frequency_hz and rear_frequency_hz",
        ));
    };
    let initial = initial(ri, vehicle, measured)?;
    let map = raw.map.as_ref().map(map_spec).transpose()?;
    let (plan, section, objective, w, fs) = match (&raw.matching, &raw.map) {
        (Some(m), map) => {
            if let Some(mp) = map {
                refuse_in_map(mp)?;
            }
            (
                VehiclePlan::Matching(matching(m)?),
                "matching",
                m.objective,
                m.weights.clone(),
                m.feasible_share,
            )
        }
        (None, Some(mp)) => (
            VehiclePlan::MapOnly,
            "map",
            mp.objective,
            mp.weights.clone().unwrap_or_default(),
            mp.feasible_share,
        ),
        (None, None) => unreachable!("checked above"),
    };
    let objective = match objective {
        None => default_objective(has_seat),
        Some(RawObjective::Body) => Objective::Body,
        Some(RawObjective::Seat) if has_seat => Objective::Seat,
        Some(RawObjective::Seat) => {
            return Err(Invalid::new(
                format!("{section}.objective"),
                "\"seat\" counts the seat's a_w, but the scenario has no [seat]: give [seat] or objective = \"body\"",
            ));
        }
    };
    Ok(VehiclePlanned {
        designs: initial.designs(),
        plan,
        initial: Some(initial),
        map,
        objective,
        weights: weights(section, &w)?,
        feasible_share: share(&format!("{section}.feasible_share"), fs)?,
    })
}

fn default_objective(has_seat: bool) -> Objective {
    if has_seat {
        Objective::Seat
    } else {
        Objective::Body
    }
}

/// With `[matching]`, the map takes the stages' objective, weights and share.
fn refuse_in_map(m: &RawVehicleMap) -> Result<(), Invalid> {
    for (key, given) in [
        ("objective", m.objective.is_some()),
        ("weights", m.weights.is_some()),
        ("feasible_share", m.feasible_share.is_some()),
    ] {
        if given {
            return Err(Invalid::new(
                format!("map.{key}"),
                format!(
                    "not allowed here: with [matching] the map takes the stages' {key}; give it in [matching] only"
                ),
            ));
        }
    }
    Ok(())
}

/// Each axle's `k0`, `c0` from its full-load sprung mass per corner (the paper's formulas).
fn initial(
    r: &RawVehicleInitial,
    vehicle: &TwoAxle,
    measured: &[Measured; 2],
) -> Result<AxleInitial, Invalid> {
    if let Some(z) = r.damping_ratio {
        for (key, v) in [
            ("front_damping_ratio", r.front_damping_ratio),
            ("rear_damping_ratio", r.rear_damping_ratio),
        ] {
            if let Some(v) = v {
                return Err(Invalid::new(
                    format!("initial.{key}"),
                    format!(
                        "{} is not allowed with initial.damping_ratio = {}: give one ratio for both axles, or one per axle",
                        Num(v),
                        Num(z)
                    ),
                ));
            }
        }
    }
    // One axle's ratio alone would leave the other at the default without a word.
    if r.damping_ratio.is_none() {
        let one = match (r.front_damping_ratio, r.rear_damping_ratio) {
            (Some(z), None) => Some((Axle::Front, Axle::Rear, z)),
            (None, Some(z)) => Some((Axle::Rear, Axle::Front, z)),
            _ => None,
        };
        if let Some((given, missing, z)) = one {
            let (given, missing) = (given.as_str(), missing.as_str());
            return Err(Invalid::new(
                format!("initial.{missing}_damping_ratio"),
                format!(
                    "missing: with initial.{given}_damping_ratio = {} the {missing} axle needs its own ratio too, or give initial.damping_ratio for both axles",
                    Num(z)
                ),
            ));
        }
    }
    let of = |a: Axle, f: Option<f64>, z: Option<f64>| -> Result<Initial, Invalid> {
        let name = a.as_str();
        let f_key = format!("initial.{name}_frequency_hz");
        let Some(f) = f else {
            return Err(Invalid::new(
                f_key,
                format!(
                    "missing: the {name} axle's target full-load partial frequency per corner, Hz (the paper's trucks: front 1.5–2.1, rear 1.7–2.17)"
                ),
            ));
        };
        let f = initial_frequency(&f_key, f)?;
        let (z_key, z) = match (z, r.damping_ratio) {
            (Some(z), _) => (format!("initial.{name}_damping_ratio"), z),
            (None, Some(z)) => ("initial.damping_ratio".to_owned(), z),
            (None, None) => ("initial.damping_ratio".to_owned(), 0.4136),
        };
        let zeta = damping_ratio(&z_key, z)?;
        let ms = vehicle.corner_vehicle(a).sprung_mass_full_kg;
        let (k0, c0) = initial_selection(ms, f, zeta);
        if !(k0.is_finite() && k0 > 0.0 && c0.is_finite() && c0 > 0.0) {
            return Err(Invalid::new(
                f_key,
                format!(
                    "the initial selection is out of range: k0 = {k0} N/m, c0 = {c0} N·s/m from {f} Hz, damping ratio {zeta} and {ms} kg per corner"
                ),
            ));
        }
        Ok(measured[a as usize].initial(Initial::of(f, zeta, k0, c0)))
    };
    Ok(AxleInitial {
        front: of(Axle::Front, r.front_frequency_hz, r.front_damping_ratio)?,
        rear: of(Axle::Rear, r.rear_frequency_hz, r.rear_damping_ratio)?,
    })
}

fn matching(m: &RawVehicleMatching) -> Result<VehicleMatching, Invalid> {
    let axles = match m.axles.as_deref() {
        None => [Axle::Rear, Axle::Front],
        Some(list) => {
            let named: Vec<Axle> = list
                .iter()
                .map(|a| match a {
                    RawAxleName::Front => Axle::Front,
                    RawAxleName::Rear => Axle::Rear,
                })
                .collect();
            match named.as_slice() {
                [a, b] if a != b => [*a, *b],
                _ => {
                    let written: Vec<&str> = named.iter().map(|a| a.as_str()).collect();
                    return Err(Invalid::new(
                        "matching.axles",
                        format!(
                            "{written:?} is not allowed: name both axles once each, in the order each stage sweeps them: [\"rear\", \"front\"] or [\"front\", \"rear\"]"
                        ),
                    ));
                }
            }
        }
    };
    Ok(VehicleMatching {
        axles,
        stiffness_coefficients: grid("matching.stiffness_coefficients", &m.stiffness_coefficients)?,
        damping_coefficients: grid("matching.damping_coefficients", &m.damping_coefficients)?,
        ratios: grid("matching.ratios", &m.ratios)?,
    })
}

fn map_spec(m: &RawVehicleMap) -> Result<VehicleMapSpec, Invalid> {
    let names: Vec<String> = AxleParam::ALL.iter().map(|p| p.name()).collect();
    let param = |key: &str, s: &str| {
        AxleParam::parse(s).ok_or_else(|| {
            Invalid::new(
                key,
                format!("{s:?} is not a parameter: give one of {}", names.join(", ")),
            )
        })
    };
    let (x, y) = (param("map.x", &m.x)?, param("map.y", &m.y)?);
    if x == y {
        return Err(Invalid::new(
            "map.y",
            format!(
                "{:?} is the parameter along x too: map two different parameters",
                m.y
            ),
        ));
    }
    let given = [
        m.front_stiffness,
        m.front_damping,
        m.front_ratio,
        m.rear_stiffness,
        m.rear_damping,
        m.rear_ratio,
    ];
    let mut fixed = Vec::new();
    for (p, v) in AxleParam::ALL.into_iter().zip(given) {
        let Some(v) = v else { continue };
        let key = format!("map.{}", p.name());
        if p == x || p == y {
            return Err(Invalid::new(
                key,
                format!(
                    "{} = {} is not allowed: it is mapped (along {}); give values only for parameters that are not mapped",
                    p.name(),
                    Num(v),
                    if p == x { "x" } else { "y" }
                ),
            ));
        }
        fixed.push((p, positive(&key, v)?));
    }
    Ok(VehicleMapSpec {
        x,
        y,
        x_coefficients: grid("map.x_coefficients", &m.x_coefficients)?,
        y_coefficients: grid("map.y_coefficients", &m.y_coefficients)?,
        fixed,
    })
}

/// The span of `axle`'s designs over the whole plan.
pub fn axle_span(p: &VehiclePlanned, axle: Axle) -> Span {
    let Some(initial) = p.initial.as_ref().map(|i| *i.get(axle)) else {
        let unused = Initial::of(0.0, 0.0, 0.0, 0.0);
        return Span::of_stages(&Plan::Design(*p.designs.get(axle)), &unused);
    };
    let stages = match &p.plan {
        VehiclePlan::Matching(m) => Plan::Matching {
            stiffness_coefficients: m.stiffness_coefficients.clone(),
            damping_coefficients: m.damping_coefficients.clone(),
            ratios: m.ratios.clone(),
            weights: p.weights,
        },
        _ => Plan::MapOnly { weights: p.weights },
    };
    let span = Span::of_stages(&stages, &initial);
    let Some(m) = &p.map else { return span };
    let axis = |param: Param| {
        let ap = AxleParam::new(axle, param);
        if ap == m.x {
            MapAxis::Spans(&m.x_coefficients)
        } else if ap == m.y {
            MapAxis::Spans(&m.y_coefficients)
        } else if let Some(&(_, v)) = m.fixed.iter().find(|(q, _)| *q == ap) {
            MapAxis::Fixed(v)
        } else {
            MapAxis::Stages
        }
    };
    span.with_map(matches!(p.plan, VehiclePlan::MapOnly), axis, &initial)
}

/// The plan's most extreme designs of both axles (every combination of each axle's two).
pub fn extreme_designs(p: &VehiclePlanned) -> Vec<AxleDesigns> {
    if matches!(p.plan, VehiclePlan::Design) {
        return vec![p.designs];
    }
    let [f, r]: [[Suspension; 2]; 2] = Axle::ALL.map(|a| axle_span(p, a).extremes());
    f.iter()
        .flat_map(|&front| r.iter().map(move |&rear| AxleDesigns { front, rear }))
        .collect()
}
