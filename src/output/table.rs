//! The table schema: each column of `indexes.parquet`, `frequency.parquet` and
//! `timeseries.parquet` is declared once, as a field of a row struct with its unit and
//! meaning. The declaration gives the Arrow type, the field metadata, the writer (row structs
//! → record batches) and the reader (record batches → row structs), so a column cannot land
//! under another name or type, and the writer and the reader cannot drift apart.

use std::collections::HashMap;
use std::fs::File;
use std::path::Path;
use std::sync::Arc;

use anyhow::Context;
use arrow::array::{
    Array, ArrayRef, AsArray, BooleanArray, DictionaryArray, Float64Array, Int32Array, Int64Array,
    RecordBatch, StringArray,
};
use arrow::datatypes::{DataType, Field, Float64Type, Int32Type, Int64Type, Schema, SchemaRef};
use parquet::arrow::ArrowWriter;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::basic::{Compression, ZstdLevel};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;

use crate::damage::Signal;
use crate::error::UsageError;
use crate::method::indexes::INDEX_INFO;
use crate::method::plan::{Role, Stage};
use crate::vehicle::two_axle::ModeLabel;
use crate::vehicle::{Axle, Load};

/// A Rust type a column can hold.
pub trait ColumnType: Sized + Default + 'static {
    fn data_type() -> DataType;
    /// Nulls allowed (a diverged run's indexes, a Lyapunov estimate on a deterministic road).
    const NULLABLE: bool = false;
    /// Floats: byte-stream-split encoding (measured signals compress far better so).
    const FLOAT: bool = false;
    fn build<'a>(values: impl ExactSizeIterator<Item = &'a Self>) -> ArrayRef;
    /// The column's values, or `None` when the array is of another type (or holds a null
    /// where none is allowed, or a string that is not one of the type's names).
    fn read(array: &dyn Array) -> Option<Vec<Self>>;
}

/// Plain numbers: never null.
macro_rules! primitive {
    ($($t:ty => $arrow:ty, $array:ty, $dt:ident, $float:expr);*) => {$(
        impl ColumnType for $t {
            fn data_type() -> DataType {
                DataType::$dt
            }
            const FLOAT: bool = $float;
            fn build<'a>(values: impl ExactSizeIterator<Item = &'a Self>) -> ArrayRef {
                Arc::new(<$array>::from_iter_values(values.copied()))
            }
            fn read(array: &dyn Array) -> Option<Vec<Self>> {
                let a = array.as_primitive_opt::<$arrow>()?;
                (a.null_count() == 0).then(|| a.values().to_vec())
            }
        }
    )*};
}
primitive!(f64 => Float64Type, Float64Array, Float64, true; i32 => Int32Type, Int32Array, Int32, false; i64 => Int64Type, Int64Array, Int64, false);

/// A float that may be null; NaN and inf are written as nulls, never as values.
impl ColumnType for Option<f64> {
    fn data_type() -> DataType {
        DataType::Float64
    }
    const NULLABLE: bool = true;
    const FLOAT: bool = true;
    fn build<'a>(values: impl ExactSizeIterator<Item = &'a Self>) -> ArrayRef {
        Arc::new(Float64Array::from_iter(
            values.map(|v| v.filter(|x| x.is_finite())),
        ))
    }
    fn read(array: &dyn Array) -> Option<Vec<Self>> {
        Some(array.as_primitive_opt::<Float64Type>()?.iter().collect())
    }
}

impl ColumnType for bool {
    fn data_type() -> DataType {
        DataType::Boolean
    }
    fn build<'a>(values: impl ExactSizeIterator<Item = &'a Self>) -> ArrayRef {
        Arc::new(BooleanArray::from_iter(values.map(|b| Some(*b))))
    }
    fn read(array: &dyn Array) -> Option<Vec<Self>> {
        let a = array.as_boolean_opt()?;
        (a.null_count() == 0).then(|| a.values().iter().collect())
    }
}

/// Enums written as dictionary-encoded strings (pandas categoricals). The dictionary holds
/// the names that occur, in the order they first occur (as Arrow's dictionary builder does),
/// found by the variant's number rather than by hashing the name.
macro_rules! categorical {
    ($($t:ty: $variants:expr),*) => {$(
        impl ColumnType for $t {
            fn data_type() -> DataType {
                DataType::Dictionary(Box::new(DataType::Int32), Box::new(DataType::Utf8))
            }
            fn build<'a>(values: impl ExactSizeIterator<Item = &'a Self>) -> ArrayRef {
                let mut key_of = [-1i32; $variants];
                let mut names: Vec<&'static str> = Vec::new();
                let mut keys = Vec::with_capacity(values.len());
                for v in values {
                    let slot = &mut key_of[*v as usize];
                    if *slot < 0 {
                        *slot = names.len() as i32;
                        names.push(v.as_str());
                    }
                    keys.push(*slot);
                }
                let dict = DictionaryArray::<Int32Type>::try_new(Int32Array::from(keys), Arc::new(StringArray::from(names)))
                    .expect("every key indexes the dictionary");
                Arc::new(dict)
            }
            fn read(array: &dyn Array) -> Option<Vec<Self>> {
                let d = array.as_dictionary_opt::<Int32Type>()?;
                let names = d.values().as_string_opt::<i32>()?;
                let parsed: Vec<Option<Self>> = names.iter().map(|n| n.and_then(<$t>::parse)).collect();
                d.keys().iter().map(|k| parsed.get(k? as usize).copied().flatten()).collect()
            }
        }
    )*};
}
categorical!(Stage: Stage::ALL.len(), Load: Load::BOTH.len(), Role: Role::ALL.len(), ModeLabel: ModeLabel::ALL.len(), Signal: Signal::ALL.len());

/// A corner's axle, written as a dictionary-encoded string like the enums above, null for the
/// quarter car's one corner (which is on no named axle).
impl ColumnType for Option<Axle> {
    fn data_type() -> DataType {
        DataType::Dictionary(Box::new(DataType::Int32), Box::new(DataType::Utf8))
    }
    const NULLABLE: bool = true;
    fn build<'a>(values: impl ExactSizeIterator<Item = &'a Self>) -> ArrayRef {
        let mut key_of = [-1i32; Axle::ALL.len()];
        let mut names: Vec<&'static str> = Vec::new();
        let mut keys = Vec::with_capacity(values.len());
        for v in values {
            keys.push(v.map(|a| {
                let slot = &mut key_of[a as usize];
                if *slot < 0 {
                    *slot = names.len() as i32;
                    names.push(a.as_str());
                }
                *slot
            }));
        }
        let dict = DictionaryArray::<Int32Type>::try_new(
            Int32Array::from(keys),
            Arc::new(StringArray::from(names)),
        )
        .expect("every key indexes the dictionary");
        Arc::new(dict)
    }
    fn read(array: &dyn Array) -> Option<Vec<Self>> {
        if array.data_type() == &DataType::Null {
            return Some(vec![None; array.len()]);
        }
        let d = array.as_dictionary_opt::<Int32Type>()?;
        let names = d.values().as_string_opt::<i32>()?;
        let parsed: Vec<Option<Axle>> = names.iter().map(|n| n.and_then(Axle::parse)).collect();
        d.keys()
            .iter()
            .map(|k| match k {
                None => Some(None),
                Some(k) => parsed.get(k as usize).copied().flatten().map(Some),
            })
            .collect()
    }
}

/// One column: its declaration and the functions that move it between rows and arrays.
pub struct Column<R> {
    pub name: &'static str,
    pub unit: &'static str,
    pub description: &'static str,
    pub data_type: fn() -> DataType,
    pub nullable: bool,
    pub float: bool,
    pub build: fn(&[R]) -> ArrayRef,
    pub read: fn(&mut [R], &dyn Array) -> Option<()>,
}

/// Declares a row struct and its columns, in table order, each once: `field: Type, unit,
/// description;`.
macro_rules! table {
    ($(#[$doc:meta])* $Row:ident, $COLUMNS:ident { $( $field:ident : $ty:ty, $unit:expr, $desc:expr; )* }) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Default, PartialEq)]
        pub struct $Row { $( pub $field: $ty, )* }

        pub const $COLUMNS: &[Column<$Row>] = &[ $( Column {
            name: stringify!($field),
            unit: $unit,
            description: $desc,
            data_type: <$ty as ColumnType>::data_type,
            nullable: <$ty as ColumnType>::NULLABLE,
            float: <$ty as ColumnType>::FLOAT,
            build: |rows| <$ty as ColumnType>::build(rows.iter().map(|r| &r.$field)),
            read: |rows, array| {
                let values = <$ty as ColumnType>::read(array)?;
                for (r, v) in rows.iter_mut().zip(values) {
                    r.$field = v;
                }
                Some(())
            },
        }, )* ];
    };
}

const I: [crate::method::indexes::IndexInfo; 7] = INDEX_INFO;

table! {
    /// A row of `indexes.parquet`: one stage × point × speed × seed.
    IndexRow, INDEX_COLUMNS {
        stage: Stage, "", "matching stage: stiffness, damping, ratio or design";
        point: i32, "", "sweep point number within the stage, from 0";
        coefficient: f64, "-", "swept coefficient as given in the scenario (a for stiffness, b for damping, r for ratio)";
        stiffness_n_per_mm: f64, "N/mm", "spring stiffness";
        tension_damping_ns_per_mm: f64, "N*s/mm", "damping in tension (rebound)";
        compression_damping_ns_per_mm: f64, "N*s/mm", "damping in compression (bump)";
        ratio: f64, "-", "tension/compression damping ratio";
        speed_kmh: f64, "km/h", "vehicle speed";
        seed: i64, "", "road realisation seed";
        index1: Option<f64>, I[0].unit, I[0].description;
        index2: Option<f64>, I[1].unit, I[1].description;
        index3: Option<f64>, I[2].unit, I[2].description;
        index4: Option<f64>, I[3].unit, I[3].description;
        index5: Option<f64>, I[4].unit, I[4].description;
        index6: Option<f64>, I[5].unit, I[5].description;
        index7: Option<f64>, I[6].unit, I[6].description;
        feasible: bool, "", "this speed and seed meets every limit";
        point_feasible: bool, "", "the point meets every limit at every speed and seed";
        start: bool, "", "the stage's starting (reference) point";
        chosen: bool, "", "the stage's chosen point";
        objective: Option<f64>, "-", "weighted Index1-3, each normalised by the starting point (mean over speeds and seeds); lower is better";
        diverged: bool, "", "the simulation blew up (NaN or inf): indexes are null and the point is infeasible";
        peak_sprung_acceleration_empty_m_s2: Option<f64>, "m/s2", "max |sprung acceleration|, empty";
        peak_sprung_acceleration_full_m_s2: Option<f64>, "m/s2", "max |sprung acceleration|, full";
        peak_tire_load_coefficient_empty: Option<f64>, "-", "max |tire dynamic load coefficient|, empty";
        peak_tire_load_coefficient_full: Option<f64>, "-", "max |tire dynamic load coefficient|, full";
        time_off_ground_empty_s: Option<f64>, "s", "time with the tire load coefficient above 1, empty";
        time_off_ground_full_s: Option<f64>, "s", "time with the tire load coefficient above 1, full";
        weighted_rms_empty_m_s2: Option<f64>, "m/s2", "ISO 2631-1 Wk-weighted RMS sprung acceleration, empty";
        weighted_rms_full_m_s2: Option<f64>, "m/s2", "ISO 2631-1 Wk-weighted RMS sprung acceleration, full";
        vdv_empty_m_s175: Option<f64>, "m/s1.75", "ISO 2631-1 vibration dose value, empty";
        vdv_full_m_s175: Option<f64>, "m/s1.75", "ISO 2631-1 vibration dose value, full";
        crest_factor_empty: Option<f64>, "-", "crest factor of the weighted acceleration (peak/RMS), empty";
        crest_factor_full: Option<f64>, "-", "crest factor of the weighted acceleration (peak/RMS), full";
        bump_stop_contact_empty_s: Option<f64>, "s", "time in bump-stop contact, empty (null: no [bump_stop])";
        bump_stop_contact_full_s: Option<f64>, "s", "time in bump-stop contact, full (null: no [bump_stop])";
        peak_bump_stop_force_empty_n: Option<f64>, "N", "peak bump-stop force, empty (null: no [bump_stop])";
        peak_bump_stop_force_full_n: Option<f64>, "N", "peak bump-stop force, full (null: no [bump_stop])";
        rebound_stop_contact_empty_s: Option<f64>, "s", "time in rebound-stop contact, empty (null: no [rebound_stop])";
        rebound_stop_contact_full_s: Option<f64>, "s", "time in rebound-stop contact, full (null: no [rebound_stop])";
        peak_rebound_stop_force_empty_n: Option<f64>, "N", "peak rebound-stop force, empty (null: no [rebound_stop])";
        peak_rebound_stop_force_full_n: Option<f64>, "N", "peak rebound-stop force, full (null: no [rebound_stop])";
        peak_tire_force_empty_n: Option<f64>, "N", "peak total tire force (static + dynamic), empty (null: the paper's linear model)";
        peak_tire_force_full_n: Option<f64>, "N", "peak total tire force (static + dynamic), full (null: the paper's linear model)";
        y_coefficient: Option<f64>, "", "stage map: the y coefficient (coefficient holds the x one); null on the other stages";
        seed_share: Option<f64>, "-", "share of the seeds meeting every limit, at the point's worst speed (the point is feasible when it is at least the scenario's feasible_share); null in a shard's table, before the merge";
        axle: Option<Axle>, "", "the axle of the corner the row describes (front, rear); null for the quarter car's one corner";
        rms_pitch_acceleration_empty_rad_s2: Option<f64>, "rad/s2", "two-axle vehicle: RMS pitch acceleration of the body, empty (null: the quarter car)";
        rms_pitch_acceleration_full_rad_s2: Option<f64>, "rad/s2", "two-axle vehicle: RMS pitch acceleration of the body, full";
        seat_weighted_rms_empty_m_s2: Option<f64>, "m/s2", "ISO 2631-1 a_w (Wk) at the seat, empty (null: no seat)";
        seat_weighted_rms_full_m_s2: Option<f64>, "m/s2", "ISO 2631-1 a_w (Wk) at the seat, full (null: no seat)";
        seat_vdv_empty_m_s175: Option<f64>, "m/s1.75", "vibration dose value at the seat, empty";
        seat_vdv_full_m_s175: Option<f64>, "m/s1.75", "vibration dose value at the seat, full";
        seat_crest_factor_empty: Option<f64>, "-", "crest factor of the seat's weighted acceleration, empty";
        seat_crest_factor_full: Option<f64>, "-", "crest factor of the seat's weighted acceleration, full";
        seat_effective_amplitude_empty_pct: Option<f64>, "%", "SEAT: the seat's a_w over the a_w of the floor it is mounted on, empty";
        seat_effective_amplitude_full_pct: Option<f64>, "%", "SEAT: the seat's a_w over the a_w of the floor it is mounted on, full";
        seat_travel_rms_empty_mm: Option<f64>, "mm", "RMS seat travel (seat - floor), empty";
        seat_travel_rms_full_mm: Option<f64>, "mm", "RMS seat travel (seat - floor), full";
        seat_travel_peak_empty_mm: Option<f64>, "mm", "peak |seat travel|, empty";
        seat_travel_peak_full_mm: Option<f64>, "mm", "peak |seat travel|, full";
        floor_weighted_rms_empty_m_s2: Option<f64>, "m/s2", "ISO 2631-1 a_w of the floor under the seat (the body at the seat's mount), empty";
        floor_weighted_rms_full_m_s2: Option<f64>, "m/s2", "ISO 2631-1 a_w of the floor under the seat, full";
        sweep_axle: Option<Axle>, "", "two-axle matching: the axle whose parameter the row's sweep varies (the axle column is the corner the row describes); null for a design and the quarter car";
        cg_rms_acceleration_empty_m_s2: Option<f64>, "m/s2", "two-axle vehicle: RMS vertical acceleration of the body at the sprung mass's centre of gravity, empty (the comfort of objective = \"body\")";
        cg_rms_acceleration_full_m_s2: Option<f64>, "m/s2", "two-axle vehicle: RMS vertical acceleration of the body at the centre of gravity, full";
        suspension_damage_empty_per_km: Option<f64>, "1/km", "[damage]: pseudo-damage per km of the suspension force's rainflow cycles, sum of n (dF/1 kN)^m, empty (null: not counted)";
        suspension_damage_full_per_km: Option<f64>, "1/km", "[damage]: pseudo-damage per km of the suspension force, full";
        tire_damage_empty_per_km: Option<f64>, "1/km", "[damage]: pseudo-damage per km of the tire force's rainflow cycles, empty (null: not counted)";
        tire_damage_full_per_km: Option<f64>, "1/km", "[damage]: pseudo-damage per km of the tire force, full";
        suspension_damage_ratio_empty: Option<f64>, "-", "[damage]: the suspension force's damage per km over the initial selection's at the same speed and seed (with speed_shares: the share-weighted damage over the initial selection's, this seed), empty (what limits.relative_damage caps; null in a shard's table, before the merge)";
        suspension_damage_ratio_full: Option<f64>, "-", "[damage]: the suspension force's damage over the initial selection's, full";
        tire_damage_ratio_empty: Option<f64>, "-", "[damage]: the tire force's damage over the initial selection's, empty";
        tire_damage_ratio_full: Option<f64>, "-", "[damage]: the tire force's damage over the initial selection's, full";
        suspension_damage_duty_empty_per_km: Option<f64>, "1/km", "[damage] speed_shares: the point's suspension-force damage per km over its speeds, share-weighted, this seed, empty (the same on every speed's row; null without speed_shares)";
        suspension_damage_duty_full_per_km: Option<f64>, "1/km", "[damage] speed_shares: the point's share-weighted suspension-force damage per km, full";
        tire_damage_duty_empty_per_km: Option<f64>, "1/km", "[damage] speed_shares: the point's share-weighted tire-force damage per km, empty";
        tire_damage_duty_full_per_km: Option<f64>, "1/km", "[damage] speed_shares: the point's share-weighted tire-force damage per km, full";
        damper_scale: Option<f64>, "-", "measured damper: the curve's scale as ordered, the geometric mean of rebound's and compression's (the damping columns are its c_t, c_c at the rating velocity; null: the damper is given by coefficients)";
        damper_rebound_scale: Option<f64>, "-", "measured damper: the rebound side's scale";
        damper_compression_scale: Option<f64>, "-", "measured damper: the compression side's scale";
        spring_scale: Option<f64>, "-", "measured spring: the force's scale as ordered (stiffness_n_per_mm is the scale times the curve's tangent rate at its own full-load rest; null: the spring is given by its rate)";
        spring_tangent_rate_full_n_per_mm: Option<f64>, "N/mm", "measured spring: the tangent rate of the scaled spring at its full-load static deflection";
        spring_static_deflection_full_mm: Option<f64>, "mm", "measured spring: the scaled spring's static deflection under full load";
    }
}

impl IndexRow {
    /// Index1–7 in table units (`None`: null).
    pub fn indexes(&self) -> [Option<f64>; 7] {
        [
            self.index1,
            self.index2,
            self.index3,
            self.index4,
            self.index5,
            self.index6,
            self.index7,
        ]
    }

    /// The measured parts' columns of a row of the corner of `v` at design `d`, as the
    /// report orders them (docs/model.md §8.10); null where the part is given by coefficients.
    pub(super) fn set_order(
        &mut self,
        v: &crate::vehicle::Vehicle,
        d: &crate::vehicle::Suspension,
    ) {
        let Some(o) = crate::report::view::corner::AsOrdered::of(v, d) else {
            return;
        };
        if let Some(dm) = o.damper {
            self.damper_scale = Some(dm.scale);
            self.damper_rebound_scale = Some(dm.rebound_scale);
            self.damper_compression_scale = Some(dm.compression_scale);
        }
        if let Some(s) = o.spring {
            self.spring_scale = Some(s.scale);
            self.spring_tangent_rate_full_n_per_mm = Some(s.tangent_rate_full_n_per_mm);
            self.spring_static_deflection_full_mm = Some(s.static_deflection_full_mm);
        }
    }
}

table! {
    /// A row of `timeseries.parquet`: one sample of one traced run.
    TimeSeriesRow, TIMESERIES_COLUMNS {
        stage: Stage, "", "matching stage";
        point: i32, "", "sweep point number within the stage";
        role: Role, "", "start, chosen, start+chosen, or empty for other points";
        speed_kmh: f64, "km/h", "vehicle speed";
        seed: i64, "", "road realisation seed";
        load: Load, "", "empty or full";
        t_s: f64, "s", "time";
        road_mm: f64, "mm", "road displacement under the tire";
        sprung_displacement_mm: f64, "mm", "sprung mass displacement from static equilibrium, upward positive";
        unsprung_displacement_mm: f64, "mm", "unsprung mass displacement from static equilibrium, upward positive";
        sprung_acceleration_m_s2: f64, "m/s2", "sprung mass acceleration";
        suspension_deformation_mm: f64, "mm", "zs - zu - static deflection (negative in compression; limits 0 and -travel)";
        tire_load_coefficient: f64, "-", "(zu - zr)/static tire deflection; above 1 the tire leaves the ground (with [tire] lift_off: (W - tire force)/W, at most 1)";
        bump_stop_force_n: Option<f64>, "N", "bump-stop force, pushing the masses apart (null: no [bump_stop])";
        rebound_stop_force_n: Option<f64>, "N", "rebound-stop force, pulling the masses together (null: no [rebound_stop])";
        tire_force_n: Option<f64>, "N", "total tire force W + kt (zr - zu) + ct (zr' - zu'), 0 off the ground with lift-off (null: the paper's linear model)";
        axle: Option<Axle>, "", "the axle of the corner the row describes (front, rear); null for the quarter car's one corner";
        pitch_mrad: Option<f64>, "mrad", "two-axle: body pitch from static equilibrium, nose up positive (null: quarter car)";
        pitch_acceleration_rad_s2: Option<f64>, "rad/s2", "two-axle: body pitch acceleration (null: quarter car)";
        seat_displacement_mm: Option<f64>, "mm", "two-axle with a seat: seat displacement from static equilibrium, upward positive (null otherwise)";
        seat_acceleration_m_s2: Option<f64>, "m/s2", "two-axle with a seat: seat acceleration, unweighted (null otherwise)";
        seat_floor_acceleration_m_s2: Option<f64>, "m/s2", "two-axle with a seat: the body's acceleration at the seat's mount (null otherwise)";
        seat_travel_mm: Option<f64>, "mm", "two-axle with a seat: seat minus floor, from static equilibrium (null otherwise)";
        sweep_axle: Option<Axle>, "", "two-axle matching: the axle whose parameter the row's sweep varies; null for a design and the quarter car";
        suspension_force_n: Option<f64>, "N", "what the spring, damper and stops put into the body's mount, positive in extension (the force [damage] counts; null: the paper's linear model without [damage])";
    }
}

table! {
    /// A row of `spectra.parquet`: one range bin of one counted force of one traced run
    /// (docs/model.md §11.4).
    SpectrumRow, SPECTRUM_COLUMNS {
        stage: Stage, "", "matching stage";
        point: i32, "", "sweep point number within the stage";
        role: Role, "", "start, chosen or start+chosen: the traced points";
        speed_kmh: f64, "km/h", "vehicle speed";
        seed: i64, "", "road realisation seed";
        load: Load, "", "empty or full";
        signal: Signal, "", "the force counted: suspension_force (into the body's mount) or tire_force (the wheel's vertical load)";
        range_low_kn: f64, "kN", "the bin's lower edge: cycles of a range in [range_low_kn, range_high_kn)";
        range_high_kn: f64, "kN", "the bin's upper edge";
        cycles: f64, "-", "rainflow cycles in the bin over the run after the warm-up, every step (a half cycle counts 0.5)";
        cycles_per_km: f64, "1/km", "the bin's cycles per km driven";
        exceedance_per_km: f64, "1/km", "cycles per km of a range at least range_low_kn: the cumulative exceedance diagram's ordinate";
        axle: Option<Axle>, "", "a two-axle vehicle: the corner whose force is counted, front or rear (null: the quarter car)";
    }
}

table! {
    /// A row of `frequency.parquet`: one stage × point × load × speed.
    FrequencyRow, FREQUENCY_COLUMNS {
        stage: Stage, "", "matching stage";
        point: i32, "", "sweep point number within the stage";
        load: Load, "", "empty or full";
        speed_kmh: f64, "km/h", "vehicle speed (for the Lyapunov estimates only)";
        stiffness_n_per_mm: f64, "N/mm", "spring stiffness";
        tension_damping_ns_per_mm: f64, "N*s/mm", "damping in tension";
        compression_damping_ns_per_mm: f64, "N*s/mm", "damping in compression";
        equivalent_damping_ns_per_mm: f64, "N*s/mm", "arithmetic mean of tension and compression damping (the linear equivalent)";
        partial_frequency_hz: f64, "Hz", "sqrt(ks/ms)/2pi";
        partial_damping_ratio: f64, "-", "c/(2 sqrt(ks ms))";
        body_frequency_hz: f64, "Hz", "body mode undamped natural frequency |lambda|/2pi (complex modal analysis)";
        body_damping_ratio: f64, "-", "body mode damping ratio -Re(lambda)/|lambda| (>= 1 when overdamped)";
        body_overdamped: bool, "", "the body mode has real eigenvalues";
        wheel_hop_frequency_hz: f64, "Hz", "wheel-hop mode undamped natural frequency";
        wheel_hop_damping_ratio: f64, "-", "wheel-hop mode damping ratio";
        wheel_hop_overdamped: bool, "", "the wheel-hop mode has real eigenvalues";
        lyapunov_rms_sprung_acceleration_m_s2: Option<f64>, "m/s2", "stationary RMS sprung acceleration on the random part of the road (linear, equivalent damping); null on deterministic roads";
        lyapunov_rms_workspace_mm: Option<f64>, "mm", "stationary RMS suspension workspace (as above)";
        lyapunov_rms_tire_load_coefficient: Option<f64>, "-", "stationary RMS tire dynamic load coefficient (as above)";
    }
}

table! {
    /// A row of a two-axle vehicle's `frequency.parquet`: one load × mode, with the load's
    /// vehicle figures on every row.
    ModeRow, MODE_COLUMNS {
        load: Load, "", "empty or full";
        mode: ModeLabel, "", "bounce, pitch, front_wheel_hop, rear_wheel_hop or seat: the coordinate that moves most in the mode (by kinetic energy)";
        frequency_hz: f64, "Hz", "undamped natural frequency |lambda|/2pi (equivalent symmetric damping)";
        damping_ratio: f64, "-", "-Re(lambda)/|lambda| (>= 1 when overdamped)";
        overdamped: bool, "", "the mode's eigenvalues are real";
        share: f64, "-", "the labelled coordinate's share of the mode's kinetic energy";
        node_from_front_axle_m: Option<f64>, "m", "bounce and pitch: where the body does not move (oscillation centre), from the front axle, rearwards positive; null for the other modes";
        sprung_mass_kg: f64, "kg", "the whole sprung mass (seat included): axle loads less the unsprung masses";
        cg_from_front_axle_m: f64, "m", "its centre of gravity from the front axle";
        pitch_inertia_kg_m2: f64, "kg*m2", "its pitch inertia m r^2 about its centre of gravity";
        dynamic_index: f64, "-", "Olley's dynamic index r^2/(a b)";
        front_partial_frequency_hz: f64, "Hz", "front corner's partial frequency sqrt(k/m) with its sprung mass per corner";
        rear_partial_frequency_hz: f64, "Hz", "rear corner's partial frequency";
        frequency_ratio: f64, "-", "rear over front partial frequency (Olley: slightly above 1)";
    }
}

table! {
    /// A row of a two-axle vehicle's `transmissibility.parquet` (docs/model.md §10.4): one
    /// load × speed × frequency of the design's linear model, each output's amplitude per
    /// unit road displacement under the front wheel, the rear wheel's road the same `L/v`
    /// later (the wheelbase filter).
    TransmissibilityRow, TRANSMISSIBILITY_COLUMNS {
        load: Load, "", "empty or full";
        speed_kmh: f64, "km/h", "vehicle speed: the rear wheel's road is the front's L/v later";
        frequency_hz: f64, "Hz", "frequency of the road input";
        seat_acceleration_per_m: Option<f64>, "1/s2", "|seat acceleration / road displacement| (null without a seat)";
        floor_acceleration_per_m: f64, "1/s2", "|body acceleration at the seat's mount / road displacement| (above the front axle without a seat)";
        front_body_acceleration_per_m: f64, "1/s2", "|body acceleration above the front axle / road displacement|";
        rear_body_acceleration_per_m: f64, "1/s2", "|body acceleration above the rear axle / road displacement|";
        pitch_acceleration_per_m: f64, "rad/s2/m", "|pitch acceleration / road displacement|";
        front_tire_load_coefficient_per_m: f64, "1/m", "|front tire dynamic load coefficient kt (zu - zr)/W / road displacement|";
        rear_tire_load_coefficient_per_m: f64, "1/m", "|rear tire dynamic load coefficient / road displacement|";
        front_workspace: f64, "-", "|front suspension travel (body point - wheel) / road displacement|";
        rear_workspace: f64, "-", "|rear suspension travel / road displacement|";
    }
}

table! {
    /// A row of a shard's `runs.parquet` (`suspviz run --shard`): one run's statistics in SI
    /// units at full precision, which `suspviz merge` rebuilds the map's cells from, so the
    /// merged analysis sees the very bits the unsharded run's did (the engineering units of
    /// `indexes.parquet`, mm = m·1000, do not convert back to the same bits).
    RunRow, RUN_COLUMNS {
        point: i32, "", "map point number, from 0 (x-major)";
        axle: Option<Axle>, "", "the axle of the corner (front, rear) of a two-axle run; null for the quarter car";
        load: Load, "", "empty or full";
        speed_kmh: f64, "km/h", "vehicle speed";
        seed: i64, "", "road realisation seed";
        rms_sprung_acceleration_m_s2: f64, "m/s2", "RMS sprung acceleration";
        rms_workspace_m: f64, "m", "RMS suspension workspace zs - zu";
        rms_tire_load_coefficient: f64, "-", "RMS tire dynamic load coefficient";
        max_workspace_m: f64, "m", "max of zs - zu";
        min_workspace_m: f64, "m", "min of zs - zu";
        static_deflection_m: f64, "m", "static suspension deflection";
        peak_sprung_acceleration_m_s2: f64, "m/s2", "max |sprung acceleration|";
        peak_tire_load_coefficient: f64, "-", "max |tire dynamic load coefficient|";
        time_off_ground_s: f64, "s", "time with the tire load coefficient above 1";
        weighted_rms_m_s2: f64, "m/s2", "ISO 2631-1 Wk-weighted RMS acceleration";
        vdv_m_s175: f64, "m/s1.75", "vibration dose value";
        crest_factor: f64, "-", "crest factor of the weighted acceleration";
        bump_stop_contact_s: Option<f64>, "s", "time in bump-stop contact (null: no bump stop)";
        peak_bump_stop_force_n: Option<f64>, "N", "peak bump-stop force (null: no bump stop)";
        rebound_stop_contact_s: Option<f64>, "s", "time in rebound-stop contact (null: no rebound stop)";
        peak_rebound_stop_force_n: Option<f64>, "N", "peak rebound-stop force (null: no rebound stop)";
        peak_tire_force_n: Option<f64>, "N", "peak total tire force (null: the paper's linear model)";
        diverged: bool, "", "the run blew up";
        suspension_damage_per_km: Option<f64>, "1/km", "pseudo-damage per km of the suspension force's rainflow cycles, sum of n (dF/1 kN)^m (null: not counted)";
        tire_damage_per_km: Option<f64>, "1/km", "pseudo-damage per km of the tire force's rainflow cycles (null: not counted)";
    }
}

impl RunRow {
    /// The row of one run (of one corner of a two-axle run: `axle`).
    pub fn of(
        point: usize,
        axle: Option<Axle>,
        load: Load,
        speed_kmh: f64,
        seed: u64,
        s: &crate::sim::RunStats,
    ) -> Self {
        Self {
            point: point as i32,
            axle,
            load,
            speed_kmh,
            seed: seed as i64,
            rms_sprung_acceleration_m_s2: s.rms_sprung_acceleration_m_s2,
            rms_workspace_m: s.rms_workspace_m,
            rms_tire_load_coefficient: s.rms_tire_load_coefficient,
            max_workspace_m: s.max_workspace_m,
            min_workspace_m: s.min_workspace_m,
            static_deflection_m: s.static_deflection_m,
            peak_sprung_acceleration_m_s2: s.peak_sprung_acceleration_m_s2,
            peak_tire_load_coefficient: s.peak_tire_load_coefficient,
            time_off_ground_s: s.time_off_ground_s,
            weighted_rms_m_s2: s.weighted_rms_m_s2,
            vdv_m_s175: s.vdv_m_s175,
            crest_factor: s.crest_factor,
            bump_stop_contact_s: s.bump_stop_contact_s,
            peak_bump_stop_force_n: s.peak_bump_stop_force_n,
            rebound_stop_contact_s: s.rebound_stop_contact_s,
            peak_rebound_stop_force_n: s.peak_rebound_stop_force_n,
            peak_tire_force_n: s.peak_tire_force_n,
            diverged: s.diverged,
            suspension_damage_per_km: s.suspension_damage_per_km,
            tire_damage_per_km: s.tire_damage_per_km,
        }
    }

    /// The run's statistics, as the simulation gave them.
    pub fn stats(&self) -> crate::sim::RunStats {
        crate::sim::RunStats {
            rms_sprung_acceleration_m_s2: self.rms_sprung_acceleration_m_s2,
            rms_workspace_m: self.rms_workspace_m,
            rms_tire_load_coefficient: self.rms_tire_load_coefficient,
            max_workspace_m: self.max_workspace_m,
            min_workspace_m: self.min_workspace_m,
            static_deflection_m: self.static_deflection_m,
            peak_sprung_acceleration_m_s2: self.peak_sprung_acceleration_m_s2,
            peak_tire_load_coefficient: self.peak_tire_load_coefficient,
            time_off_ground_s: self.time_off_ground_s,
            weighted_rms_m_s2: self.weighted_rms_m_s2,
            vdv_m_s175: self.vdv_m_s175,
            crest_factor: self.crest_factor,
            bump_stop_contact_s: self.bump_stop_contact_s,
            peak_bump_stop_force_n: self.peak_bump_stop_force_n,
            rebound_stop_contact_s: self.rebound_stop_contact_s,
            peak_rebound_stop_force_n: self.peak_rebound_stop_force_n,
            peak_tire_force_n: self.peak_tire_force_n,
            suspension_damage_per_km: self.suspension_damage_per_km,
            tire_damage_per_km: self.tire_damage_per_km,
            diverged: self.diverged,
        }
    }
}

table! {
    /// A row of a two-axle shard's `vehicle_runs.parquet`: what one vehicle run has beside its
    /// two corners' [`RunRow`]s (the pitch, the body at its centre of gravity, the seat), in SI
    /// units at full precision.
    VehicleRunRow, VEHICLE_RUN_COLUMNS {
        point: i32, "", "map point number, from 0 (x-major)";
        load: Load, "", "empty or full";
        speed_kmh: f64, "km/h", "vehicle speed";
        seed: i64, "", "road realisation seed";
        rms_pitch_acceleration_rad_s2: f64, "rad/s2", "RMS pitch acceleration";
        peak_pitch_acceleration_rad_s2: f64, "rad/s2", "max |pitch acceleration|";
        rms_cg_acceleration_m_s2: f64, "m/s2", "RMS vertical acceleration of the body at the sprung mass's centre of gravity";
        seat_weighted_rms_m_s2: Option<f64>, "m/s2", "the seat's ISO 2631-1 a_w (null: no seat)";
        seat_vdv_m_s175: Option<f64>, "m/s1.75", "the seat's vibration dose value";
        seat_crest_factor: Option<f64>, "-", "the seat's crest factor";
        seat_rms_acceleration_m_s2: Option<f64>, "m/s2", "the seat's unweighted RMS acceleration";
        floor_weighted_rms_m_s2: Option<f64>, "m/s2", "a_w of the floor under the seat";
        seat_effective_amplitude_pct: Option<f64>, "%", "SEAT: the seat's a_w over the floor's";
        seat_travel_rms_m: Option<f64>, "m", "RMS seat travel";
        seat_travel_peak_m: Option<f64>, "m", "max |seat travel|";
        diverged: bool, "", "the run blew up";
    }
}

impl VehicleRunRow {
    /// The row of one vehicle run.
    pub fn of(
        point: usize,
        load: Load,
        speed_kmh: f64,
        seed: u64,
        s: &crate::sim::two_axle::VehicleStats,
    ) -> Self {
        let seat = |f: fn(&crate::sim::two_axle::SeatStats) -> f64| s.seat.as_ref().map(f);
        Self {
            point: point as i32,
            load,
            speed_kmh,
            seed: seed as i64,
            rms_pitch_acceleration_rad_s2: s.rms_pitch_acceleration_rad_s2,
            peak_pitch_acceleration_rad_s2: s.peak_pitch_acceleration_rad_s2,
            rms_cg_acceleration_m_s2: s.rms_cg_acceleration_m_s2,
            seat_weighted_rms_m_s2: seat(|x| x.weighted_rms_m_s2),
            seat_vdv_m_s175: seat(|x| x.vdv_m_s175),
            seat_crest_factor: seat(|x| x.crest_factor),
            seat_rms_acceleration_m_s2: seat(|x| x.rms_acceleration_m_s2),
            floor_weighted_rms_m_s2: seat(|x| x.floor_weighted_rms_m_s2),
            seat_effective_amplitude_pct: seat(|x| x.seat_effective_amplitude_pct),
            seat_travel_rms_m: seat(|x| x.travel_rms_m),
            seat_travel_peak_m: seat(|x| x.travel_peak_m),
            diverged: s.diverged,
        }
    }

    /// The vehicle run's statistics, as the simulation gave them, from this row and its two
    /// corners' rows; `None` where the seat's columns are only partly given.
    pub fn stats(
        &self,
        front: crate::sim::RunStats,
        rear: crate::sim::RunStats,
    ) -> Option<crate::sim::two_axle::VehicleStats> {
        let seat = match (
            self.seat_weighted_rms_m_s2,
            self.seat_vdv_m_s175,
            self.seat_crest_factor,
            self.seat_rms_acceleration_m_s2,
            self.floor_weighted_rms_m_s2,
            self.seat_effective_amplitude_pct,
            self.seat_travel_rms_m,
            self.seat_travel_peak_m,
        ) {
            (None, None, None, None, None, None, None, None) => None,
            (Some(a), Some(b), Some(c), Some(d), Some(e), Some(f), Some(g), Some(h)) => {
                Some(crate::sim::two_axle::SeatStats {
                    weighted_rms_m_s2: a,
                    vdv_m_s175: b,
                    crest_factor: c,
                    rms_acceleration_m_s2: d,
                    floor_weighted_rms_m_s2: e,
                    seat_effective_amplitude_pct: f,
                    travel_rms_m: g,
                    travel_peak_m: h,
                })
            }
            _ => return None,
        };
        Some(crate::sim::two_axle::VehicleStats {
            front,
            rear,
            rms_pitch_acceleration_rad_s2: self.rms_pitch_acceleration_rad_s2,
            peak_pitch_acceleration_rad_s2: self.peak_pitch_acceleration_rad_s2,
            rms_cg_acceleration_m_s2: self.rms_cg_acceleration_m_s2,
            seat,
            diverged: self.diverged,
        })
    }
}

/// The Arrow schema of a table; `metadata` goes on the schema itself, so every reader that
/// goes through Arrow (pyarrow, pandas, polars) sees it, as well as in the Parquet footer.
pub fn schema<R>(columns: &[Column<R>], metadata: &[(&str, String)]) -> SchemaRef {
    let fields: Vec<Field> = columns
        .iter()
        .map(|c| {
            Field::new(c.name, (c.data_type)(), c.nullable).with_metadata(HashMap::from([
                ("unit".to_string(), c.unit.to_string()),
                ("description".to_string(), c.description.to_string()),
            ]))
        })
        .collect();
    let meta: HashMap<String, String> = metadata
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect();
    Arc::new(Schema::new_with_metadata(fields, meta))
}

/// Writes rows of one table as record batches.
pub struct Writer<R: 'static> {
    path: std::path::PathBuf,
    columns: &'static [Column<R>],
    schema: SchemaRef,
    writer: ArrowWriter<File>,
    rows: Vec<R>,
}

impl<R: 'static> Writer<R> {
    /// A table file compressed with zstd at `level` (1 for the large time series: it writes
    /// several times faster than 3 for a few per cent more bytes).
    pub fn create(
        path: &Path,
        columns: &'static [Column<R>],
        metadata: &[(&str, String)],
        level: i32,
    ) -> anyhow::Result<Self> {
        let schema = schema(columns, metadata);
        let kv: Vec<KeyValue> = metadata
            .iter()
            .map(|(k, v)| KeyValue::new(k.to_string(), v.clone()))
            .collect();
        let mut props = WriterProperties::builder()
            .set_compression(Compression::ZSTD(ZstdLevel::try_new(level)?))
            .set_key_value_metadata(Some(kv))
            .set_max_row_group_row_count(Some(1 << 20));
        for c in columns.iter().filter(|c| c.float) {
            let col = parquet::schema::types::ColumnPath::from(c.name);
            props = props
                .set_column_dictionary_enabled(col.clone(), false)
                .set_column_encoding(col, parquet::basic::Encoding::BYTE_STREAM_SPLIT);
        }
        let file =
            File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
        let writer = ArrowWriter::try_new(file, schema.clone(), Some(props.build()))
            .with_context(|| format!("cannot write {}", path.display()))?;
        Ok(Self {
            path: path.to_path_buf(),
            columns,
            schema,
            writer,
            rows: Vec::new(),
        })
    }

    pub fn push(&mut self, row: R) {
        self.rows.push(row);
    }

    /// Rows waiting for the next batch.
    pub fn pending(&self) -> usize {
        self.rows.len()
    }

    /// Writes the rows gathered so far as one batch.
    pub fn flush(&mut self) -> anyhow::Result<()> {
        if self.rows.is_empty() {
            return Ok(());
        }
        let arrays: Vec<ArrayRef> = self.columns.iter().map(|c| (c.build)(&self.rows)).collect();
        self.rows.clear();
        let batch = RecordBatch::try_new(self.schema.clone(), arrays)?;
        self.writer
            .write(&batch)
            .with_context(|| format!("cannot write {}", self.path.display()))
    }

    pub fn close(mut self) -> anyhow::Result<()> {
        self.flush()?;
        self.writer
            .close()
            .with_context(|| format!("cannot write {}", self.path.display()))?;
        Ok(())
    }
}

/// A table read back: its rows and the key-value metadata of its file.
pub struct Read<R> {
    pub rows: Vec<R>,
    pub metadata: HashMap<String, String>,
}

/// Columns that every version of suspviz wrote: missing, the table was edited (read as
/// nulls, they would make a report that judges every point on the other limits alone).
const EVERY_VERSION: [&str; 7] = [
    "index1", "index2", "index3", "index4", "index5", "index6", "index7",
];

/// Why column `c` of one record batch cannot be read, the batch's first record being record
/// `before + 1` of the file: its type, or the first record whose value is not allowed (a null
/// in a column that holds none, a name that is not one of the column's).
fn unreadable<R: Default + Clone>(
    path: &Path,
    c: &Column<R>,
    array: &dyn Array,
    before: usize,
) -> String {
    let expected = (c.data_type)();
    if array.data_type() != &expected {
        return format!(
            "{}: column {} is of type {}, not {expected} (was the table edited?)",
            path.display(),
            c.name,
            array.data_type()
        );
    }
    let mut one = vec![R::default(); 1];
    let bad = (0..array.len()).find(|&i| (c.read)(&mut one, array.slice(i, 1).as_ref()).is_none());
    match bad {
        Some(i) => format!(
            "{}: record {}: {} = {} is not a value suspviz writes there (was the table edited?)",
            path.display(),
            before + i + 1,
            c.name,
            if array.is_null(i) {
                "null".to_owned()
            } else {
                arrow::util::display::array_value_to_string(array, i)
                    .unwrap_or_else(|_| "?".to_owned())
            }
        ),
        None => format!(
            "{}: column {} cannot be read as {expected}",
            path.display(),
            c.name
        ),
    }
}

/// What [`untyped_dictionary`] finds, in words for an error.
pub const UNTYPED_DICTIONARY: &str =
    "a categorical column of nulls only, as pandas writes one back";

/// The first of `fields` that is a dictionary of values of no type (Arrow's Null: what pandas
/// writes for a categorical column of nulls only), which the Parquet reader panics on
/// instead of failing.
pub fn untyped_dictionary<'a>(
    fields: impl IntoIterator<Item = &'a arrow::datatypes::FieldRef>,
) -> Option<&'a arrow::datatypes::FieldRef> {
    fields.into_iter().find(
        |f| matches!(f.data_type(), DataType::Dictionary(_, v) if v.as_ref() == &DataType::Null),
    )
}

/// Text, plain or dictionary-encoded: what a column of names may be stored as.
fn text_type(t: &DataType) -> bool {
    match t {
        DataType::Utf8 | DataType::LargeUtf8 | DataType::Utf8View => true,
        DataType::Dictionary(_, v) => text_type(v),
        _ => false,
    }
}

/// Reads a whole table through its declaration. A missing file is bad input (exit 2); a
/// missing column or one of another type is named with the file.
pub fn read<R: Default + Clone>(path: &Path, columns: &[Column<R>]) -> anyhow::Result<Read<R>> {
    let file = File::open(path).map_err(|e| {
        UsageError(format!(
            "{}: cannot open ({e}); is its folder one written by `suspviz run`?",
            path.display()
        ))
    })?;
    // A truncated or foreign file is bad input (exit 2), as a missing one is.
    let builder = ParquetRecordBatchReaderBuilder::try_new(file).map_err(|e| {
        UsageError(format!(
            "{} is not a readable Parquet file ({e}); is its folder one written by `suspviz run`?",
            path.display()
        ))
    })?;
    let metadata = builder
        .metadata()
        .file_metadata()
        .key_value_metadata()
        .map(|kv| {
            kv.iter()
                .filter_map(|k| Some((k.key.clone(), k.value.clone()?)))
                .collect()
        })
        .unwrap_or_default();
    // Only the declared columns are read: another that suspviz does not write is not looked
    // at (a pandas index column, say).
    let fields = builder.schema().fields().clone();
    let declared_as = |f: &arrow::datatypes::FieldRef| columns.iter().find(|c| c.name == f.name());
    // A categorical column of nulls only, as pandas writes one back, is all nulls: a column
    // that may be null reads as such without reading it (the Parquet reader panics on it
    // instead of failing); one that may not is refused by name before anything is read.
    let mut declared = Vec::new();
    for (i, f) in fields.iter().enumerate() {
        let Some(c) = declared_as(f) else { continue };
        if untyped_dictionary([f]).is_none() {
            declared.push(i);
        } else if !c.nullable {
            return Err(UsageError(format!(
                "{}: column {} is of type {} ({UNTYPED_DICTIONARY}), not the dictionary of strings suspviz writes: was the table edited?",
                path.display(),
                f.name(),
                f.data_type()
            ))
            .into());
        }
    }
    let mask = parquet::arrow::ProjectionMask::roots(builder.parquet_schema(), declared);
    let mut rows = Vec::new();
    for batch in builder.with_projection(mask).build()? {
        let batch =
            batch.with_context(|| format!("{}: cannot read a record batch", path.display()))?;
        let mut part = vec![R::default(); batch.num_rows()];
        for c in columns {
            // A nullable column that an older version did not write reads as nulls; the
            // paper's seven indexes every version wrote.
            let Some(array) = batch.column_by_name(c.name) else {
                if c.nullable && fields.iter().any(|f| f.name() == c.name) {
                    continue; // all nulls, as pandas writes a categorical of nulls back
                }
                if c.nullable && !EVERY_VERSION.contains(&c.name) {
                    continue;
                }
                return Err(UsageError(format!(
                    "{}: no column {} (every version of suspviz writes it; was the table edited?)",
                    path.display(),
                    c.name
                ))
                .into());
            };
            // Names (stage, load, axle) as another writer keeps them (pandas: a dictionary of
            // large strings with narrower keys) are the same names: read as suspviz writes them.
            let expected = (c.data_type)();
            let array = if array.data_type() != &expected
                && text_type(array.data_type())
                && text_type(&expected)
            {
                &arrow::compute::cast(array, &expected).with_context(|| {
                    format!(
                        "{}: column {}: cannot read its names",
                        path.display(),
                        c.name
                    )
                })?
            } else {
                array
            };
            // suspviz writes no NaN or inf (a value that is not is a null): a table that holds
            // one was edited, and would carry it into what is made from it (a merge, a report).
            if let Some(a) = array.as_primitive_opt::<Float64Type>()
                && let Some((i, v)) = a
                    .iter()
                    .enumerate()
                    .find_map(|(i, v)| v.filter(|x| !x.is_finite()).map(|x| (i, x)))
            {
                return Err(UsageError(format!(
                    "{}: record {}: {} = {v} is not a finite number (suspviz writes none; was the table edited?)",
                    path.display(),
                    rows.len() + i + 1,
                    c.name
                ))
                .into());
            }
            if (c.read)(&mut part, array.as_ref()).is_none() {
                return Err(UsageError(unreadable(path, c, array.as_ref(), rows.len())).into());
            }
        }
        rows.extend(part);
    }
    Ok(Read { rows, metadata })
}

table! {
    /// A row of `road.parquet` (`suspviz road --out`): one sample of the profile.
    RoadProfileRow, ROAD_PROFILE_COLUMNS {
        distance_m: f64, "m", "distance along the road from the profile's first sample";
        elevation_mm: f64, "mm", "elevation, its mean and linear trend removed";
        road_mm: f64, "mm", "the road under the tire: the elevation's moving average over the contact length (the elevation itself for a point follower)";
    }
}

table! {
    /// A row of `road_psd.parquet` (`suspviz road --out`): one bin of the displacement PSD,
    /// with the ISO 8608 class boundaries and the fit at its frequency.
    RoadPsdRow, ROAD_PSD_COLUMNS {
        spatial_frequency_per_m: f64, "1/m", "spatial frequency n (cycles per metre)";
        gd_m3: f64, "m3", "one-sided displacement PSD Gd(n), Welch estimate (Hann window, half overlap)";
        band_gd_m3: Option<f64>, "m3", "the PSD averaged over the third-octave band holding n, where the band is fitted (null elsewhere)";
        fit_m3: Option<f64>, "m3", "the ISO 8608 fit Gd(n0)*(n/n0)^-2 (null: not resolved)";
        boundary_a_b_m3: f64, "m3", "ISO 8608 boundary between classes A and B: 32e-6*(n/n0)^-2";
        boundary_b_c_m3: f64, "m3", "ISO 8608 boundary between classes B and C: 128e-6*(n/n0)^-2";
        boundary_c_d_m3: f64, "m3", "ISO 8608 boundary between classes C and D: 512e-6*(n/n0)^-2";
        boundary_d_e_m3: f64, "m3", "ISO 8608 boundary between classes D and E: 2048e-6*(n/n0)^-2";
        boundary_e_f_m3: f64, "m3", "ISO 8608 boundary between classes E and F: 8192e-6*(n/n0)^-2";
        boundary_f_g_m3: f64, "m3", "ISO 8608 boundary between classes F and G: 32768e-6*(n/n0)^-2";
        boundary_g_h_m3: f64, "m3", "ISO 8608 boundary between classes G and H: 131072e-6*(n/n0)^-2";
    }
}
