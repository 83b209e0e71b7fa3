//! Parquet tables: `indexes.parquet`, `timeseries.parquet`, `frequency.parquet`.
//!
//! Every field carries its unit and meaning in its metadata; every file carries the scenario
//! text, seeds and suspviz version in its key-value metadata. Strings are dictionary columns
//! (pandas categoricals); a diverged run's indexes are nulls, never NaN. Time series are
//! written block by block in row groups, so memory stays bounded.

use std::collections::HashMap;
use std::fs::File;
use std::path::Path;
use std::sync::Arc;

use anyhow::Context;
use arrow::array::{ArrayRef, BooleanArray, DictionaryArray, Float64Array, Int32Array, Int64Array, RecordBatch};
use arrow::datatypes::{DataType, Field, Int32Type, Schema, SchemaRef};
use parquet::arrow::ArrowWriter;
use parquet::basic::{Compression, ZstdLevel};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;

use crate::matching::{Outcome, Sink, StageResult, TraceGroup};
use crate::scenario::Scenario;
use crate::sink::file_metadata;
use crate::vehicle::{LinearCorner, Load, stationary_rms_on};

/// Column kinds used in the tables.
#[derive(Clone, Copy)]
pub enum Kind {
    /// Dictionary-encoded string (a pandas categorical).
    Cat,
    I32,
    I64,
    F64,
    /// Float64 that may be null (e.g. a diverged run's index).
    F64Null,
    Bool,
}

/// Name, kind, unit and meaning of one column.
pub type Spec = (&'static str, Kind, &'static str, &'static str);

fn schema(specs: &[Spec]) -> SchemaRef {
    let fields: Vec<Field> = specs
        .iter()
        .map(|&(name, kind, unit, meaning)| {
            let (dt, nullable) = match kind {
                Kind::Cat => (DataType::Dictionary(Box::new(DataType::Int32), Box::new(DataType::Utf8)), false),
                Kind::I32 => (DataType::Int32, false),
                Kind::I64 => (DataType::Int64, false),
                Kind::F64 => (DataType::Float64, false),
                Kind::F64Null => (DataType::Float64, true),
                Kind::Bool => (DataType::Boolean, false),
            };
            Field::new(name, dt, nullable)
                .with_metadata(HashMap::from([("unit".to_string(), unit.to_string()), ("description".to_string(), meaning.to_string())]))
        })
        .collect();
    Arc::new(Schema::new(fields))
}

/// A value of one cell while a batch is being assembled.
pub enum V {
    S(&'static str),
    I(i64),
    F(f64),
    N(Option<f64>),
    B(bool),
}

/// Assembles rows column-wise and writes them as record batches.
pub struct Table {
    specs: &'static [Spec],
    schema: SchemaRef,
    writer: ArrowWriter<File>,
    cols: Vec<Vec<V>>,
}

impl Table {
    pub fn create(path: &Path, specs: &'static [Spec], kv: Vec<KeyValue>) -> anyhow::Result<Self> {
        let schema = schema(specs);
        let mut props = WriterProperties::builder()
            .set_compression(Compression::ZSTD(ZstdLevel::try_new(3)?))
            .set_key_value_metadata(Some(kv))
            .set_max_row_group_row_count(Some(1 << 20));
        // Measured signals compress far better split into byte streams than dictionary-coded.
        for &(name, kind, ..) in specs {
            if matches!(kind, Kind::F64 | Kind::F64Null) {
                let col = parquet::schema::types::ColumnPath::from(name);
                props = props
                    .set_column_dictionary_enabled(col.clone(), false)
                    .set_column_encoding(col, parquet::basic::Encoding::BYTE_STREAM_SPLIT);
            }
        }
        let props = props.build();
        let file = File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
        let writer = ArrowWriter::try_new(file, schema.clone(), Some(props))?;
        Ok(Self { specs, schema, writer, cols: specs.iter().map(|_| Vec::new()).collect() })
    }

    pub fn push(&mut self, row: Vec<V>) {
        debug_assert_eq!(row.len(), self.specs.len());
        for (c, v) in self.cols.iter_mut().zip(row) {
            c.push(v);
        }
    }

    /// Writes the rows gathered so far as one batch.
    pub fn flush(&mut self) -> anyhow::Result<()> {
        if self.cols[0].is_empty() {
            return Ok(());
        }
        let arrays: Vec<ArrayRef> = self
            .specs
            .iter()
            .zip(self.cols.iter_mut())
            .map(|(spec, col)| {
                let col = std::mem::take(col);
                let a: ArrayRef = match spec.1 {
                    Kind::Cat => Arc::new(
                        col.iter()
                            .map(|v| if let V::S(s) = v { *s } else { unreachable!("string column") })
                            .collect::<DictionaryArray<Int32Type>>(),
                    ),
                    Kind::I32 => Arc::new(Int32Array::from_iter_values(col.iter().map(|v| if let V::I(i) = v { *i as i32 } else { unreachable!() }))),
                    Kind::I64 => Arc::new(Int64Array::from_iter_values(col.iter().map(|v| if let V::I(i) = v { *i } else { unreachable!() }))),
                    Kind::F64 => Arc::new(Float64Array::from_iter_values(col.iter().map(|v| if let V::F(f) = v { *f } else { unreachable!() }))),
                    Kind::F64Null => Arc::new(Float64Array::from_iter(col.iter().map(|v| match v {
                        V::N(f) => f.filter(|x| x.is_finite()),
                        V::F(f) => Some(*f).filter(|x| x.is_finite()),
                        _ => unreachable!(),
                    }))),
                    Kind::Bool => Arc::new(BooleanArray::from_iter(col.iter().map(|v| if let V::B(b) = v { Some(*b) } else { unreachable!() }))),
                };
                a
            })
            .collect();
        let batch = RecordBatch::try_new(self.schema.clone(), arrays)?;
        self.writer.write(&batch)?;
        Ok(())
    }

    pub fn close(mut self) -> anyhow::Result<()> {
        self.flush()?;
        self.writer.close()?;
        Ok(())
    }
}

pub const INDEX_COLUMNS: &[Spec] = &[
    ("stage", Kind::Cat, "", "matching stage: stiffness, damping, ratio or design"),
    ("point", Kind::I32, "", "sweep point number within the stage, from 0"),
    ("coefficient", Kind::F64, "-", "swept coefficient as given in the scenario (a for stiffness, b for damping, r for ratio)"),
    ("stiffness_n_per_mm", Kind::F64, "N/mm", "spring stiffness"),
    ("tension_damping_ns_per_mm", Kind::F64, "N*s/mm", "damping in tension (rebound)"),
    ("compression_damping_ns_per_mm", Kind::F64, "N*s/mm", "damping in compression (bump)"),
    ("ratio", Kind::F64, "-", "tension/compression damping ratio"),
    ("speed_kmh", Kind::F64, "km/h", "vehicle speed"),
    ("seed", Kind::I64, "", "road realisation seed"),
    ("index1", Kind::F64Null, "m/s2", "RMS sprung-mass acceleration, empty"),
    ("index2", Kind::F64Null, "m/s2", "RMS sprung-mass acceleration, full"),
    ("index3", Kind::F64Null, "-", "RMS tire dynamic load coefficient (zu - zr)/static tire deflection, empty"),
    ("index4", Kind::F64Null, "mm", "minimum suspension deformation max_t(zs - zu) - static deflection, empty (limit: < 0)"),
    ("index5", Kind::F64Null, "mm", "maximum suspension deformation min_t(zs - zu) - static deflection, full (limit: > -travel)"),
    ("index6", Kind::F64Null, "mm", "RMS suspension workspace zs - zu, empty"),
    ("index7", Kind::F64Null, "mm", "RMS suspension workspace zs - zu, full"),
    ("feasible", Kind::Bool, "", "this speed and seed meets every limit"),
    ("point_feasible", Kind::Bool, "", "the point meets every limit at every speed and seed"),
    ("start", Kind::Bool, "", "the stage's starting (reference) point"),
    ("chosen", Kind::Bool, "", "the stage's chosen point"),
    ("objective", Kind::F64Null, "-", "weighted Index1-3, each normalised by the starting point (mean over speeds and seeds); lower is better"),
    ("diverged", Kind::Bool, "", "the simulation blew up (NaN or inf): indexes are null and the point is infeasible"),
    ("peak_sprung_acceleration_empty_m_s2", Kind::F64Null, "m/s2", "max |sprung acceleration|, empty"),
    ("peak_sprung_acceleration_full_m_s2", Kind::F64Null, "m/s2", "max |sprung acceleration|, full"),
    ("peak_tire_load_coefficient_empty", Kind::F64Null, "-", "max |tire dynamic load coefficient|, empty"),
    ("peak_tire_load_coefficient_full", Kind::F64Null, "-", "max |tire dynamic load coefficient|, full"),
    ("time_off_ground_empty_s", Kind::F64Null, "s", "time with the tire load coefficient above 1, empty"),
    ("time_off_ground_full_s", Kind::F64Null, "s", "time with the tire load coefficient above 1, full"),
    ("weighted_rms_empty_m_s2", Kind::F64Null, "m/s2", "ISO 2631-1 Wk-weighted RMS sprung acceleration, empty"),
    ("weighted_rms_full_m_s2", Kind::F64Null, "m/s2", "ISO 2631-1 Wk-weighted RMS sprung acceleration, full"),
    ("vdv_empty_m_s175", Kind::F64Null, "m/s1.75", "ISO 2631-1 vibration dose value, empty"),
    ("vdv_full_m_s175", Kind::F64Null, "m/s1.75", "ISO 2631-1 vibration dose value, full"),
    ("crest_factor_empty", Kind::F64Null, "-", "crest factor of the weighted acceleration (peak/RMS), empty"),
    ("crest_factor_full", Kind::F64Null, "-", "crest factor of the weighted acceleration (peak/RMS), full"),
];

pub const TIMESERIES_COLUMNS: &[Spec] = &[
    ("stage", Kind::Cat, "", "matching stage"),
    ("point", Kind::I32, "", "sweep point number within the stage"),
    ("role", Kind::Cat, "", "start, chosen, start+chosen, or empty for other points"),
    ("speed_kmh", Kind::F64, "km/h", "vehicle speed"),
    ("seed", Kind::I64, "", "road realisation seed"),
    ("load", Kind::Cat, "", "empty or full"),
    ("t_s", Kind::F64, "s", "time"),
    ("road_mm", Kind::F64, "mm", "road displacement under the tire"),
    ("sprung_displacement_mm", Kind::F64, "mm", "sprung mass displacement from static equilibrium, upward positive"),
    ("unsprung_displacement_mm", Kind::F64, "mm", "unsprung mass displacement from static equilibrium, upward positive"),
    ("sprung_acceleration_m_s2", Kind::F64, "m/s2", "sprung mass acceleration"),
    ("suspension_deformation_mm", Kind::F64, "mm", "zs - zu - static deflection (negative in compression; limits 0 and -travel)"),
    ("tire_load_coefficient", Kind::F64, "-", "(zu - zr)/static tire deflection; above 1 the tire leaves the ground"),
];

pub const FREQUENCY_COLUMNS: &[Spec] = &[
    ("stage", Kind::Cat, "", "matching stage"),
    ("point", Kind::I32, "", "sweep point number within the stage"),
    ("load", Kind::Cat, "", "empty or full"),
    ("speed_kmh", Kind::F64, "km/h", "vehicle speed (for the Lyapunov estimates only)"),
    ("stiffness_n_per_mm", Kind::F64, "N/mm", "spring stiffness"),
    ("tension_damping_ns_per_mm", Kind::F64, "N*s/mm", "damping in tension"),
    ("compression_damping_ns_per_mm", Kind::F64, "N*s/mm", "damping in compression"),
    ("equivalent_damping_ns_per_mm", Kind::F64, "N*s/mm", "arithmetic mean of tension and compression damping (the linear equivalent)"),
    ("partial_frequency_hz", Kind::F64, "Hz", "sqrt(ks/ms)/2pi"),
    ("partial_damping_ratio", Kind::F64, "-", "c/(2 sqrt(ks ms))"),
    ("body_frequency_hz", Kind::F64, "Hz", "body mode undamped natural frequency |lambda|/2pi (complex modal analysis)"),
    ("body_damping_ratio", Kind::F64, "-", "body mode damping ratio -Re(lambda)/|lambda| (>= 1 when overdamped)"),
    ("body_overdamped", Kind::Bool, "", "the body mode has real eigenvalues"),
    ("wheel_hop_frequency_hz", Kind::F64, "Hz", "wheel-hop mode undamped natural frequency"),
    ("wheel_hop_damping_ratio", Kind::F64, "-", "wheel-hop mode damping ratio"),
    ("wheel_hop_overdamped", Kind::Bool, "", "the wheel-hop mode has real eigenvalues"),
    ("lyapunov_rms_sprung_acceleration_m_s2", Kind::F64Null, "m/s2", "stationary RMS sprung acceleration on the random part of the road (linear, equivalent damping); null on deterministic roads"),
    ("lyapunov_rms_workspace_mm", Kind::F64Null, "mm", "stationary RMS suspension workspace (as above)"),
    ("lyapunov_rms_tire_load_coefficient", Kind::F64Null, "-", "stationary RMS tire dynamic load coefficient (as above)"),
];

/// Writes the three tables.
pub struct ParquetSink {
    indexes: Option<Table>,
    timeseries: Option<Table>,
    frequency: Option<Table>,
}

impl ParquetSink {
    pub fn create(dir: &Path, scenario: &Scenario, with_timeseries: bool) -> anyhow::Result<Self> {
        let kv = || file_metadata(scenario).into_iter().map(|(k, v)| KeyValue::new(k.to_string(), v)).collect::<Vec<_>>();
        Ok(Self {
            indexes: Some(Table::create(&dir.join("indexes.parquet"), INDEX_COLUMNS, kv())?),
            timeseries: if with_timeseries { Some(Table::create(&dir.join("timeseries.parquet"), TIMESERIES_COLUMNS, kv())?) } else { None },
            frequency: Some(Table::create(&dir.join("frequency.parquet"), FREQUENCY_COLUMNS, kv())?),
        })
    }
}

fn nullable(diverged: bool, v: f64) -> V {
    V::N(if diverged { None } else { Some(v) })
}

impl Sink for ParquetSink {
    fn trace(&mut self, g: &TraceGroup) -> anyhow::Result<()> {
        let Some(t) = self.timeseries.as_mut() else { return Ok(()) };
        let b = g.block;
        for (run, tr) in g.runs.iter().zip(&b.runs) {
            for j in 0..b.t_s.len() {
                t.push(vec![
                    V::S(run.stage.as_str()),
                    V::I(run.point as i64),
                    V::S(run.role),
                    V::F(g.speed_kmh),
                    V::I(g.seed as i64),
                    V::S(run.load.as_str()),
                    V::F(b.t_s[j]),
                    V::F(b.road_m[j] * 1e3),
                    V::F(tr.sprung_m[j] * 1e3),
                    V::F(tr.unsprung_m[j] * 1e3),
                    V::F(tr.sprung_acceleration_m_s2[j]),
                    V::F(tr.deformation_m[j] * 1e3),
                    V::F(tr.tire_load_coefficient[j]),
                ]);
            }
        }
        if t.cols[0].len() >= 1 << 16 {
            t.flush()?;
        }
        Ok(())
    }

    fn stage(&mut self, scenario: &Scenario, st: &StageResult) -> anyhow::Result<()> {
        let t = self.indexes.as_mut().expect("open until finish");
        for p in &st.points {
            let s = &p.suspension;
            for c in &p.cells {
                let ix = crate::indexes::engineering_units(&c.indexes);
                let d = c.diverged;
                let meets = !d
                    && ix[3] < 0.0
                    && ix[4] > -scenario.travel_limit_m * 1e3
                    && scenario.tire_load_cap.is_none_or(|cap| ix[2] < cap);
                let mut row = vec![
                    V::S(st.stage.as_str()),
                    V::I(p.index as i64),
                    V::F(p.coefficient),
                    V::F(s.stiffness_n_per_m / 1e3),
                    V::F(s.tension_damping_ns_per_m / 1e3),
                    V::F(s.compression_damping_ns_per_m / 1e3),
                    V::F(s.ratio()),
                    V::F(c.speed_kmh),
                    V::I(c.seed as i64),
                ];
                row.extend(ix.iter().map(|&x| nullable(d, x)));
                row.extend([
                    V::B(meets),
                    V::B(p.feasible),
                    V::B(p.index == st.start),
                    V::B(p.index == st.chosen),
                    V::N(Some(p.objective)),
                    V::B(d),
                ]);
                let (e, f) = (&c.empty, &c.full);
                row.extend(
                    [
                        e.peak_sprung_acceleration_m_s2,
                        f.peak_sprung_acceleration_m_s2,
                        e.peak_tire_load_coefficient,
                        f.peak_tire_load_coefficient,
                        e.time_off_ground_s,
                        f.time_off_ground_s,
                        e.weighted_rms_m_s2,
                        f.weighted_rms_m_s2,
                        e.vdv_m_s175,
                        f.vdv_m_s175,
                        e.crest_factor,
                        f.crest_factor,
                    ]
                    .map(|x| nullable(d, x)),
                );
                t.push(row);
            }
        }
        t.flush()?;

        let t = self.frequency.as_mut().expect("open until finish");
        for p in &st.points {
            let s = &p.suspension;
            for load in Load::BOTH {
                let corner = LinearCorner::new(&scenario.vehicle, s, load);
                let f = corner.summary();
                for &speed in &scenario.speeds_kmh {
                    let ly = stationary_rms_on(&scenario.road, &corner, speed / 3.6);
                    t.push(vec![
                        V::S(st.stage.as_str()),
                        V::I(p.index as i64),
                        V::S(load.as_str()),
                        V::F(speed),
                        V::F(s.stiffness_n_per_m / 1e3),
                        V::F(s.tension_damping_ns_per_m / 1e3),
                        V::F(s.compression_damping_ns_per_m / 1e3),
                        V::F(s.equivalent_damping_ns_per_m() / 1e3),
                        V::F(f.partial_frequency_hz),
                        V::F(f.partial_damping_ratio),
                        V::F(f.modes.body.frequency_hz),
                        V::F(f.modes.body.damping_ratio),
                        V::B(f.modes.body.overdamped),
                        V::F(f.modes.wheel_hop.frequency_hz),
                        V::F(f.modes.wheel_hop.damping_ratio),
                        V::B(f.modes.wheel_hop.overdamped),
                        V::N(ly.map(|l| l.sprung_acceleration_m_s2)),
                        V::N(ly.map(|l| l.workspace_m * 1e3)),
                        V::N(ly.map(|l| l.tire_load_coefficient)),
                    ]);
                }
            }
        }
        t.flush()
    }

    fn finish(&mut self, _scenario: &Scenario, _outcome: &Outcome) -> anyhow::Result<()> {
        for t in [self.indexes.take(), self.timeseries.take(), self.frequency.take()].into_iter().flatten() {
            t.close()?;
        }
        Ok(())
    }
}
