//! A two-axle scenario (docs/model.md §10.1) into a typed [`VehicleScenario`]: the vehicle's
//! loads, axles and seat, each axle's elements, the limits and the design of both axles; the
//! road and the run as the quarter car's.

use std::path::Path;

use super::Invalid;
use super::corner::{CornerSections, corner_of};
use super::numbers::{Num, in_m, non_negative, per_mm, positive};
use super::{name, road, run};
use super::{parts, vehicle_plan};
use crate::scenario::RoadFiles;
use crate::scenario::two_axle::raw::{RawAxle, RawAxleLoads, RawLayout, RawVehicleScenario};
use crate::scenario::two_axle::{VehicleLimits, VehicleScenario};
use crate::sim::two_axle::{VehicleRun, check_vehicle};
use crate::units::Speed;
use crate::vehicle::corner::Corner;
use crate::vehicle::two_axle::{AxleCorner, AxleLoads, Seat, TwoAxle};
use crate::vehicle::{Axle, PerLoad};

pub fn validate(
    raw: RawVehicleScenario,
    text: &str,
    path: &Path,
    files: &RoadFiles,
    part_files: &parts::PartFiles,
) -> Result<VehicleScenario, Invalid> {
    let name = name(&raw.name)?;
    if raw.vehicle.layout != RawLayout::TwoAxle {
        return Err(Invalid::new(
            "vehicle.layout",
            "a scenario with [vehicle.empty], [vehicle.full] and [axle.*] is a two-axle vehicle: write layout = \"two_axle\"",
        ));
    }
    let wheelbase_m = positive("vehicle.wheelbase_m", raw.vehicle.wheelbase_m)?;
    let loads = PerLoad::new(
        loads("vehicle.empty", &raw.vehicle.empty)?,
        loads("vehicle.full", &raw.vehicle.full)?,
    );
    let seat = raw
        .seat
        .as_ref()
        .map(|s| -> Result<Seat, Invalid> {
            let x = s.x_from_front_axle_m;
            if !x.is_finite() {
                return Err(Invalid::new(
                    "seat.x_from_front_axle_m",
                    format!("{x} is not a finite number"),
                ));
            }
            // On the body: within a wheelbase ahead of the front axle or behind the rear one
            // (a cab-over seat sits ahead of the front axle).
            if !(-wheelbase_m..=2.0 * wheelbase_m).contains(&x) {
                return Err(Invalid::new(
                    "seat.x_from_front_axle_m",
                    format!(
                        "{} m is not on the body: give a position from {} m (a wheelbase ahead of the front axle) to {} m (a wheelbase behind the rear axle)",
                        Num(x),
                        Num(-wheelbase_m),
                        Num(2.0 * wheelbase_m)
                    ),
                ));
            }
            Ok(Seat {
                x_from_front_axle_m: x,
                mass_kg: positive("seat.mass_kg", s.mass_kg)?,
                stiffness_n_per_m: per_mm(
                    "seat.stiffness_n_per_mm",
                    positive("seat.stiffness_n_per_mm", s.stiffness_n_per_mm)?,
                )?,
                damping_ns_per_m: per_mm(
                    "seat.damping_ns_per_mm",
                    non_negative("seat.damping_ns_per_mm", s.damping_ns_per_mm)?,
                )?,
            })
        })
        .transpose()?;
    let axle = |a: Axle, r: &RawAxle| -> Result<AxleCorner, Invalid> {
        let p = format!("axle.{}.", a.as_str());
        Ok(AxleCorner {
            unsprung_mass_kg: positive(&format!("{p}unsprung_mass_kg"), r.unsprung_mass_kg)?,
            tire_stiffness_n_per_m: per_mm(
                &format!("{p}tire_stiffness_n_per_mm"),
                positive(
                    &format!("{p}tire_stiffness_n_per_mm"),
                    r.tire_stiffness_n_per_mm,
                )?,
            )?,
            tire_damping_ns_per_m: per_mm(
                &format!("{p}tire_damping_ns_per_mm"),
                non_negative(
                    &format!("{p}tire_damping_ns_per_mm"),
                    r.tire_damping_ns_per_mm,
                )?,
            )?,
            travel_m: in_m(
                &format!("{p}travel_mm"),
                positive(&format!("{p}travel_mm"), r.travel_mm)?,
            )?,
            corner: Corner::default(),
        })
    };
    let mut vehicle = TwoAxle {
        wheelbase_m,
        loads,
        front: axle(Axle::Front, &raw.axle.front)?,
        rear: axle(Axle::Rear, &raw.axle.rear)?,
        seat,
    };
    // The loads, the sprung masses they leave and the body without the seat.
    vehicle.validate().map_err(|e| {
        Invalid::new(
            e.name.clone(),
            format!("{} is not allowed: expected {}", e.value, e.allowed),
        )
    })?;
    // Each axle's measured parts first: its stages start from them.
    let reader = parts::PartReader::new(path, part_files);
    let raw_axle = |a: Axle| match a {
        Axle::Front => &raw.axle.front,
        Axle::Rear => &raw.axle.rear,
    };
    let mut measured = [parts::Measured::default(); 2];
    for a in Axle::ALL {
        let r = raw_axle(a);
        measured[a as usize] = parts::measured(
            &format!("axle.{}.", a.as_str()),
            r.damper.as_ref(),
            r.spring.as_ref(),
            vehicle.corner_vehicle(a).sprung_mass_full_kg,
            &reader,
        )?;
    }
    let planned = vehicle_plan::plan(&raw, &vehicle, &measured)?;
    for a in Axle::ALL {
        let r = raw_axle(a);
        let sections = CornerSections {
            tire: r.tire.as_ref(),
            bump_stop: r.bump_stop.as_ref(),
            rebound_stop: r.rebound_stop.as_ref(),
            damper: r.damper.as_ref(),
            spring: r.spring.as_ref(),
        };
        let cv = vehicle.corner_vehicle(a);
        // The softest spring this axle is run with over the whole plan.
        let k_min = vehicle_plan::axle_span(&planned, a).stiffness.0;
        let corner = corner_of(
            &format!("axle.{}.", a.as_str()),
            &sections,
            cv.sprung_mass_full_kg,
            k_min,
            &measured[a as usize],
        )?;
        match a {
            Axle::Front => vehicle.front.corner = corner,
            Axle::Rear => vehicle.rear.corner = corner,
        }
    }
    let l = &raw.limits;
    if let Some(t) = l.travel_mm {
        return Err(Invalid::new(
            "limits.travel_mm",
            format!(
                "{} mm: on a two-axle vehicle each axle has its own travel, axle.front.travel_mm and axle.rear.travel_mm",
                Num(t)
            ),
        ));
    }
    let cap = |key: &str, v: Option<f64>| v.map(|c| positive(key, c)).transpose();
    let limits = VehicleLimits {
        seat_weighted_rms_m_s2: cap("limits.seat_weighted_rms_m_s2", l.seat_weighted_rms_m_s2)?,
        tire_load_cap: cap("limits.tire_load_coefficient", l.tire_load_coefficient)?,
        bump_stop_force_cap: cap("limits.bump_stop_force_n", l.bump_stop_force_n)?,
        time_off_ground_cap: cap("limits.time_off_ground_s", l.time_off_ground_s)?,
        relative_damage_cap: cap("limits.relative_damage", l.relative_damage)?,
    };
    let damage = raw
        .damage
        .as_ref()
        .map(|d| super::damage::damage(d, raw.run.speeds_kmh.len()))
        .transpose()?;
    super::damage::relative_cap(
        limits.relative_damage_cap,
        damage.as_ref(),
        matches!(planned.plan, crate::scenario::two_axle::VehiclePlan::Design),
    )?;
    if let (Some(c), None) = (limits.seat_weighted_rms_m_s2, vehicle.seat) {
        return Err(Invalid::new(
            "limits.seat_weighted_rms_m_s2",
            format!(
                "{} m/s² caps the seat's a_w, but the scenario has no [seat]",
                Num(c)
            ),
        ));
    }
    if let Some(c) = limits.bump_stop_force_cap
        && vehicle.front.corner.bump_stop.is_none()
        && vehicle.rear.corner.bump_stop.is_none()
    {
        return Err(Invalid::new(
            "limits.bump_stop_force_n",
            format!(
                "{} N caps a bump-stop force, but neither axle has a bump stop ([axle.front.bump_stop], [axle.rear.bump_stop])",
                Num(c)
            ),
        ));
    }
    let step = run::run(&raw.run)?;
    let road = road::road(&raw.road, &raw.run.speeds_kmh, &step, path, files)?;
    let sim = run::sim(&step, &road.durations_s, road.duration_key)?;
    // The key that sets the run's length: a generated road's, or a profile's duration_s
    // (else the profile itself, driven once).
    let length_key = match (road.duration_key, raw.road.duration_s) {
        (Some(k), _) => k,
        (None, Some(_)) => "road.duration_s",
        (None, None) => "road.file",
    };
    rear_meets_the_road(
        &road.road.kind,
        &vehicle,
        &raw.run.speeds_kmh,
        &road.durations_s,
        length_key,
    )?;
    // The step must resolve each run's fastest mode, at every speed, over the plan's most
    // extreme designs.
    let runs: Vec<VehicleRun> = vehicle_plan::extreme_designs(&planned)
        .into_iter()
        .flat_map(|designs| crate::vehicle::Load::BOTH.map(|load| VehicleRun { designs, load }))
        .collect();
    for (i, &v) in raw.run.speeds_kmh.iter().enumerate() {
        let cfg = crate::sim::SimConfig {
            duration_s: road.durations_s[i],
            ..sim
        };
        check_vehicle(&vehicle, &runs, Speed::from_kmh(v).m_s(), &cfg).map_err(|e| {
            let plan = match e {
                crate::sim::SimError::StepTooCoarse { .. } => super::extremes::from_the_plan(
                    matches!(planned.plan, crate::scenario::two_axle::VehiclePlan::Design),
                ),
                crate::sim::SimError::Param(_) => "",
            };
            Invalid::new("run.dt_s", format!("{e}{plan}"))
        })?;
    }
    let scenario = VehicleScenario {
        name,
        description: raw.description.clone(),
        source_text: text.to_owned(),
        vehicle,
        designs: planned.designs,
        plan: planned.plan,
        initial: planned.initial,
        map: planned.map,
        objective: planned.objective,
        weights: planned.weights,
        feasible_share: planned.feasible_share,
        limits,
        damage,
        road: road.road,
        road_summary: road.summary,
        speeds_kmh: raw.run.speeds_kmh.clone(),
        durations_s: road.durations_s,
        seeds: raw.run.seeds.clone(),
        sim,
        part_files: reader.into_read(),
        part_sources: Axle::ALL.map(|a| {
            let r = raw_axle(a);
            parts::sources(
                &format!("axle.{}.", a.as_str()),
                &measured[a as usize],
                r.damper.as_ref(),
                r.spring.as_ref(),
            )
        }),
    };
    let runs = scenario.total_runs();
    if runs > raw.run.max_runs {
        return Err(Invalid::new(
            "run.max_runs",
            format!(
                "the plan has {runs} runs (designs × speeds × seeds × 2 loads, the design it ends with included), more than max_runs = {}",
                raw.run.max_runs
            ),
        ));
    }
    Ok(scenario)
}

fn loads(key: &str, l: &RawAxleLoads) -> Result<AxleLoads, Invalid> {
    Ok(AxleLoads {
        front_axle_load_kg: positive(&format!("{key}.front_axle_load_kg"), l.front_axle_load_kg)?,
        rear_axle_load_kg: positive(&format!("{key}.rear_axle_load_kg"), l.rear_axle_load_kg)?,
        pitch_radius_of_gyration_m: positive(
            &format!("{key}.pitch_radius_of_gyration_m"),
            l.pitch_radius_of_gyration_m,
        )?,
    })
}

/// The rear wheel meets the front wheel's road the wheelbase's travel time `L/v` later: at
/// every speed it must meet the road at all within the run, and on a pulse road (a single
/// pulse, a counted train) it must have left the last pulse before the run ends, as the front
/// wheel must (docs/model.md §10.2). A run that ends first would judge the rear axle on a flat
/// road.
fn rear_meets_the_road(
    kind: &crate::road::RoadKind,
    vehicle: &TwoAxle,
    speeds_kmh: &[f64],
    durations_s: &[f64],
    key: &'static str,
) -> Result<(), Invalid> {
    use crate::road::RoadKind;
    // Where the last pulse ends, m (none: the road goes on to the run's end).
    let last_end = match kind {
        RoadKind::SinglePulse { pulse } => Some(pulse.start_m + pulse.length_m),
        RoadKind::PulseTrain { train } | RoadKind::RandomPulse { train, .. } => {
            train.count.map(|n| {
                train.pulse.start_m + f64::from(n - 1) * train.spacing_m + train.pulse.length_m
            })
        }
        _ => None,
    };
    // A time the run must exceed, rounded up to the hundredth it is printed with.
    let up = |t: f64| (t * 100.0).ceil() / 100.0;
    for (&v_kmh, &d) in speeds_kmh.iter().zip(durations_s) {
        let v = Speed::from_kmh(v_kmh).m_s();
        let lag = vehicle.delay_s(v);
        if lag >= d {
            let remedy = if key == "road.file" {
                format!(
                    "the profile is {:.2} m, no longer than the wheelbase: give road.duration_s to drive it more than once",
                    v * d
                )
            } else {
                format!("give a run longer than {:.2} s or a higher speed", up(lag))
            };
            return Err(Invalid::new(
                key,
                format!(
                    "at {} km/h the rear wheel meets the road L/v = {:.2} s after the front one, and the run lasts {} s, \
                     so it would drive a flat road throughout: {remedy}",
                    Num(v_kmh),
                    lag,
                    Num(d),
                ),
            ));
        }
        if let Some(x) = last_end
            && (x + vehicle.wheelbase_m) / v > d
        {
            let t = (x + vehicle.wheelbase_m) / v;
            return Err(Invalid::new(
                key,
                format!(
                    "at {} km/h the rear wheel leaves the last pulse (it ends at {} m, the rear wheel a wheelbase of {} m behind) \
                     at {:.2} s, after the run ends at {} s: give a run of at least {:.2} s",
                    Num(v_kmh),
                    Num(x),
                    Num(vehicle.wheelbase_m),
                    t,
                    Num(d),
                    up(t)
                ),
            ));
        }
    }
    Ok(())
}
