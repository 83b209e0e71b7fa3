//! A two-axle design's tables (docs/model.md §10.6): `indexes.parquet`, one row per speed ×
//! seed × axle with the quarter car's columns for that corner and the vehicle's (pitch, seat)
//! on each row, `frequency.parquet`, one row per load × mode, and `timeseries.parquet`, one
//! row per traced sample × axle with the quarter car's columns for that corner and the
//! vehicle's (`pitch_*`, `seat_*`) beside them.

use std::path::Path;

use crate::method::outcome::Point;
use crate::method::plan::{Role, Stage};
use crate::method::vehicle::map::swept_axle;
use crate::method::vehicle::matching::{
    SweepTraces, VehicleMatched, VehicleStage, design_objective,
};
use crate::method::vehicle::{
    CellTraces, DesignSpectra, PointDesign, VehicleCell, VehicleOutcome, VehicleStudy,
};
use crate::output::metadata_of;
use crate::output::parquet::{SpectrumKey, row_of};
use crate::output::table::{
    INDEX_COLUMNS, IndexRow, MODE_COLUMNS, ModeRow, SPECTRUM_COLUMNS, SpectrumRow,
    TIMESERIES_COLUMNS, TRANSMISSIBILITY_COLUMNS, TimeSeriesRow, TransmissibilityRow, Writer,
};
use crate::scenario::two_axle::VehicleScenario;
use crate::vehicle::two_axle::{AxleDesigns, SpeedResponse};
use crate::vehicle::{Axle, Load, Vehicle};

const ZSTD_LEVEL: i32 = 3;
/// zstd level of `timeseries.parquet`, as the quarter car's.
const TIMESERIES_ZSTD_LEVEL: i32 = 1;
/// Rows gathered before they are written as one batch.
const TIMESERIES_BATCH_ROWS: usize = 1 << 13;

/// The key-value metadata of a two-axle recording: the quarter car's, and the layout.
pub fn metadata(s: &VehicleScenario) -> Vec<(&'static str, String)> {
    let mut kv = metadata_of(
        &s.source_text,
        &s.name,
        &s.seeds,
        s.road_summary.as_ref(),
        &s.part_files,
    );
    kv.push(("suspviz.layout", "two_axle".into()));
    kv
}

/// The rows of `indexes.parquet`: with stages, every sweep's points (each cell's front
/// corner's row, then the rear's); else the design's cells.
pub fn index_rows(s: &VehicleScenario, o: &VehicleOutcome, study: &VehicleStudy) -> Vec<IndexRow> {
    let corners = corners(s);
    if study.matched.is_none() && study.map.is_none() {
        let objective = Some(design_objective(s, &o.cells));
        let mut rows = Vec::new();
        for c in &o.cells {
            let at = PointAt {
                stage: Stage::Design,
                sweep_axle: None,
                role: Role::StartChosen,
                index: 0,
                coefficient: 1.0,
                y_coefficient: None,
                designs: &s.designs,
                corners: &corners,
                feasible: o.feasible,
                share: None,
                objective,
            };
            rows.extend(cell_rows(&at, c));
        }
        return rows;
    }
    let mut rows = Vec::new();
    for st in study.matched.iter().flat_map(|m| &m.stages) {
        rows.extend(stage_rows(st, Some(st.axle()), &corners));
    }
    if let Some((st, m)) = &study.map {
        rows.extend(stage_rows(st, swept_axle(m), &corners));
    }
    rows
}

/// Each axle's corner (front, rear) as the quarter car sees it, for the measured parts'
/// columns of its rows.
pub fn corners(s: &VehicleScenario) -> [Vehicle; 2] {
    Axle::ALL.map(|a| s.vehicle.corner_vehicle(a))
}

/// The rows of one sweep (or a map: `sweep_axle` `None`) of the vehicle with `corners`.
pub fn stage_rows(
    st: &VehicleStage,
    sweep_axle: Option<Axle>,
    corners: &[Vehicle; 2],
) -> Vec<IndexRow> {
    let mut rows = Vec::new();
    for (i, p) in st.points.iter().enumerate() {
        let at = PointAt {
            stage: st.stage,
            sweep_axle,
            role: st.role(i),
            index: p.index,
            coefficient: p.coefficient,
            y_coefficient: p.y_coefficient,
            designs: &p.designs,
            corners,
            feasible: p.feasible,
            share: Some(p.share),
            objective: Some(p.objective),
        };
        for c in &p.cells {
            rows.extend(cell_rows(&at, c));
        }
    }
    rows
}

/// A map shard's two rows of a point's judged cell (`sweep_axle` as the map's; point `index` with its coefficients and
/// design; `start`: the map's start point), readable before the merge: the columns that
/// need the whole map are not known yet (`point_feasible` and `chosen` false, `objective`
/// and `seed_share` null), as the quarter car's shards leave them.
pub fn provisional_rows(
    sweep_axle: Option<Axle>,
    index: usize,
    &(coefficient, y_coefficient, ref designs): &PointDesign,
    corners: &[Vehicle; 2],
    start: bool,
    c: &VehicleCell,
) -> [IndexRow; 2] {
    let at = PointAt {
        stage: Stage::Map,
        sweep_axle,
        role: if start { Role::Start } else { Role::Other },
        index,
        coefficient,
        y_coefficient,
        designs,
        corners,
        feasible: false,
        share: None,
        objective: None,
    };
    cell_rows(&at, c)
}

/// What a row says of its point.
struct PointAt<'a> {
    stage: Stage,
    sweep_axle: Option<Axle>,
    role: Role,
    index: usize,
    coefficient: f64,
    y_coefficient: Option<f64>,
    designs: &'a AxleDesigns,
    /// Each axle's corner, for the measured parts' columns.
    corners: &'a [Vehicle; 2],
    feasible: bool,
    share: Option<f64>,
    objective: Option<f64>,
}

/// A cell's two rows: the front corner's, then the rear's, with the vehicle's columns.
fn cell_rows(at: &PointAt, c: &VehicleCell) -> [IndexRow; 2] {
    Axle::ALL.map(|a| {
        let cell = c.axle(a);
        let mut point = Point::new(
            at.stage,
            at.index,
            at.coefficient,
            *at.designs.get(a),
            vec![],
        );
        point.feasible = at.feasible;
        point.y_coefficient = at.y_coefficient;
        let mut row = row_of(
            at.stage,
            at.role.is_start(),
            at.role.is_chosen(),
            &at.corners[a as usize],
            &point,
            cell,
        );
        row.objective = at.objective;
        row.seed_share = at.share;
        row.sweep_axle = at.sweep_axle;
        let d = c.diverged;
        let n = |v: f64| (!d).then_some(v);
        let (e, f) = (&c.stats.empty, &c.stats.full);
        row.rms_pitch_acceleration_empty_rad_s2 = n(e.rms_pitch_acceleration_rad_s2);
        row.rms_pitch_acceleration_full_rad_s2 = n(f.rms_pitch_acceleration_rad_s2);
        row.cg_rms_acceleration_empty_m_s2 = n(e.rms_cg_acceleration_m_s2);
        row.cg_rms_acceleration_full_m_s2 = n(f.rms_cg_acceleration_m_s2);
        if let (Some(se), Some(sf)) = (e.seat, f.seat) {
            row.seat_weighted_rms_empty_m_s2 = n(se.weighted_rms_m_s2);
            row.seat_weighted_rms_full_m_s2 = n(sf.weighted_rms_m_s2);
            row.seat_vdv_empty_m_s175 = n(se.vdv_m_s175);
            row.seat_vdv_full_m_s175 = n(sf.vdv_m_s175);
            row.seat_crest_factor_empty = n(se.crest_factor);
            row.seat_crest_factor_full = n(sf.crest_factor);
            row.seat_effective_amplitude_empty_pct = n(se.seat_effective_amplitude_pct);
            row.seat_effective_amplitude_full_pct = n(sf.seat_effective_amplitude_pct);
            row.seat_travel_rms_empty_mm = n(se.travel_rms_m * 1e3);
            row.seat_travel_rms_full_mm = n(sf.travel_rms_m * 1e3);
            row.seat_travel_peak_empty_mm = n(se.travel_peak_m * 1e3);
            row.seat_travel_peak_full_mm = n(sf.travel_peak_m * 1e3);
            row.floor_weighted_rms_empty_m_s2 = n(se.floor_weighted_rms_m_s2);
            row.floor_weighted_rms_full_m_s2 = n(sf.floor_weighted_rms_m_s2);
        }
        row
    })
}

/// The rows of `frequency.parquet`: per load, each mode with the load's figures.
pub fn mode_rows(o: &VehicleOutcome) -> Vec<ModeRow> {
    let mut rows = Vec::new();
    for f in &o.loads {
        for m in &f.modes {
            rows.push(ModeRow {
                load: f.load,
                mode: m.label,
                frequency_hz: m.frequency_hz,
                damping_ratio: m.damping_ratio,
                overdamped: m.overdamped,
                share: m.share,
                node_from_front_axle_m: m.node_from_front_axle_m,
                sprung_mass_kg: f.body.sprung_mass_kg,
                cg_from_front_axle_m: f.body.cg_from_front_axle_m,
                pitch_inertia_kg_m2: f.body.pitch_inertia_kg_m2,
                dynamic_index: f.dynamic_index,
                front_partial_frequency_hz: f.partial_frequency_hz[0],
                rear_partial_frequency_hz: f.partial_frequency_hz[1],
                frequency_ratio: f.frequency_ratio,
            });
        }
    }
    rows
}

/// Writes the tables into `dir`: `rows` (the study's, [`index_rows`]) as `indexes.parquet`,
/// the design's modes and its transmissibility.
pub fn write(
    dir: &Path,
    s: &VehicleScenario,
    rows: &[IndexRow],
    o: &VehicleOutcome,
    transmissibility: &[SpeedResponse],
) -> anyhow::Result<()> {
    let kv = metadata(s);
    let mut w = Writer::create(&dir.join("indexes.parquet"), INDEX_COLUMNS, &kv, ZSTD_LEVEL)?;
    for r in rows {
        w.push(r.clone());
    }
    w.close()?;
    let mut w = Writer::create(
        &dir.join("frequency.parquet"),
        MODE_COLUMNS,
        &kv,
        ZSTD_LEVEL,
    )?;
    for r in mode_rows(o) {
        w.push(r);
    }
    w.close()?;
    let mut w = Writer::create(
        &dir.join("transmissibility.parquet"),
        TRANSMISSIBILITY_COLUMNS,
        &kv,
        ZSTD_LEVEL,
    )?;
    for r in transmissibility_rows(s, transmissibility) {
        w.push(r);
    }
    w.close()
}

/// The rows of `transmissibility.parquet`: the design's response at every load, speed and
/// frequency, as the report's figure draws it.
fn transmissibility_rows(
    s: &VehicleScenario,
    transmissibility: &[SpeedResponse],
) -> Vec<TransmissibilityRow> {
    let seat = s.vehicle.seat.is_some();
    let mut rows = Vec::new();
    for t in transmissibility {
        for r in &t.responses {
            rows.push(TransmissibilityRow {
                load: t.load,
                speed_kmh: t.speed_kmh,
                frequency_hz: r.frequency_hz,
                seat_acceleration_per_m: seat.then(|| r.seat_acceleration.norm()),
                floor_acceleration_per_m: r.floor_acceleration.norm(),
                front_body_acceleration_per_m: r.front_body_acceleration.norm(),
                rear_body_acceleration_per_m: r.rear_body_acceleration.norm(),
                pitch_acceleration_per_m: r.pitch_acceleration.norm(),
                front_tire_load_coefficient_per_m: r.front_tire_load.norm(),
                rear_tire_load_coefficient_per_m: r.rear_tire_load.norm(),
                front_workspace: r.front_workspace.norm(),
                rear_workspace: r.rear_workspace.norm(),
            });
        }
    }
    rows
}

/// Writes `timeseries.parquet` into `dir`: per traced cell of the design, each load's run,
/// each axle, sample after sample (`ts[ts.axle == "rear"]` is the rear corner's time
/// series); with stages (`sweeps`), before them each sweep's start and chosen point, named by
/// `stage`, `sweep_axle`, `point` and `role`.
pub fn write_timeseries(
    dir: &Path,
    s: &VehicleScenario,
    traces: &[CellTraces],
    sweeps: Option<(&VehicleMatched, &SweepTraces)>,
) -> anyhow::Result<()> {
    let kv = metadata(s);
    let mut w = Writer::create(
        &dir.join("timeseries.parquet"),
        TIMESERIES_COLUMNS,
        &kv,
        TIMESERIES_ZSTD_LEVEL,
    )?;
    if let Some((m, t)) = sweeps {
        for (st, &(start, chosen)) in m.stages.iter().zip(&t.sweeps) {
            let mut roles = vec![(start, st.start, Role::of(true, start == chosen))];
            if chosen != start {
                roles.push((chosen, st.chosen, Role::Chosen));
            }
            for (design, point, role) in roles {
                let at = TracedAt {
                    stage: st.stage,
                    point,
                    role,
                    sweep_axle: Some(st.axle()),
                    first_run: 2 * design,
                };
                for c in &t.cells {
                    debug_assert_eq!(c.trace.runs.len(), 2 * t.designs.len());
                    push_cell(&mut w, s, &at, c)?;
                }
            }
        }
    }
    let at = TracedAt {
        stage: Stage::Design,
        point: 0,
        role: Role::StartChosen,
        sweep_axle: None,
        first_run: 0,
    };
    for c in traces {
        push_cell(&mut w, s, &at, c)?;
    }
    w.close()
}

/// The rows of `spectra.parquet` (with `[damage]` and time series): each axle's range
/// histograms of the design's traced runs (stage `design`) and, where the plan has one, of
/// the initial selection (its sweep's stage and start point, role `start`).
pub fn spectrum_rows(
    traces: &[CellTraces],
    initial: Option<(Stage, usize, &[DesignSpectra])>,
) -> Vec<SpectrumRow> {
    let mut rows = Vec::new();
    let mut push = |key: SpectrumKey, spectra: &[crate::sim::ForceSpectrum]| {
        for f in spectra {
            rows.extend(key.rows(f));
        }
    };
    if let Some((stage, point, roads)) = initial {
        for d in roads {
            for (per_axle, load) in d.runs.iter().zip(Load::BOTH) {
                for (spectra, a) in per_axle.iter().zip(Axle::ALL) {
                    let key = SpectrumKey {
                        stage,
                        point,
                        role: Role::Start,
                        speed_kmh: d.speed_kmh,
                        seed: d.seed,
                        load,
                        axle: Some(a),
                    };
                    push(key, spectra);
                }
            }
        }
    }
    for c in traces {
        for (run, load) in c.trace.runs.iter().take(2).zip(Load::BOTH) {
            for (tr, a) in run.axles.iter().zip(Axle::ALL) {
                let key = SpectrumKey {
                    stage: Stage::Design,
                    point: 0,
                    role: Role::StartChosen,
                    speed_kmh: c.speed_kmh,
                    seed: c.seed,
                    load,
                    axle: Some(a),
                };
                push(key, &tr.spectra);
            }
        }
    }
    rows
}

/// Writes `spectra.parquet` of `rows` ([`spectrum_rows`]) into `dir`.
pub fn write_spectra(
    dir: &Path,
    s: &VehicleScenario,
    rows: Vec<SpectrumRow>,
) -> anyhow::Result<()> {
    let mut w = Writer::create(
        &dir.join("spectra.parquet"),
        SPECTRUM_COLUMNS,
        &metadata(s),
        ZSTD_LEVEL,
    )?;
    for r in rows {
        w.push(r);
    }
    w.close()
}

/// What a traced design is to the rows: its stage, point and role, the sweep's axle, and
/// where its two runs (empty, full) are in a road's trace.
struct TracedAt {
    stage: Stage,
    point: usize,
    role: Role,
    sweep_axle: Option<Axle>,
    first_run: usize,
}

/// One road's rows of the design `at`: each load's run, each axle, sample after sample.
fn push_cell(
    w: &mut Writer<TimeSeriesRow>,
    s: &VehicleScenario,
    at: &TracedAt,
    c: &CellTraces,
) -> anyhow::Result<()> {
    let mm = |v: f64| v * 1e3;
    let b = &c.trace;
    let runs = &b.runs[at.first_run..at.first_run + 2];
    for (run, load) in runs.iter().zip(Load::BOTH) {
        let seat = !run.seat_m.is_empty();
        for a in Axle::ALL {
            let (tr, road) = (&run.axles[a as usize], &b.road_m[a as usize]);
            let corner = &s.vehicle.axle(a).corner;
            let forces = !tr.tire_force_n.is_empty();
            for (j, (&t_s, &road)) in b.t_s.iter().zip(road).enumerate() {
                w.push(TimeSeriesRow {
                    stage: at.stage,
                    point: at.point as i32,
                    role: at.role,
                    speed_kmh: c.speed_kmh,
                    seed: c.seed as i64,
                    load,
                    t_s,
                    road_mm: mm(road),
                    sprung_displacement_mm: mm(tr.sprung_m[j]),
                    unsprung_displacement_mm: mm(tr.unsprung_m[j]),
                    sprung_acceleration_m_s2: tr.sprung_acceleration_m_s2[j],
                    suspension_deformation_mm: mm(tr.deformation_m[j]),
                    tire_load_coefficient: tr.tire_load_coefficient[j],
                    bump_stop_force_n: (forces && corner.bump_stop.is_some())
                        .then(|| tr.bump_stop_force_n[j]),
                    rebound_stop_force_n: (forces && corner.rebound_stop.is_some())
                        .then(|| tr.rebound_stop_force_n[j]),
                    tire_force_n: forces.then(|| tr.tire_force_n[j]),
                    axle: Some(a),
                    pitch_mrad: Some(mm(run.pitch_rad[j])),
                    pitch_acceleration_rad_s2: Some(run.pitch_acceleration_rad_s2[j]),
                    seat_displacement_mm: seat.then(|| mm(run.seat_m[j])),
                    seat_acceleration_m_s2: seat.then(|| run.seat_acceleration_m_s2[j]),
                    seat_floor_acceleration_m_s2: seat.then(|| run.floor_acceleration_m_s2[j]),
                    seat_travel_mm: seat.then(|| mm(run.seat_travel_m[j])),
                    sweep_axle: at.sweep_axle,
                    suspension_force_n: forces.then(|| tr.suspension_force_n[j]),
                });
            }
            if w.pending() >= TIMESERIES_BATCH_ROWS {
                w.flush()?;
            }
        }
    }
    Ok(())
}
