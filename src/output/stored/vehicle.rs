//! A two-axle recording folder read back (docs/model.md §10): each cell of its sweeps, its map
//! or its design rebuilt from its two rows of `indexes.parquet` (the front corner's and the
//! rear's), each point checked against the plan its stored scenario makes, and the study
//! decided again by the method's own functions ([`VehicleStudy::run_from`]), never by the
//! simulation. `suspviz report` on a two-axle folder starts here.

use std::collections::{BTreeMap, BTreeSet};
use std::sync::Mutex;

use super::{cell_of, missing_corner_value, named};
use crate::error::UsageError;
use crate::method::outcome::Cell;
use crate::method::plan::Stage;
use crate::method::vehicle::{PointDesign, VehicleCell, VehicleStudy};
use crate::output::table::IndexRow;
use crate::scenario::two_axle::VehicleScenario;
use crate::sim::two_axle::{SeatStats, VehicleStats};
use crate::vehicle::{Axle, Load, PerLoad};

/// A two-axle study rebuilt from its table, with the cells of the design it ends with.
pub struct Rebuilt {
    pub study: VehicleStudy,
    /// The final design's cells (speed-major, then seed): the last sweep's choice, the map's
    /// best point, or the design's own rows.
    pub design_cells: Vec<VehicleCell>,
}

/// A point's rows: (stage, sweep axle, point number).
type PointKey = (Stage, Option<Axle>, i32);

/// Rebuilds the study of `s` from the rows of its `indexes.parquet` (a folder's, read back; or
/// a run's own, so that the report it writes is the one `suspviz report` rebuilds): every
/// sweep's, the map's or the design's points, each with one front and one rear row per speed
/// and seed, their coefficients and designs those the plan makes. A row the plan does not ask
/// for, one missing, or a design that is not the plan's is refused (the table was edited).
pub fn rebuild(rows: &[IndexRow], s: &VehicleScenario) -> Result<Rebuilt, UsageError> {
    if rows.is_empty() {
        return Err(UsageError(
            "indexes.parquet has no rows (was the table edited?)".to_owned(),
        ));
    }
    // The map's rows name the axle both its parameters are on (none for front × rear).
    let map_axle = s.map.as_ref().and_then(|m| m.x.common_axle(m.y));
    for (i, r) in rows.iter().enumerate() {
        let (fits, expected) = match r.stage {
            Stage::Design => (
                r.sweep_axle.is_none(),
                "a design's rows name none".to_owned(),
            ),
            Stage::Map => (
                r.sweep_axle == map_axle,
                format!(
                    "the map's rows name {}",
                    map_axle.map_or("none (it varies both axles)", Axle::as_str)
                ),
            ),
            _ => (
                r.sweep_axle.is_some(),
                "a sweep's rows name the axle it varies".to_owned(),
            ),
        };
        if !fits {
            return Err(UsageError(format!(
                "indexes.parquet: record {} ({} point {}, {} axle, {} km/h, seed {}): sweep_axle is {}, where {expected} (was the table edited?)",
                i + 1,
                r.stage.as_str(),
                r.point,
                r.axle.map_or("no", Axle::as_str),
                r.speed_kmh,
                r.seed,
                r.sweep_axle.map_or("null", Axle::as_str)
            )));
        }
    }
    let mut by_point: BTreeMap<PointKey, Vec<&IndexRow>> = BTreeMap::new();
    for r in rows {
        by_point
            .entry((r.stage, r.sweep_axle, r.point))
            .or_default()
            .push(r);
    }
    let used = Mutex::new(BTreeSet::new());
    let source = |stage: Stage, axle: Option<Axle>, designs: &[PointDesign]| {
        // A map's rows name its axle where both its parameters are on one.
        let sweep_axle = match stage {
            Stage::Map => map_axle,
            _ => axle,
        };
        designs
            .iter()
            .enumerate()
            .map(|(i, d)| {
                let key = (stage, sweep_axle, i as i32);
                let rows = by_point.get(&key).ok_or_else(|| {
                    UsageError(format!(
                        "indexes.parquet has no rows of {} point {i}, which the scenario runs (was the table edited?)",
                        sweep_name(stage, sweep_axle)
                    ))
                })?;
                used.lock().expect("no thread panics holding it").insert(key);
                point_cells(s, stage, sweep_axle, i, d, rows)
            })
            .collect::<Result<Vec<_>, UsageError>>()
    };
    let study = VehicleStudy::run_from(s, &source)?;
    // A design alone has its own rows; a plan with stages or a map ends with one of its points.
    let design_cells = match study.design_cells() {
        Some(cells) => cells.to_vec(),
        None => source(Stage::Design, None, &[(1.0, None, s.designs)])?
            .pop()
            .expect("one point asked, one given"),
    };
    let used = used.into_inner().expect("no thread panics holding it");
    if let Some(((stage, axle, p), _)) = by_point.iter().find(|(k, _)| !used.contains(k)) {
        return Err(UsageError(format!(
            "indexes.parquet has rows of {} point {p}, which the scenario does not run (was the table edited?)",
            sweep_name(*stage, *axle)
        )));
    }
    Ok(Rebuilt {
        study,
        design_cells,
    })
}

/// How an error names a point's sweep: "stage stiffness (rear axle)", "the map", "the design".
fn sweep_name(stage: Stage, axle: Option<Axle>) -> String {
    let on = axle.map_or(String::new(), |a| format!(" ({} axle)", a.as_str()));
    match stage {
        Stage::Map => format!("the map{on}"),
        Stage::Design => format!("the design{on}"),
        _ => format!("stage {}{on}", stage.as_str()),
    }
}

/// The cells of point `i` of a sweep (speed-major, then seed, as the simulation gives them),
/// each from its front and rear rows, once the rows say the design `d` the plan makes there.
fn point_cells(
    s: &VehicleScenario,
    stage: Stage,
    sweep_axle: Option<Axle>,
    i: usize,
    &(coefficient, y_coefficient, designs): &PointDesign,
    rows: &[&IndexRow],
) -> Result<Vec<VehicleCell>, UsageError> {
    let place = || format!("{} point {i}", sweep_name(stage, sweep_axle));
    let expected = 2 * s.speeds_kmh.len() * s.seeds.len();
    if rows.len() != expected {
        return Err(UsageError(format!(
            "indexes.parquet: {} has {} rows, expected {expected} (a front and a rear row per speed and seed; was the table edited?)",
            place(),
            rows.len()
        )));
    }
    let mut by_cell: BTreeMap<(usize, usize, Axle), &IndexRow> = BTreeMap::new();
    for &r in rows {
        let speed = s.speeds_kmh.iter().position(|&v| v == r.speed_kmh);
        let seed = s.seeds.iter().position(|&v| v as i64 == r.seed);
        let (Some(speed), Some(seed), Some(axle)) = (speed, seed, r.axle) else {
            return Err(UsageError(format!(
                "indexes.parquet: {} has a row at {} km/h, seed {}, axle {}, which the scenario does not run (was the table edited?)",
                place(),
                r.speed_kmh,
                r.seed,
                r.axle.map_or("null", Axle::as_str)
            )));
        };
        let d = designs.get(axle);
        let planned = [
            ("coefficient", r.coefficient, coefficient),
            (
                "stiffness_n_per_mm",
                r.stiffness_n_per_mm,
                d.stiffness_n_per_m / 1e3,
            ),
            (
                "tension_damping_ns_per_mm",
                r.tension_damping_ns_per_mm,
                d.tension_damping_ns_per_m / 1e3,
            ),
            (
                "compression_damping_ns_per_mm",
                r.compression_damping_ns_per_mm,
                d.compression_damping_ns_per_m / 1e3,
            ),
            ("ratio", r.ratio, d.ratio()),
        ];
        if let Some((name, stored, plan)) = planned.iter().find(|(_, a, b)| a != b) {
            return Err(UsageError(format!(
                "indexes.parquet: {} ({} axle, {} km/h, seed {}): {name} is {stored}, the plan's {plan}: the table was edited (a value of an earlier sweep that changes its choice changes the designs of every sweep after it)",
                place(),
                axle.as_str(),
                r.speed_kmh,
                r.seed
            )));
        }
        if r.y_coefficient != y_coefficient {
            return Err(UsageError(format!(
                "indexes.parquet: {} ({} axle, {} km/h, seed {}): y_coefficient is {}, the plan's {} (was the table edited?)",
                place(),
                axle.as_str(),
                r.speed_kmh,
                r.seed,
                shown(r.y_coefficient),
                shown(y_coefficient)
            )));
        }
        if let Some(column) = missing_value(s, r) {
            return Err(UsageError(format!(
                "indexes.parquet: {} ({} axle, {} km/h, seed {}): {column} is null in a run that did not diverge (was the table edited?)",
                place(),
                axle.as_str(),
                r.speed_kmh,
                r.seed
            )));
        }
        if by_cell.insert((speed, seed, axle), r).is_some() {
            return Err(UsageError(format!(
                "indexes.parquet: {} has two rows of the {} axle at {} km/h, seed {} (was the table edited?)",
                place(),
                axle.as_str(),
                r.speed_kmh,
                r.seed
            )));
        }
    }
    // Each (speed, seed) now has its front and its rear row: the count and the duplicate
    // check leave no other way to hold `expected` distinct rows.
    let mut cells = Vec::with_capacity(expected / 2);
    for speed in 0..s.speeds_kmh.len() {
        for seed in 0..s.seeds.len() {
            let row = |a| by_cell[&(speed, seed, a)];
            let (front, rear) = (row(Axle::Front), row(Axle::Rear));
            if front.diverged != rear.diverged {
                return Err(UsageError(format!(
                    "indexes.parquet: {} ({} km/h, seed {}): diverged differs between the front and the rear row, which hold the same vehicle (was the table edited?)",
                    place(),
                    front.speed_kmh,
                    front.seed
                )));
            }
            if let Some(column) = vehicle_columns(front)
                .into_iter()
                .zip(vehicle_columns(rear))
                .find_map(|((name, f), (_, r))| (f != r).then_some(name))
            {
                return Err(UsageError(format!(
                    "indexes.parquet: {} ({} km/h, seed {}): {column} differs between the front and the rear row, which hold the same vehicle (was the table edited?)",
                    place(),
                    front.speed_kmh,
                    front.seed
                )));
            }
            cells.push(vehicle_cell(front, rear));
        }
    }
    Ok(cells)
}

/// The first value column a row of a run that did not diverge leaves null, where `run` writes
/// one: the corner's (as the quarter car's rows), the body's, and with a seat the seat's.
fn missing_value(s: &VehicleScenario, r: &IndexRow) -> Option<&'static str> {
    if r.diverged {
        return None;
    }
    if let Some(column) = missing_corner_value(r, s.damage.as_ref()) {
        return Some(column);
    }
    let vehicle = vehicle_columns(r);
    // The body's always; the seat's where there is one.
    let wanted = if s.vehicle.seat.is_some() {
        &vehicle[..]
    } else {
        &vehicle[..4]
    };
    wanted
        .iter()
        .find(|(_, v)| v.is_none())
        .map(|(name, _)| *name)
}

/// A value of a row in an error: the number, or null.
fn shown(v: Option<f64>) -> String {
    v.map_or_else(|| "null".to_owned(), |x| x.to_string())
}

/// The columns a cell's front and rear rows share: the body's, then the seat's.
fn vehicle_columns(r: &IndexRow) -> [(&'static str, Option<f64>); 18] {
    named!(r;
        rms_pitch_acceleration_empty_rad_s2, rms_pitch_acceleration_full_rad_s2,
        cg_rms_acceleration_empty_m_s2, cg_rms_acceleration_full_m_s2,
        seat_weighted_rms_empty_m_s2, seat_weighted_rms_full_m_s2,
        seat_vdv_empty_m_s175, seat_vdv_full_m_s175,
        seat_crest_factor_empty, seat_crest_factor_full,
        seat_effective_amplitude_empty_pct, seat_effective_amplitude_full_pct,
        seat_travel_rms_empty_mm, seat_travel_rms_full_mm,
        seat_travel_peak_empty_mm, seat_travel_peak_full_mm,
        floor_weighted_rms_empty_m_s2, floor_weighted_rms_full_m_s2,
    )
}

/// A cell from its front corner's and its rear corner's rows: each axle's indexes and
/// statistics as the quarter car's rows give them, the body's and the seat's from the
/// vehicle's columns (the same in both rows). Not yet judged.
fn vehicle_cell(front: &IndexRow, rear: &IndexRow) -> VehicleCell {
    let axles = [front, rear].map(|r| Cell {
        axle: r.axle,
        ..cell_of(r)
    });
    let r = front;
    let n = |v: Option<f64>| v.unwrap_or(0.0);
    let stats = PerLoad::from_fn(|l| {
        let pick = |e: Option<f64>, f: Option<f64>| if l == Load::Empty { e } else { f };
        let seat = pick(
            r.seat_weighted_rms_empty_m_s2,
            r.seat_weighted_rms_full_m_s2,
        )
        .map(|aw| {
            SeatStats {
                weighted_rms_m_s2: aw,
                vdv_m_s175: n(pick(r.seat_vdv_empty_m_s175, r.seat_vdv_full_m_s175)),
                crest_factor: n(pick(r.seat_crest_factor_empty, r.seat_crest_factor_full)),
                // Not in the table; no report shows it.
                rms_acceleration_m_s2: 0.0,
                floor_weighted_rms_m_s2: n(pick(
                    r.floor_weighted_rms_empty_m_s2,
                    r.floor_weighted_rms_full_m_s2,
                )),
                seat_effective_amplitude_pct: n(pick(
                    r.seat_effective_amplitude_empty_pct,
                    r.seat_effective_amplitude_full_pct,
                )),
                travel_rms_m: n(pick(r.seat_travel_rms_empty_mm, r.seat_travel_rms_full_mm)) / 1e3,
                travel_peak_m: n(pick(
                    r.seat_travel_peak_empty_mm,
                    r.seat_travel_peak_full_mm,
                )) / 1e3,
            }
        });
        let corner = |c: &Cell| if l == Load::Empty { c.empty } else { c.full };
        VehicleStats {
            front: corner(&axles[0]),
            rear: corner(&axles[1]),
            rms_pitch_acceleration_rad_s2: n(pick(
                r.rms_pitch_acceleration_empty_rad_s2,
                r.rms_pitch_acceleration_full_rad_s2,
            )),
            // Not in the table; no report shows it.
            peak_pitch_acceleration_rad_s2: 0.0,
            rms_cg_acceleration_m_s2: n(pick(
                r.cg_rms_acceleration_empty_m_s2,
                r.cg_rms_acceleration_full_m_s2,
            )),
            seat,
            // Per load in a run; the table has one flag per cell, and only the cell's is read.
            diverged: r.diverged,
        }
    });
    VehicleCell {
        speed_kmh: r.speed_kmh,
        seed: r.seed as u64,
        stats,
        diverged: front.diverged || rear.diverged,
        axles,
        margins: Vec::new(),
        feasible: false,
    }
}
