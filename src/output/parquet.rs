//! Parquet tables: `indexes.parquet`, `timeseries.parquet`, `frequency.parquet`, drawn from
//! the result model through the declarations of [`crate::output::table`].
//!
//! Every field carries its unit and meaning in its metadata; every file carries the scenario
//! text, seeds and suspviz version in its key-value metadata and on its Arrow schema.
//! Strings are dictionary columns (pandas categoricals); a diverged run's indexes are nulls,
//! never NaN. Time series are written block by block on a thread of their own (the engine
//! goes on simulating meanwhile), through a bounded queue, so memory stays bounded.

use std::path::Path;
use std::sync::Arc;
use std::sync::mpsc::{SyncSender, sync_channel};
use std::thread::JoinHandle;

use anyhow::anyhow;

use crate::method::outcome::{Cell, Outcome, Point, StageResult};
use crate::method::plan::{Role, Stage};
use crate::method::sink::{Sink, TraceGroup, TraceRun};
use crate::output::file_metadata;
use crate::output::table::{
    FREQUENCY_COLUMNS, FrequencyRow, INDEX_COLUMNS, IndexRow, SPECTRUM_COLUMNS, SpectrumRow,
    TIMESERIES_COLUMNS, TimeSeriesRow, Writer,
};
use crate::scenario::Scenario;
use crate::sim::{ForceSpectrum, TraceBlock};
use crate::vehicle::{Load, Vehicle};

/// Rows of time series gathered before they are written as one batch.
const TIMESERIES_BATCH_ROWS: usize = 1 << 13;

/// Blocks in flight to the time-series thread (about 70 kB each with the default outputs):
/// enough that the engine hands a whole stage over and goes on simulating.
const QUEUE: usize = 256;
/// zstd level of the small tables.
const TABLE_ZSTD_LEVEL: i32 = 3;
/// zstd level of `timeseries.parquet`.
const TIMESERIES_ZSTD_LEVEL: i32 = 1;

/// Writes the three tables.
pub struct ParquetSink {
    /// The scenario's speeds, km/h: the frequency table gives the Lyapunov RMS at each.
    speeds_kmh: Vec<f64>,
    /// The corner, for the measured parts' columns of each row.
    vehicle: Vehicle,
    indexes: Option<Writer<IndexRow>>,
    timeseries: Option<TimeSeriesThread>,
    frequency: Option<Writer<FrequencyRow>>,
    /// `spectra.parquet`, with `[damage]` and time series.
    spectra: Option<Writer<SpectrumRow>>,
}

impl ParquetSink {
    pub fn create(dir: &Path, scenario: &Scenario, with_timeseries: bool) -> anyhow::Result<Self> {
        let kv = file_metadata(scenario);
        let timeseries = if with_timeseries {
            Some(TimeSeriesThread::spawn(Writer::create(
                &dir.join("timeseries.parquet"),
                TIMESERIES_COLUMNS,
                &kv,
                TIMESERIES_ZSTD_LEVEL,
            )?))
        } else {
            None
        };
        Ok(Self {
            speeds_kmh: scenario.speeds_kmh.clone(),
            vehicle: scenario.vehicle,
            indexes: Some(Writer::create(
                &dir.join("indexes.parquet"),
                INDEX_COLUMNS,
                &kv,
                TABLE_ZSTD_LEVEL,
            )?),
            timeseries,
            frequency: Some(Writer::create(
                &dir.join("frequency.parquet"),
                FREQUENCY_COLUMNS,
                &kv,
                TABLE_ZSTD_LEVEL,
            )?),
            spectra: (with_timeseries && scenario.damage.is_some())
                .then(|| {
                    Writer::create(
                        &dir.join("spectra.parquet"),
                        SPECTRUM_COLUMNS,
                        &kv,
                        TABLE_ZSTD_LEVEL,
                    )
                })
                .transpose()?,
        })
    }
}

/// One block of traced runs for the time-series thread.
struct TraceMsg {
    speed_kmh: f64,
    seed: u64,
    runs: Vec<TraceRun>,
    block: Arc<TraceBlock>,
    corner: crate::vehicle::corner::Corner,
}

/// `timeseries.parquet`, written on its own thread. An error ends the thread; it is returned
/// from the next `trace` or from `finish`.
struct TimeSeriesThread {
    tx: Option<SyncSender<TraceMsg>>,
    handle: Option<JoinHandle<anyhow::Result<()>>>,
}

impl TimeSeriesThread {
    fn spawn(mut writer: Writer<TimeSeriesRow>) -> Self {
        let (tx, rx) = sync_channel::<TraceMsg>(QUEUE);
        let handle = std::thread::spawn(move || -> anyhow::Result<()> {
            for m in rx {
                push_rows(&mut writer, &m);
                if writer.pending() >= TIMESERIES_BATCH_ROWS {
                    writer.flush()?;
                }
            }
            writer.close()
        });
        Self {
            tx: Some(tx),
            handle: Some(handle),
        }
    }

    fn send(&mut self, m: TraceMsg) -> anyhow::Result<()> {
        let sent = self
            .tx
            .as_ref()
            .map(|tx| tx.send(m).is_ok())
            .unwrap_or(false);
        if sent {
            Ok(())
        } else {
            Err(self
                .join()
                .err()
                .unwrap_or_else(|| anyhow!("the time-series writer stopped")))
        }
    }

    /// Closes the queue, waits for the thread and returns how it ended.
    fn join(&mut self) -> anyhow::Result<()> {
        self.tx = None;
        match self.handle.take() {
            Some(h) => h
                .join()
                .map_err(|_| anyhow!("the time-series writer panicked"))?,
            None => Ok(()),
        }
    }
}

impl Drop for TimeSeriesThread {
    fn drop(&mut self) {
        let _ = self.join();
    }
}

/// The rows of `timeseries.parquet` of one block: run after run, sample after sample.
fn push_rows(t: &mut Writer<TimeSeriesRow>, m: &TraceMsg) {
    let b = &*m.block;
    for (run, tr) in m.runs.iter().zip(&b.runs) {
        for j in 0..b.t_s.len() {
            t.push(TimeSeriesRow {
                stage: run.stage,
                point: run.point as i32,
                role: run.role,
                speed_kmh: m.speed_kmh,
                seed: m.seed as i64,
                load: run.load,
                t_s: b.t_s[j],
                road_mm: b.road_m[j] * 1e3,
                sprung_displacement_mm: tr.sprung_m[j] * 1e3,
                unsprung_displacement_mm: tr.unsprung_m[j] * 1e3,
                sprung_acceleration_m_s2: tr.sprung_acceleration_m_s2[j],
                suspension_deformation_mm: tr.deformation_m[j] * 1e3,
                tire_load_coefficient: tr.tire_load_coefficient[j],
                bump_stop_force_n: tr
                    .bump_stop_force_n
                    .get(j)
                    .copied()
                    .filter(|_| m.corner.bump_stop.is_some()),
                rebound_stop_force_n: tr
                    .rebound_stop_force_n
                    .get(j)
                    .copied()
                    .filter(|_| m.corner.rebound_stop.is_some()),
                tire_force_n: tr.tire_force_n.get(j).copied(),
                suspension_force_n: tr.suspension_force_n.get(j).copied(),
                axle: run.axle,
                ..TimeSeriesRow::default()
            });
        }
    }
}

/// The row of `indexes.parquet` of one cell of the corner `v`.
pub fn index_row(st: &StageResult, v: &Vehicle, p: &Point, c: &Cell) -> IndexRow {
    row_of(st.stage, p.index == st.start, p.index == st.chosen, v, p, c)
}

/// The row of one cell of point `p` of `stage` (a shard's rows, before the stage's result
/// exists, are made here too: [`crate::method::shard`]).
pub fn row_of(
    stage: crate::method::plan::Stage,
    start: bool,
    chosen: bool,
    corner: &Vehicle,
    p: &Point,
    c: &Cell,
) -> IndexRow {
    let s = &p.suspension;
    let d = c.diverged;
    let n = |v: f64| (!d).then_some(v);
    let ix = crate::method::indexes::engineering_units(&c.indexes).map(n);
    let (e, f) = (&c.empty, &c.full);
    let mut row = IndexRow {
        stage,
        point: p.index as i32,
        coefficient: p.coefficient,
        stiffness_n_per_mm: s.stiffness_n_per_m / 1e3,
        tension_damping_ns_per_mm: s.tension_damping_ns_per_m / 1e3,
        compression_damping_ns_per_mm: s.compression_damping_ns_per_m / 1e3,
        ratio: s.ratio(),
        speed_kmh: c.speed_kmh,
        seed: c.seed as i64,
        index1: ix[0],
        index2: ix[1],
        index3: ix[2],
        index4: ix[3],
        index5: ix[4],
        index6: ix[5],
        index7: ix[6],
        feasible: c.feasible,
        point_feasible: p.feasible,
        start,
        chosen,
        objective: Some(p.objective),
        diverged: d,
        peak_sprung_acceleration_empty_m_s2: n(e.peak_sprung_acceleration_m_s2),
        peak_sprung_acceleration_full_m_s2: n(f.peak_sprung_acceleration_m_s2),
        peak_tire_load_coefficient_empty: n(e.peak_tire_load_coefficient),
        peak_tire_load_coefficient_full: n(f.peak_tire_load_coefficient),
        time_off_ground_empty_s: n(e.time_off_ground_s),
        time_off_ground_full_s: n(f.time_off_ground_s),
        weighted_rms_empty_m_s2: n(e.weighted_rms_m_s2),
        weighted_rms_full_m_s2: n(f.weighted_rms_m_s2),
        vdv_empty_m_s175: n(e.vdv_m_s175),
        vdv_full_m_s175: n(f.vdv_m_s175),
        crest_factor_empty: n(e.crest_factor),
        crest_factor_full: n(f.crest_factor),
        bump_stop_contact_empty_s: e.bump_stop_contact_s.filter(|_| !d),
        bump_stop_contact_full_s: f.bump_stop_contact_s.filter(|_| !d),
        peak_bump_stop_force_empty_n: e.peak_bump_stop_force_n.filter(|_| !d),
        peak_bump_stop_force_full_n: f.peak_bump_stop_force_n.filter(|_| !d),
        rebound_stop_contact_empty_s: e.rebound_stop_contact_s.filter(|_| !d),
        rebound_stop_contact_full_s: f.rebound_stop_contact_s.filter(|_| !d),
        peak_rebound_stop_force_empty_n: e.peak_rebound_stop_force_n.filter(|_| !d),
        peak_rebound_stop_force_full_n: f.peak_rebound_stop_force_n.filter(|_| !d),
        peak_tire_force_empty_n: e.peak_tire_force_n.filter(|_| !d),
        peak_tire_force_full_n: f.peak_tire_force_n.filter(|_| !d),
        y_coefficient: p.y_coefficient,
        seed_share: Some(p.share),
        axle: c.axle,
        suspension_damage_empty_per_km: e.suspension_damage_per_km.filter(|_| !d),
        suspension_damage_full_per_km: f.suspension_damage_per_km.filter(|_| !d),
        tire_damage_empty_per_km: e.tire_damage_per_km.filter(|_| !d),
        tire_damage_full_per_km: f.tire_damage_per_km.filter(|_| !d),
        suspension_damage_ratio_empty: c.relative_damage[0],
        suspension_damage_ratio_full: c.relative_damage[1],
        tire_damage_ratio_empty: c.relative_damage[2],
        tire_damage_ratio_full: c.relative_damage[3],
        suspension_damage_duty_empty_per_km: c.duty_damage_per_km[0],
        suspension_damage_duty_full_per_km: c.duty_damage_per_km[1],
        tire_damage_duty_empty_per_km: c.duty_damage_per_km[2],
        tire_damage_duty_full_per_km: c.duty_damage_per_km[3],
        ..Default::default()
    };
    row.set_order(corner, s);
    row
}

/// The rows of `spectra.parquet` of one block's runs (those whose last block it is; none
/// for the other blocks).
pub fn spectrum_rows(g: &TraceGroup) -> Vec<SpectrumRow> {
    let mut rows = Vec::new();
    for (run, tr) in g.runs.iter().zip(&g.block.runs) {
        for f in &tr.spectra {
            let key = SpectrumKey {
                stage: run.stage,
                point: run.point,
                role: run.role,
                speed_kmh: g.speed_kmh,
                seed: g.seed,
                load: run.load,
                axle: None,
            };
            rows.extend(key.rows(f));
        }
    }
    rows
}

/// Which run's force a spectrum is: the columns `spectra.parquet` names it by.
pub struct SpectrumKey {
    pub stage: Stage,
    pub point: usize,
    pub role: Role,
    pub speed_kmh: f64,
    pub seed: u64,
    pub load: Load,
    pub axle: Option<crate::vehicle::Axle>,
}

impl SpectrumKey {
    /// The rows of one force's range histogram, bin by bin: cycles, per km, exceedance.
    pub fn rows<'a>(&'a self, f: &'a ForceSpectrum) -> impl Iterator<Item = SpectrumRow> + 'a {
        let bin_kn = f.spectrum.bin / 1e3;
        let exceedance = f.spectrum.exceedance();
        f.spectrum
            .counts
            .iter()
            .zip(exceedance)
            .enumerate()
            .map(move |(i, (&cycles, above))| SpectrumRow {
                stage: self.stage,
                point: self.point as i32,
                role: self.role,
                speed_kmh: self.speed_kmh,
                seed: self.seed as i64,
                load: self.load,
                signal: f.signal,
                range_low_kn: i as f64 * bin_kn,
                range_high_kn: (i + 1) as f64 * bin_kn,
                cycles,
                cycles_per_km: cycles / f.km,
                exceedance_per_km: above / f.km,
                axle: self.axle,
            })
    }
}

impl Sink for ParquetSink {
    fn trace(&mut self, g: &TraceGroup) -> anyhow::Result<()> {
        if let Some(t) = self.spectra.as_mut() {
            for row in spectrum_rows(g) {
                t.push(row);
            }
            if t.pending() >= TIMESERIES_BATCH_ROWS {
                t.flush()?;
            }
        }
        let Some(t) = self.timeseries.as_mut() else {
            return Ok(());
        };
        t.send(TraceMsg {
            speed_kmh: g.speed_kmh,
            seed: g.seed,
            runs: g.runs.to_vec(),
            block: Arc::clone(g.block),
            corner: g.corner,
        })
    }

    fn stage(&mut self, st: &StageResult) -> anyhow::Result<()> {
        let t = self.indexes.as_mut().expect("open until finish");
        for p in &st.points {
            for c in &p.cells {
                t.push(index_row(st, &self.vehicle, p, c));
            }
        }
        t.flush()?;

        let t = self.frequency.as_mut().expect("open until finish");
        for p in &st.points {
            let s = &p.suspension;
            let fr = p.frequency();
            for load in Load::BOTH {
                let f = fr.load(load);
                for (si, &speed) in self.speeds_kmh.iter().enumerate() {
                    let ly = fr.lyapunov[si][load as usize];
                    t.push(FrequencyRow {
                        stage: st.stage,
                        point: p.index as i32,
                        load,
                        speed_kmh: speed,
                        stiffness_n_per_mm: s.stiffness_n_per_m / 1e3,
                        tension_damping_ns_per_mm: s.tension_damping_ns_per_m / 1e3,
                        compression_damping_ns_per_mm: s.compression_damping_ns_per_m / 1e3,
                        equivalent_damping_ns_per_mm: s.equivalent_damping_ns_per_m() / 1e3,
                        partial_frequency_hz: f.partial_frequency_hz,
                        partial_damping_ratio: f.partial_damping_ratio,
                        body_frequency_hz: f.modes.body.frequency_hz,
                        body_damping_ratio: f.modes.body.damping_ratio,
                        body_overdamped: f.modes.body.overdamped,
                        wheel_hop_frequency_hz: f.modes.wheel_hop.frequency_hz,
                        wheel_hop_damping_ratio: f.modes.wheel_hop.damping_ratio,
                        wheel_hop_overdamped: f.modes.wheel_hop.overdamped,
                        lyapunov_rms_sprung_acceleration_m_s2: ly
                            .map(|l| l.sprung_acceleration_m_s2),
                        lyapunov_rms_workspace_mm: ly.map(|l| l.workspace_m * 1e3),
                        lyapunov_rms_tire_load_coefficient: ly.map(|l| l.tire_load_coefficient),
                    });
                }
            }
        }
        t.flush()
    }

    fn finish(&mut self, _outcome: &Outcome) -> anyhow::Result<()> {
        if let Some(t) = self.indexes.take() {
            t.close()?;
        }
        if let Some(mut t) = self.timeseries.take() {
            t.join()?;
        }
        if let Some(t) = self.frequency.take() {
            t.close()?;
        }
        if let Some(t) = self.spectra.take() {
            t.close()?;
        }
        Ok(())
    }
}

/// `road.parquet` and `road_psd.parquet` of `suspviz road --out` (their metadata: the road's
/// description as JSON under `suspviz.road`, and the suspviz version).
pub fn write_road(dir: &Path, d: &crate::road::roughness::Described) -> anyhow::Result<()> {
    use crate::output::table::{
        ROAD_PROFILE_COLUMNS, ROAD_PSD_COLUMNS, RoadProfileRow, RoadPsdRow,
    };
    use crate::road::{Grade, N0_PER_M};
    let kv = vec![
        ("suspviz.road", serde_json::to_string(&d.summary)?),
        ("suspviz.road_title", d.title.clone()),
        ("suspviz.version", crate::output::VERSION.to_string()),
    ];
    let mut w = Writer::create(
        &dir.join("road.parquet"),
        ROAD_PROFILE_COLUMNS,
        &kv,
        TABLE_ZSTD_LEVEL,
    )?;
    for (i, (&z, &r)) in d.z_m.iter().zip(&d.under_tire_m).enumerate() {
        w.push(RoadProfileRow {
            distance_m: i as f64 * d.dx_m,
            elevation_mm: z * 1e3,
            road_mm: r * 1e3,
        });
        if w.pending() >= TIMESERIES_BATCH_ROWS * 16 {
            w.flush()?;
        }
    }
    w.close()?;
    let mut w = Writer::create(
        &dir.join("road_psd.parquet"),
        ROAD_PSD_COLUMNS,
        &kv,
        TABLE_ZSTD_LEVEL,
    )?;
    if let Some(p) = &d.psd {
        let (e_lo, e_hi) = (2f64.powf(-1.0 / 6.0), 2f64.powf(1.0 / 6.0));
        for (&n, &g) in p.n_per_m.iter().zip(&p.g_m3) {
            let line = |grade: Grade| grade.band_m3().1 * (n / N0_PER_M).powi(-2);
            let band = d.fit.as_ref().and_then(|f| {
                f.bands
                    .iter()
                    .find(|b| n >= b.center_per_m * e_lo && n < b.center_per_m * e_hi)
                    .map(|b| b.gd_m3)
            });
            w.push(RoadPsdRow {
                spatial_frequency_per_m: n,
                gd_m3: g,
                band_gd_m3: band,
                fit_m3: d.fit.as_ref().map(|f| f.gd_n0_m3 * (n / N0_PER_M).powi(-2)),
                boundary_a_b_m3: line(Grade::A),
                boundary_b_c_m3: line(Grade::B),
                boundary_c_d_m3: line(Grade::C),
                boundary_d_e_m3: line(Grade::D),
                boundary_e_f_m3: line(Grade::E),
                boundary_f_g_m3: line(Grade::F),
                boundary_g_h_m3: line(Grade::G),
            });
        }
    }
    w.close()
}
