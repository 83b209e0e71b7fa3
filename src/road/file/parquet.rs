//! Profiles in Parquet: one row a sample, the columns named as in CSV, any numeric type.

use std::path::Path;

use ::parquet::arrow::ProjectionMask;
use ::parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use arrow::array::{Array, AsArray};
use arrow::datatypes::{DataType, Float64Type};
use arrow::error::ArrowError;

use super::{ColumnError, Columns, pick};

/// A Parquet profile that cannot be read: the row or column and what is wrong.
#[derive(Debug, thiserror::Error)]
pub enum ParquetError {
    #[error("cannot read the road file: {0}")]
    Unreadable(#[source] std::io::Error),
    #[error("not a readable Parquet file: {0}")]
    NotParquet(#[source] ::parquet::errors::ParquetError),
    #[error(transparent)]
    Columns(#[from] ColumnError),
    #[error("cannot read row {row}: {source}")]
    Row { row: usize, source: ArrowError },
    #[error("column {column:?} is {data_type}, not numbers")]
    NotNumbers { column: String, data_type: DataType },
    #[error("row {row}: {column}: no finite value")]
    NotFinite { row: usize, column: String },
    #[error("no data: the file has no rows")]
    NoRows,
}

/// Distances (m) and elevations in the file's unit, one a row, and metres per that unit.
pub fn read(path: &Path, columns: &Columns) -> Result<(Vec<f64>, Vec<f64>, f64), ParquetError> {
    let file = std::fs::File::open(path).map_err(ParquetError::Unreadable)?;
    let builder =
        ParquetRecordBatchReaderBuilder::try_new(file).map_err(ParquetError::NotParquet)?;
    let names: Vec<String> = builder
        .schema()
        .fields()
        .iter()
        .map(|f| f.name().clone())
        .collect();
    let (d, e, scale) = pick(&names, columns)?;
    // Only the two columns are read, so that another (a pandas categorical of nulls only,
    // on which the Parquet reader panics) does not matter; theirs are refused as not numbers.
    for k in [d, e] {
        let f = builder.schema().fields()[k].clone();
        if crate::output::table::untyped_dictionary([&f]).is_some() {
            return Err(ParquetError::NotNumbers {
                column: names[k].clone(),
                data_type: f.data_type().clone(),
            });
        }
    }
    let mut leaves = vec![d, e];
    leaves.sort_unstable();
    leaves.dedup();
    let at = |i: usize| leaves.iter().position(|&x| x == i).expect("projected");
    let (d_at, e_at) = (at(d), at(e));
    let mask = ProjectionMask::roots(builder.parquet_schema(), leaves.iter().copied());
    let reader = builder
        .with_projection(mask)
        .build()
        .map_err(ParquetError::NotParquet)?;
    let (mut x, mut z) = (Vec::new(), Vec::new());
    for batch in reader {
        let batch = batch.map_err(|source| ParquetError::Row {
            row: x.len() + 1,
            source,
        })?;
        for (k, at, out) in [(d, d_at, &mut x), (e, e_at, &mut z)] {
            let col = arrow::compute::cast(batch.column(at), &DataType::Float64).map_err(|_| {
                ParquetError::NotNumbers {
                    column: names[k].clone(),
                    data_type: batch.column(at).data_type().clone(),
                }
            })?;
            let a = col.as_primitive::<Float64Type>();
            let base = out.len();
            for i in 0..a.len() {
                if a.is_null(i) || !a.value(i).is_finite() {
                    return Err(ParquetError::NotFinite {
                        row: base + i + 1,
                        column: names[k].clone(),
                    });
                }
                out.push(a.value(i));
            }
        }
    }
    if x.is_empty() {
        return Err(ParquetError::NoRows);
    }
    Ok((x, z, scale))
}
