//! Profiles in CSV: a header line naming the columns, then one sample a line; blank lines and
//! lines starting with `#` are skipped.

use std::path::Path;

use super::{ColumnError, Columns, pick};

/// A CSV profile that cannot be read: the line and what is wrong.
#[derive(Debug, thiserror::Error)]
pub enum CsvError {
    #[error("cannot read the road file: {0}")]
    Unreadable(#[source] std::io::Error),
    #[error("not UTF-8 text (invalid byte at offset {offset})")]
    NotUtf8 { offset: usize },
    #[error("the file is empty: a profile needs a header line (distance_m,elevation_mm) and rows")]
    Empty,
    #[error(transparent)]
    Columns(#[from] ColumnError),
    #[error("line {line}: {fields} fields, the header has {header}")]
    FieldCount {
        line: usize,
        fields: usize,
        header: usize,
    },
    #[error("line {line}: {column}: {text:?} is not a number")]
    NotANumber {
        line: usize,
        column: String,
        text: String,
    },
    #[error("line {line}: {column}: {text} is not a finite number")]
    NotFinite {
        line: usize,
        column: String,
        text: String,
    },
    #[error("no data: the file has a header but no rows")]
    NoRows,
}

/// Distances (m), elevations in the file's unit, metres per that unit and the line number of
/// each row.
pub struct CsvRows {
    pub x: Vec<f64>,
    pub z: Vec<f64>,
    pub z_scale: f64,
    pub lines: Vec<usize>,
}

pub fn read(path: &Path, columns: &Columns) -> Result<CsvRows, CsvError> {
    let bytes = std::fs::read(path).map_err(CsvError::Unreadable)?;
    let text = crate::csv::text(bytes).map_err(|e| CsvError::NotUtf8 { offset: e.byte - 1 })?;
    let records = crate::csv::records(&text).ok_or(CsvError::Empty)?;
    let names: Vec<String> = records.header.iter().map(|s| s.to_string()).collect();
    let (d, e, scale) = pick(&names, columns)?;
    let mut rows = CsvRows {
        x: Vec::new(),
        z: Vec::new(),
        z_scale: scale,
        lines: Vec::new(),
    };
    for record in records {
        let (n, fields) = record.map_err(|c| CsvError::FieldCount {
            line: c.line,
            fields: c.fields,
            header: c.header,
        })?;
        let num = |k: usize| -> Result<f64, CsvError> {
            let v: f64 = fields[k].parse().map_err(|_| CsvError::NotANumber {
                line: n,
                column: names[k].clone(),
                text: fields[k].to_owned(),
            })?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(CsvError::NotFinite {
                    line: n,
                    column: names[k].clone(),
                    text: fields[k].to_owned(),
                })
            }
        };
        rows.x.push(num(d)?);
        rows.z.push(num(e)?);
        rows.lines.push(n);
    }
    if rows.x.is_empty() {
        return Err(CsvError::NoRows);
    }
    Ok(rows)
}
