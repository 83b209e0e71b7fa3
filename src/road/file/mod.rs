//! Profile files (docs/model.md §3.6): a long section read from a CSV, Parquet or OpenCRG
//! file, checked and made evenly spaced. [`read`] gives the samples; the profile (its mean and
//! trend removed) and the road the vehicle drives are in [`crate::road::profile`].
//!
//! Every error names the file, the line (CSV), row (Parquet) or line, record or data row
//! (CRG), and what is wrong; [`FileError::setting`] says which `[road]` setting it concerns.

pub mod crg;
mod csv;
mod parquet;

use std::path::{Path, PathBuf};

use sha2::{Digest, Sha256};

use crate::error::Num;

pub use crg::{CrgError, CrgFormat};
pub use csv::CsvError;
pub use parquet::ParquetError;

/// Most a step between samples may differ from the median spacing before the profile is
/// refused (a gap or a jump would be smeared by resampling onto the even grid).
pub const SPACING_TOLERANCE: f64 = 0.1;

/// The format of a profile file. Written as `csv`, `parquet`, or the CRG data format
/// (`LRFI`, `LDFI`, `KRBI`, `KDBI`), in recordings as in reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Csv,
    Parquet,
    /// OpenCRG, in one of its four data formats.
    Crg(CrgFormat),
}

impl Format {
    pub fn as_str(self) -> &'static str {
        match self {
            Format::Csv => "csv",
            Format::Parquet => "parquet",
            Format::Crg(f) => f.as_str(),
        }
    }

    /// An OpenCRG file: it holds several long sections, one picked by `lateral_m`.
    pub fn is_crg(self) -> bool {
        matches!(self, Format::Crg(_))
    }

    /// The format written as [`Format::as_str`] writes it.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "csv" => Some(Format::Csv),
            "parquet" => Some(Format::Parquet),
            _ => CrgFormat::parse(s).map(Format::Crg),
        }
    }
}

impl std::fmt::Display for Format {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl serde::Serialize for Format {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.as_str())
    }
}

impl<'de> serde::Deserialize<'de> for Format {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let s = String::deserialize(deserializer)?;
        Format::parse(&s).ok_or_else(|| {
            serde::de::Error::custom(format!(
                "unknown road file format {s:?}: expected csv, parquet, LRFI, LDFI, KRBI or KDBI"
            ))
        })
    }
}

/// Where a profile came from.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Source {
    /// The file name as the scenario gives it (or as given on the command line).
    pub file: String,
    /// The path it was read from (absolute: `replay --verify` reads it again from anywhere).
    pub path: PathBuf,
    /// SHA-256 of the file's bytes, hex.
    pub sha256: String,
    pub format: Format,
    /// CRG: lateral offset of the long section from the reference line, m.
    pub lateral_m: f64,
}

/// How to read the columns of a CSV or Parquet profile.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Columns {
    pub distance: Option<String>,
    pub elevation: Option<String>,
}

/// A long section as read: evenly spaced elevations (m), `dx_m` apart, the first at distance
/// `start_m` in the file; mean and trend not yet removed.
#[derive(Debug, Clone, PartialEq)]
pub struct Samples {
    pub source: Source,
    pub start_m: f64,
    pub dx_m: f64,
    pub z_m: Vec<f64>,
}

/// The `[road]` setting a [`FileError`] concerns (the scenario points at it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Setting {
    File,
    LateralM,
    DistanceColumn,
    ElevationColumn,
}

/// A profile file that cannot be used. Displayed as `FILE: what is wrong`.
#[derive(Debug, thiserror::Error)]
#[error("{}: {problem}", path.display())]
pub struct FileError {
    pub path: PathBuf,
    pub problem: Problem,
}

impl FileError {
    /// The `[road]` setting to change.
    pub fn setting(&self) -> Setting {
        match &self.problem {
            Problem::LateralNotCrg { .. } | Problem::Crg(CrgError::LateralOutside { .. }) => {
                Setting::LateralM
            }
            Problem::ColumnsOnCrg { setting } => *setting,
            Problem::SpacingOfNamed { .. } => Setting::DistanceColumn,
            Problem::Csv(CsvError::Columns(e)) | Problem::Parquet(ParquetError::Columns(e)) => {
                e.setting()
            }
            _ => Setting::File,
        }
    }
}

/// What is wrong with a profile file.
#[derive(Debug, thiserror::Error)]
pub enum Problem {
    #[error("cannot read the road file: {0}")]
    Unreadable(#[source] std::io::Error),
    #[error("is a directory, not a road file")]
    Directory,
    #[error(
        "lateral_m = {lateral_m} applies to OpenCRG (.crg) files only: a {extension} file holds one long section"
    )]
    LateralNotCrg { lateral_m: f64, extension: String },
    #[error("distance_column and elevation_column apply to .csv and .parquet files, not OpenCRG")]
    ColumnsOnCrg { setting: Setting },
    #[error("unknown road file type {extension:?}: give a .csv, .parquet or .crg (OpenCRG) file")]
    UnknownType { extension: String },
    #[error(transparent)]
    Csv(#[from] CsvError),
    #[error(transparent)]
    Parquet(#[from] ParquetError),
    #[error(transparent)]
    Crg(#[from] CrgError),
    #[error(transparent)]
    Spacing(#[from] SpacingError),
    /// Distances that are not increasing or evenly spaced, from the column the scenario named:
    /// the name is as likely to be wrong as the file.
    #[error("{source} (the distances of column {column:?}, as distance_column names it)")]
    SpacingOfNamed {
        column: String,
        source: SpacingError,
    },
    #[error(
        "{row}: {what} {} {unit} is out of range: a road's {what} is within ±{} {unit}",
        Num(*value),
        Num(*limit)
    )]
    OutOfRange {
        row: Place,
        what: &'static str,
        /// In the file's unit.
        value: f64,
        limit: f64,
        unit: &'static str,
    },
}

/// Largest elevation a profile may hold, m, from any datum: above the highest road on earth
/// (a finite elevation so large that the profile's statistics overflow is bad input, not a
/// NaN in the tables).
pub const MAX_ELEVATION_M: f64 = 1e4;
/// Largest distance a profile may give, m (ten thousand kilometres).
pub const MAX_DISTANCE_M: f64 = 1e7;

/// The first sample whose distance (m) or elevation (in the file's unit, `z_scale` metres
/// each: 1e-3 for mm) is out of range, quoted as the file gives it.
fn in_range(x: &[f64], z: &[f64], z_scale: f64, rows: &[Place]) -> Result<(), Problem> {
    let (z_limit, z_unit) = if z_scale == 1.0 {
        (MAX_ELEVATION_M, "m")
    } else {
        (MAX_ELEVATION_M * 1e3, "mm")
    };
    for ((&x, &z), &row) in x.iter().zip(z).zip(rows) {
        for (what, value, limit, unit) in [
            ("distance", x, MAX_DISTANCE_M, "m"),
            ("elevation", z, z_limit, z_unit),
        ] {
            if value.abs() > limit {
                return Err(Problem::OutOfRange {
                    row,
                    what,
                    value,
                    limit,
                    unit,
                });
            }
        }
    }
    Ok(())
}

/// The columns of a CSV or Parquet file that are not there, or not usable.
#[derive(Debug, thiserror::Error)]
pub enum ColumnError {
    #[error("no column {name:?} (distance_column); the columns are: {columns}")]
    NoDistanceNamed { name: String, columns: String },
    #[error(
        "no column \"distance_m\"; the columns are: {columns} (a scenario's [road] names another with distance_column)"
    )]
    NoDistance { columns: String },
    #[error("no column {name:?} (elevation_column); the columns are: {columns}")]
    NoElevationNamed { name: String, columns: String },
    #[error("both elevation_mm and elevation_m columns: name the one to use with elevation_column")]
    BothElevations,
    #[error(
        "no column \"elevation_mm\" or \"elevation_m\"; the columns are: {columns} (a scenario's [road] names another with elevation_column)"
    )]
    NoElevation { columns: String },
    #[error("elevation column {name:?} has no unit: its name must end in _mm or _m")]
    NoUnit { name: String },
    #[error(
        "the header names column {name:?} {count} times: which one is the profile's is not clear; give each column its own name"
    )]
    Duplicate { name: String, count: usize },
}

impl ColumnError {
    fn setting(&self) -> Setting {
        match self {
            ColumnError::NoDistanceNamed { .. } | ColumnError::NoDistance { .. } => {
                Setting::DistanceColumn
            }
            ColumnError::Duplicate { .. } => Setting::File,
            _ => Setting::ElevationColumn,
        }
    }
}

/// Where a sample is in its file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Place {
    /// A CSV line (1-based, as an editor counts).
    Line(usize),
    /// A Parquet row (1-based).
    Row(usize),
    /// A CRG cross section (1-based).
    DataRow(usize),
}

impl std::fmt::Display for Place {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Place::Line(n) => write!(f, "line {n}"),
            Place::Row(n) => write!(f, "row {n}"),
            Place::DataRow(n) => write!(f, "data row {n}"),
        }
    }
}

/// Distances that are not increasing and evenly spaced.
#[derive(Debug, thiserror::Error)]
pub enum SpacingError {
    #[error("{samples} sample(s): a profile needs at least two")]
    TooFew { samples: usize },
    #[error("{row}: distance {distance} m after {before} m: distances must increase")]
    NotIncreasing {
        row: Place,
        distance: f64,
        before: f64,
    },
    #[error(
        "{row}: a step of {} m where the spacing is {} m: the profile must be evenly spaced (within {:.0} %) for the tire and IRI filters; fill the gap or split the file",
        short(*step),
        short(*spacing),
        SPACING_TOLERANCE * 100.0
    )]
    Uneven { row: Place, step: f64, spacing: f64 },
}

/// SHA-256 of a file, hex.
pub fn sha256_file(path: &Path) -> std::io::Result<String> {
    let bytes = std::fs::read(path)?;
    Ok(Sha256::digest(&bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect())
}

/// Reads a profile file: `.csv`, `.parquet` or `.crg` (by extension), `given` being its name
/// as the user wrote it. The samples are checked and made evenly spaced.
pub fn read(
    path: &Path,
    given: &str,
    columns: &Columns,
    lateral_m: f64,
) -> Result<Samples, FileError> {
    let fail = |problem: Problem| FileError {
        path: path.to_owned(),
        problem,
    };
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let meta = std::fs::metadata(path).map_err(|e| fail(Problem::Unreadable(e)))?;
    if meta.is_dir() {
        return Err(fail(Problem::Directory));
    }
    let sha256 = sha256_file(path).map_err(|e| fail(Problem::Unreadable(e)))?;
    if ext != "crg" && lateral_m != 0.0 {
        return Err(fail(Problem::LateralNotCrg {
            lateral_m,
            extension: ext,
        }));
    }
    let (x, z, z_scale, rows, format) = match ext.as_str() {
        "csv" => {
            let r = csv::read(path, columns).map_err(|e| fail(e.into()))?;
            let rows: Vec<Place> = r.lines.iter().map(|&n| Place::Line(n)).collect();
            (r.x, r.z, r.z_scale, rows, Format::Csv)
        }
        "parquet" => {
            let (x, z, z_scale) = parquet::read(path, columns).map_err(|e| fail(e.into()))?;
            let rows = (1..=x.len()).map(Place::Row).collect();
            (x, z, z_scale, rows, Format::Parquet)
        }
        "crg" => {
            let given_column = match (&columns.distance, &columns.elevation) {
                (Some(_), _) => Some(Setting::DistanceColumn),
                (None, Some(_)) => Some(Setting::ElevationColumn),
                (None, None) => None,
            };
            if let Some(setting) = given_column {
                return Err(fail(Problem::ColumnsOnCrg { setting }));
            }
            let c = crg::read(path).map_err(|e| fail(e.into()))?;
            let z = crg::long_section(&c, lateral_m).map_err(|e| fail(e.into()))?;
            let x: Vec<f64> = (0..z.len()).map(|i| i as f64 * c.increment_m).collect();
            let rows = (1..=x.len()).map(Place::DataRow).collect();
            (x, z, 1.0, rows, Format::Crg(c.format))
        }
        _ => return Err(fail(Problem::UnknownType { extension: ext })),
    };
    in_range(&x, &z, z_scale, &rows).map_err(fail)?;
    let z: Vec<f64> = if z_scale == 1.0 {
        z
    } else {
        z.into_iter().map(|v| v * z_scale).collect()
    };
    let (dx, z) = even(&x, &z, &rows).map_err(|e| {
        fail(match (&columns.distance, e) {
            (
                Some(column),
                e @ (SpacingError::NotIncreasing { .. } | SpacingError::Uneven { .. }),
            ) => Problem::SpacingOfNamed {
                column: column.clone(),
                source: e,
            },
            (_, e) => e.into(),
        })
    })?;
    let abs = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_owned());
    let source = Source {
        file: given.to_string(),
        path: abs,
        sha256,
        format,
        lateral_m,
    };
    Ok(Samples {
        source,
        start_m: x[0],
        dx_m: dx,
        z_m: z,
    })
}

/// Checks distances (increasing, evenly spaced within [`SPACING_TOLERANCE`]) and resamples
/// onto the even grid of the mean spacing. `rows[i]` says where sample `i` is in the file.
fn even(x: &[f64], z: &[f64], rows: &[Place]) -> Result<(f64, Vec<f64>), SpacingError> {
    if x.len() < 2 {
        return Err(SpacingError::TooFew { samples: x.len() });
    }
    for i in 1..x.len() {
        if x[i].partial_cmp(&x[i - 1]) != Some(std::cmp::Ordering::Greater) {
            return Err(SpacingError::NotIncreasing {
                row: rows[i],
                distance: x[i],
                before: x[i - 1],
            });
        }
    }
    let dx = (x[x.len() - 1] - x[0]) / (x.len() - 1) as f64;
    // Steps are held to the median step, so that one gap cannot hide behind the mean.
    let mut steps: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    steps.sort_by(f64::total_cmp);
    let median = steps[steps.len() / 2];
    for i in 1..x.len() {
        let step = x[i] - x[i - 1];
        if (step - median).abs() > SPACING_TOLERANCE * median {
            return Err(SpacingError::Uneven {
                row: rows[i],
                step,
                spacing: median,
            });
        }
    }
    if x.windows(2)
        .all(|w| ((w[1] - w[0]) - dx).abs() <= 1e-9 * dx)
    {
        return Ok((dx, z.to_vec()));
    }
    let mut out = Vec::with_capacity(x.len());
    let mut j = 0;
    for i in 0..x.len() {
        let xi = x[0] + i as f64 * dx;
        while j + 2 < x.len() && x[j + 1] < xi {
            j += 1;
        }
        let w = ((xi - x[j]) / (x[j + 1] - x[j])).clamp(0.0, 1.0);
        out.push(z[j] + w * (z[j + 1] - z[j]));
    }
    Ok((dx, out))
}

/// A distance as it reads: 0.1, not 0.09999999999999998.
fn short(v: f64) -> String {
    let r = (v * 1e9).round() / 1e9;
    if r == 0.0 && v != 0.0 {
        // A step below a nanometre is quoted to five digits, not as 0.
        let e = format!("{v:.4e}");
        let (mantissa, exponent) = e.split_once('e').unwrap_or((&e, "0"));
        format!(
            "{}e{exponent}",
            mantissa.trim_end_matches('0').trim_end_matches('.')
        )
    } else {
        format!("{r}")
    }
}

/// The elevation column's scale to m, from its unit suffix.
fn elevation_scale(name: &str) -> Result<f64, ColumnError> {
    if name.ends_with("_mm") {
        Ok(1e-3)
    } else if name.ends_with("_m") {
        Ok(1.0)
    } else {
        Err(ColumnError::NoUnit {
            name: name.to_owned(),
        })
    }
}

/// Picks the distance and elevation columns among `names`: their indexes and the
/// elevation's scale to m.
fn pick(names: &[String], columns: &Columns) -> Result<(usize, usize, f64), ColumnError> {
    let find = |n: &str| names.iter().position(|h| h == n);
    // A one-column header with semicolons is a file separated by them (a spreadsheet's in a
    // locale with decimal commas): say so with the columns.
    let listed = || {
        let l = names.join(", ");
        if names.len() == 1 && l.contains(';') {
            format!(
                "{l} (one column: the fields are separated by semicolons, but suspviz reads commas and decimal points)"
            )
        } else {
            l
        }
    };
    let d = match &columns.distance {
        Some(n) => find(n).ok_or_else(|| ColumnError::NoDistanceNamed {
            name: n.clone(),
            columns: listed(),
        })?,
        None => find("distance_m").ok_or_else(|| ColumnError::NoDistance { columns: listed() })?,
    };
    let (e, name) = match &columns.elevation {
        Some(n) => {
            let e = find(n).ok_or_else(|| ColumnError::NoElevationNamed {
                name: n.clone(),
                columns: listed(),
            })?;
            (e, n.clone())
        }
        None => match (find("elevation_mm"), find("elevation_m")) {
            (Some(_), Some(_)) => return Err(ColumnError::BothElevations),
            (Some(i), None) => (i, "elevation_mm".to_string()),
            (None, Some(i)) => (i, "elevation_m".to_string()),
            (None, None) => return Err(ColumnError::NoElevation { columns: listed() }),
        },
    };
    for i in [d, e] {
        let count = names.iter().filter(|h| **h == names[i]).count();
        if count > 1 {
            return Err(ColumnError::Duplicate {
                name: names[i].clone(),
                count,
            });
        }
    }
    Ok((d, e, elevation_scale(&name)?))
}
