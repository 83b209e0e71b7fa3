//! Measured roads (docs/model.md §3.6): a long section read from a CSV, Parquet or OpenCRG
//! file, made evenly spaced, its mean and linear trend removed, and driven at `x = v·t`.
//!
//! The road under the tire is the profile's linear interpolant `z(x)`; with a contact length
//! `Lc > 0` it is that interpolant's exact moving average over `Lc`,
//! `z̄(x) = (Z(x + Lc/2) − Z(x − Lc/2))/Lc` with `Z` the running integral of `z`, whose
//! slope is `(z(x + Lc/2) − z(x − Lc/2))/Lc`: both come from the samples by a few
//! multiply-adds at any `x`. Before the start the road holds its first value; past the end it
//! starts over (a run longer than the profile repeats it).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use sha2::{Digest, Sha256};

use crate::road::file::crg;

/// Most a step between samples may differ from the mean spacing before the profile is
/// refused (a gap or a jump would be smeared by resampling onto the even grid).
pub const SPACING_TOLERANCE: f64 = 0.1;

/// Where a profile came from.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Source {
    /// The file name as the scenario gives it (or as given on the command line).
    pub file: String,
    /// The path it was read from (absolute: `replay --verify` reads it again from anywhere).
    pub path: PathBuf,
    /// SHA-256 of the file's bytes, hex.
    pub sha256: String,
    /// `csv`, `parquet`, or the CRG data format (`LRFI`, `LDFI`, `KRBI`, `KDBI`).
    pub format: String,
    /// CRG: lateral offset of the long section from the reference line, m.
    pub lateral_m: f64,
}

/// How to read the columns of a CSV or Parquet profile.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Columns {
    pub distance: Option<String>,
    pub elevation: Option<String>,
}

/// A long section as read: evenly spaced elevations from distance 0, mean and trend removed.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    pub source: Source,
    /// Spacing, m.
    pub dx_m: f64,
    /// Elevation, m, mean and linear trend removed.
    pub z_m: Vec<f64>,
    /// Distance of the first sample in the file, m.
    pub start_m: f64,
    /// The removed mean elevation, m, and grade (linear trend), m/m.
    pub mean_m: f64,
    pub grade: f64,
}

impl Profile {
    /// Length, m.
    pub fn length_m(&self) -> f64 {
        self.dx_m * (self.z_m.len() - 1) as f64
    }
    /// RMS elevation (after the trend is removed), m.
    pub fn rms_m(&self) -> f64 {
        (self.z_m.iter().map(|z| z * z).sum::<f64>() / self.z_m.len() as f64).sqrt()
    }
}

/// SHA-256 of a file, hex.
pub fn sha256_file(path: &Path) -> std::io::Result<String> {
    let bytes = std::fs::read(path)?;
    Ok(Sha256::digest(&bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect())
}

/// Reads a profile file: `.csv`, `.parquet` or `.crg` (by extension). The error names the
/// file, the line or record, and what is wrong.
pub fn read(
    path: &Path,
    given: &str,
    columns: &Columns,
    lateral_m: f64,
) -> Result<Profile, String> {
    let name = path.display();
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let meta =
        std::fs::metadata(path).map_err(|e| format!("{name}: cannot read the road file: {e}"))?;
    if meta.is_dir() {
        return Err(format!("{name}: is a directory, not a road file"));
    }
    let sha256 =
        sha256_file(path).map_err(|e| format!("{name}: cannot read the road file: {e}"))?;
    if ext != "crg" && lateral_m != 0.0 {
        return Err(format!(
            "{name}: lateral_m = {lateral_m} applies to OpenCRG (.crg) files only: a {ext} file holds one long section"
        ));
    }
    let (x, z, lines, format) = match ext.as_str() {
        "csv" => {
            let (x, z, lines) = read_csv(path, columns).map_err(|e| format!("{name}: {e}"))?;
            (x, z, Some(lines), "csv".to_string())
        }
        "parquet" => {
            let (x, z) = read_parquet(path, columns).map_err(|e| format!("{name}: {e}"))?;
            (x, z, None, "parquet".to_string())
        }
        "crg" => {
            if columns.distance.is_some() || columns.elevation.is_some() {
                return Err(format!(
                    "{name}: distance_column and elevation_column apply to .csv and .parquet files, not OpenCRG"
                ));
            }
            let c = crg::read(path).map_err(|e| format!("{name}: {e}"))?;
            let z = crg::long_section(&c, lateral_m).map_err(|e| format!("{name}: {e}"))?;
            let x: Vec<f64> = (0..z.len()).map(|i| i as f64 * c.increment_m).collect();
            (x, z, None, c.format.as_str().to_string())
        }
        _ => {
            return Err(format!(
                "{name}: unknown road file type {:?}: give a .csv, .parquet or .crg (OpenCRG) file",
                ext
            ));
        }
    };
    let row_name = |i: usize| match (&lines, ext.as_str()) {
        (Some(l), _) => format!("line {}", l[i]),
        (None, "crg") => format!("data row {}", i + 1),
        _ => format!("row {}", i + 1),
    };
    let (dx, z) = even(&x, &z, &row_name).map_err(|e| format!("{name}: {e}"))?;
    let abs = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_owned());
    let source = Source {
        file: given.to_string(),
        path: abs,
        sha256,
        format,
        lateral_m,
    };
    Ok(from_samples(source, x[0], dx, z))
}

/// A profile from evenly spaced samples (mean and trend removed here).
pub fn from_samples(source: Source, start_m: f64, dx_m: f64, mut z: Vec<f64>) -> Profile {
    let (mean, grade) = detrend(&mut z, dx_m);
    Profile {
        source,
        dx_m,
        z_m: z,
        start_m,
        mean_m: mean,
        grade,
    }
}

/// Removes the least-squares line from `z` (samples `dx` apart); returns its mean and slope.
pub fn detrend(z: &mut [f64], dx: f64) -> (f64, f64) {
    let n = z.len() as f64;
    let xm = 0.5 * (n - 1.0) * dx;
    let zm = z.iter().sum::<f64>() / n;
    let (mut sxz, mut sxx) = (0.0, 0.0);
    for (i, &v) in z.iter().enumerate() {
        let d = i as f64 * dx - xm;
        sxz += d * (v - zm);
        sxx += d * d;
    }
    let b = if sxx > 0.0 { sxz / sxx } else { 0.0 };
    for (i, v) in z.iter_mut().enumerate() {
        *v -= zm + b * (i as f64 * dx - xm);
    }
    (zm, b)
}

/// Checks distances (increasing, evenly spaced within [`SPACING_TOLERANCE`]) and resamples
/// onto the even grid of the mean spacing. `row_name` names sample `i` in the file.
fn even(
    x: &[f64],
    z: &[f64],
    row_name: &dyn Fn(usize) -> String,
) -> Result<(f64, Vec<f64>), String> {
    if x.len() < 2 {
        return Err(format!(
            "{} sample(s): a profile needs at least two",
            x.len()
        ));
    }
    for i in 1..x.len() {
        if x[i].partial_cmp(&x[i - 1]) != Some(std::cmp::Ordering::Greater) {
            return Err(format!(
                "{}: distance {} m after {} m: distances must increase",
                row_name(i),
                x[i],
                x[i - 1]
            ));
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
            return Err(format!(
                "{}: a step of {} m where the spacing is {} m: the profile must be evenly spaced (within {:.0} %) for the tire and IRI filters; fill the gap or split the file",
                row_name(i),
                short(step),
                short(median),
                SPACING_TOLERANCE * 100.0
            ));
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
    format!("{}", (v * 1e9).round() / 1e9)
}

/// The elevation column's scale to m, from its unit suffix.
fn elevation_scale(name: &str) -> Result<f64, String> {
    if name.ends_with("_mm") {
        Ok(1e-3)
    } else if name.ends_with("_m") {
        Ok(1.0)
    } else {
        Err(format!(
            "elevation column {name:?} has no unit: its name must end in _mm or _m"
        ))
    }
}

/// Picks the distance and elevation columns among `names`.
fn pick(names: &[String], columns: &Columns) -> Result<(usize, usize, f64), String> {
    let find = |n: &str| names.iter().position(|h| h == n);
    let listed = names.join(", ");
    let d = match &columns.distance {
        Some(n) => find(n).ok_or_else(|| format!("no column {n:?} (distance_column); the columns are: {listed}"))?,
        None => find("distance_m").ok_or_else(|| format!("no column \"distance_m\"; the columns are: {listed} (name another with distance_column)"))?,
    };
    let (e, name) = match &columns.elevation {
        Some(n) => (find(n).ok_or_else(|| format!("no column {n:?} (elevation_column); the columns are: {listed}"))?, n.clone()),
        None => match (find("elevation_mm"), find("elevation_m")) {
            (Some(_), Some(_)) => return Err("both elevation_mm and elevation_m columns: name the one to use with elevation_column".into()),
            (Some(i), None) => (i, "elevation_mm".to_string()),
            (None, Some(i)) => (i, "elevation_m".to_string()),
            (None, None) => {
                return Err(format!("no column \"elevation_mm\" or \"elevation_m\"; the columns are: {listed} (name another with elevation_column)"));
            }
        },
    };
    Ok((d, e, elevation_scale(&name)?))
}

/// Distances, elevations (m) and the line number of each row.
type CsvRows = (Vec<f64>, Vec<f64>, Vec<usize>);

fn read_csv(path: &Path, columns: &Columns) -> Result<CsvRows, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read the road file: {e}"))?;
    let text = String::from_utf8(bytes).map_err(|e| {
        format!(
            "not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        )
    })?;
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (_, header) = lines.next().ok_or(
        "the file is empty: a profile needs a header line (distance_m,elevation_mm) and rows",
    )?;
    let names: Vec<String> = header
        .split(',')
        .map(|s| s.trim().trim_matches('"').to_string())
        .collect();
    let (d, e, scale) = pick(&names, columns)?;
    let (mut x, mut z, mut where_) = (Vec::new(), Vec::new(), Vec::new());
    for (i, line) in lines {
        let n = i + 1;
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != names.len() {
            return Err(format!(
                "line {n}: {} fields, the header has {}",
                fields.len(),
                names.len()
            ));
        }
        let num = |k: usize| -> Result<f64, String> {
            let v: f64 = fields[k]
                .parse()
                .map_err(|_| format!("line {n}: {}: {:?} is not a number", names[k], fields[k]))?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(format!(
                    "line {n}: {}: {} is not a finite number",
                    names[k], fields[k]
                ))
            }
        };
        x.push(num(d)?);
        z.push(num(e)? * scale);
        where_.push(n);
    }
    if x.is_empty() {
        return Err("no data: the file has a header but no rows".into());
    }
    Ok((x, z, where_))
}

fn read_parquet(path: &Path, columns: &Columns) -> Result<(Vec<f64>, Vec<f64>), String> {
    use arrow::array::{Array, AsArray};
    use arrow::datatypes::{DataType, Float64Type};
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
    let file = std::fs::File::open(path).map_err(|e| format!("cannot read the road file: {e}"))?;
    let builder = ParquetRecordBatchReaderBuilder::try_new(file)
        .map_err(|e| format!("not a readable Parquet file: {e}"))?;
    let names: Vec<String> = builder
        .schema()
        .fields()
        .iter()
        .map(|f| f.name().clone())
        .collect();
    let (d, e, scale) = pick(&names, columns)?;
    let reader = builder
        .build()
        .map_err(|e| format!("not a readable Parquet file: {e}"))?;
    let (mut x, mut z) = (Vec::new(), Vec::new());
    for batch in reader {
        let batch = batch.map_err(|e| format!("cannot read row {}: {e}", x.len() + 1))?;
        for (k, out, s) in [(d, &mut x, 1.0), (e, &mut z, scale)] {
            let col = arrow::compute::cast(batch.column(k), &DataType::Float64).map_err(|_| {
                format!(
                    "column {:?} is {}, not numbers",
                    names[k],
                    batch.column(k).data_type()
                )
            })?;
            let a = col.as_primitive::<Float64Type>();
            let base = out.len();
            for i in 0..a.len() {
                if a.is_null(i) || !a.value(i).is_finite() {
                    return Err(format!(
                        "row {}: {}: no finite value",
                        base + i + 1,
                        names[k]
                    ));
                }
                out.push(a.value(i) * s);
            }
        }
    }
    if x.is_empty() {
        return Err("no data: the file has no rows".into());
    }
    Ok((x, z))
}

/// A profile as the vehicle drives it: the samples, their running integral, and the
/// contact length.
#[derive(Debug, Clone, PartialEq)]
pub struct ProfileRoad {
    pub profile: Arc<Profile>,
    /// Tire contact length of the moving average, m (0: a point follower).
    pub contact_length_m: f64,
    /// `Z` at the samples: `cum[i] = ∫₀^{x_i} z dx` of the linear interpolant.
    cum: Vec<f64>,
    length: f64,
    inv_length: f64,
    inv_dx: f64,
    /// When the contact length is `k` whole spacings (`k ≥ 1`): the moving average is a
    /// quadratic in each cell `[x_j − Lc/2, x_{j+1} − Lc/2)`, `z̄ = a + Δx·u·(s + u·q/2)`,
    /// slope `s + u·q`, stored as `[a, s, q]` for `k ≤ j ≤ n − 2` (one lookup a position
    /// instead of two); empty otherwise, and outside those cells the general form is used.
    cells: Vec<[f64; 3]>,
    k: usize,
}

impl ProfileRoad {
    pub fn new(profile: Arc<Profile>, contact_length_m: f64) -> Self {
        let z = &profile.z_m;
        let mut cum = Vec::with_capacity(z.len());
        let mut c = 0.0;
        cum.push(0.0);
        for w in z.windows(2) {
            c += 0.5 * (w[0] + w[1]) * profile.dx_m;
            cum.push(c);
        }
        let length = profile.length_m();
        let inv_dx = 1.0 / profile.dx_m;
        let ratio = contact_length_m * inv_dx;
        let k = ratio.round() as usize;
        let n = z.len();
        let mut cells = Vec::new();
        if contact_length_m > 0.0 && k >= 1 && (ratio - k as f64).abs() < 1e-9 * ratio && k + 2 <= n
        {
            let l = contact_length_m;
            cells = vec![[0.0; 3]; n - 1];
            for j in k..n - 1 {
                let m = j - k;
                cells[j] = [
                    (cum[j] - cum[m]) / l,
                    (z[j] - z[m]) / l,
                    ((z[j + 1] - z[j]) - (z[m + 1] - z[m])) / l,
                ];
            }
        }
        Self {
            profile,
            contact_length_m,
            cum,
            length,
            inv_length: 1.0 / length,
            inv_dx,
            cells,
            k,
        }
    }

    pub fn length_m(&self) -> f64 {
        self.profile.length_m()
    }

    /// Index and fraction of `x` (≥ 0) in the repeated profile, and the number of whole
    /// lengths before it.
    #[inline]
    fn locate(&self, x: f64) -> (usize, f64, f64) {
        let laps = (x * self.inv_length).floor();
        let s = (x - laps * self.length) * self.inv_dx;
        let i = (s as usize).min(self.profile.z_m.len() - 2);
        (i, s - i as f64, laps)
    }

    /// The linear interpolant, its slope and the running integral `Z` at `x`.
    #[inline]
    fn eval(&self, x: f64) -> (f64, f64, f64) {
        let z = &self.profile.z_m;
        if x < 0.0 {
            return (z[0], 0.0, z[0] * x);
        }
        let (i, u, laps) = self.locate(x);
        let d = z[i + 1] - z[i];
        let integral = laps * self.cum[self.cum.len() - 1]
            + self.cum[i]
            + self.profile.dx_m * u * (z[i] + 0.5 * u * d);
        (z[i] + u * d, d * self.inv_dx, integral)
    }

    /// The running integral `Z(x)`.
    #[inline]
    fn integral(&self, x: f64) -> f64 {
        self.eval(x).2
    }

    /// Height (m) and slope (m/m) of the road under the tire at distance `x`.
    #[inline]
    pub fn at(&self, x: f64) -> (f64, f64) {
        let l = self.contact_length_m;
        if l <= 0.0 {
            let z = &self.profile.z_m;
            if x < 0.0 {
                return (z[0], 0.0);
            }
            let (i, u, _) = self.locate(x);
            let d = z[i + 1] - z[i];
            return (z[i] + u * d, d * self.inv_dx);
        }
        let h = 0.5 * l;
        if !self.cells.is_empty() && x >= 0.0 {
            let laps = (x * self.inv_length).floor();
            let w = (x - laps * self.length + h) * self.inv_dx;
            let j = w as usize;
            if j >= self.k && j < self.cells.len() {
                let u = w - j as f64;
                let [a, s, q] = self.cells[j];
                return (a + self.profile.dx_m * u * (s + 0.5 * u * q), s + u * q);
            }
        }
        let (zp, _, ip) = self.eval(x + h);
        let (zm, _, im) = self.eval(x - h);
        ((ip - im) / l, (zp - zm) / l)
    }

    /// The road under the tire at every sample, m (the profile filtered by the contact).
    pub fn sampled(&self) -> Vec<f64> {
        (0..self.profile.z_m.len())
            .map(|i| self.at(i as f64 * self.profile.dx_m).0)
            .collect()
    }
}

/// The moving average over `base` of the linear interpolant of `z` (spacing `dx`), at the
/// samples where the whole window lies on the profile (`k` of them dropped at each end,
/// `k = ⌈base/(2·dx)⌉`): the IRI's 250 mm prefilter. Returns the first kept sample's index
/// and the averages.
pub fn moving_average(z: &[f64], dx: f64, base: f64) -> (usize, Vec<f64>) {
    if base <= 0.0 {
        return (0, z.to_vec());
    }
    let p = Profile {
        source: Source {
            file: String::new(),
            path: PathBuf::new(),
            sha256: String::new(),
            format: String::new(),
            lateral_m: 0.0,
        },
        dx_m: dx,
        z_m: z.to_vec(),
        start_m: 0.0,
        mean_m: 0.0,
        grade: 0.0,
    };
    let r = ProfileRoad::new(Arc::new(p), base);
    let h = 0.5 * base;
    let k = ((h / dx) - 1e-9).ceil().max(0.0) as usize;
    if z.len() <= 2 * k + 1 {
        return (0, Vec::new());
    }
    (
        k,
        (k..z.len() - k)
            .map(|i| (r.integral(i as f64 * dx + h) - r.integral(i as f64 * dx - h)) / base)
            .collect(),
    )
}
