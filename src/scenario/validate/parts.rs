//! Measured parts (docs/model.md §8.10): a damper's force–velocity curve and a spring's
//! force–deflection curve, written in the scenario or read from a CSV file beside it (a
//! recording keeps the text of every file it read, so `report` and `replay` read that).

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::path::Path;

use super::Invalid;
use super::numbers::{Num, finite, positive};
use crate::scenario::Initial;
use crate::scenario::raw::{RawDamper, RawSpring};
use crate::vehicle::corner::{Curve, DamperTable, MAX_PART_POINTS, SpringTable};

/// The industry's rating point of a damper, m/s: where the equivalent coefficients are read
/// when `rating_velocity_m_s` is not given.
pub const DEFAULT_RATING_VELOCITY_M_S: f64 = 0.52;

/// Where a measured part's `file` is read.
#[derive(Debug, Clone, Default, PartialEq)]
pub enum PartFiles {
    /// Relative to the scenario file.
    #[default]
    Relative,
    /// From the texts a recording keeps (`suspviz.parts`), by the name the scenario gives.
    Recorded(BTreeMap<String, String>),
}

/// Reads the parts' files of one scenario, and keeps each text read (for the recording).
pub struct PartReader<'a> {
    dir: &'a Path,
    files: &'a PartFiles,
    read: RefCell<BTreeMap<String, String>>,
}

impl<'a> PartReader<'a> {
    /// Files relative to the folder of the scenario at `path`, or as `files` says.
    pub fn new(path: &'a Path, files: &'a PartFiles) -> Self {
        Self {
            dir: path.parent().unwrap_or(Path::new(".")),
            files,
            read: RefCell::new(BTreeMap::new()),
        }
    }

    /// Every file read, by its name as written, with its text.
    pub fn into_read(self) -> BTreeMap<String, String> {
        self.read.into_inner()
    }

    fn text(&self, key: &str, file: &str) -> Result<String, Invalid> {
        let text = match self.files {
            PartFiles::Recorded(texts) => texts.get(file).cloned().ok_or_else(|| {
                Invalid::new(
                    key,
                    format!("{file:?}: the recording keeps no copy of this file"),
                )
            })?,
            PartFiles::Relative => {
                let at = self.dir.join(file);
                let bytes = std::fs::read(&at).map_err(|e| {
                    Invalid::new(
                        key,
                        format!("{file:?} cannot be read ({}): {e}", at.display()),
                    )
                })?;
                crate::csv::text(bytes).map_err(|e| {
                    Invalid::new(
                        key,
                        format!(
                            "{file}: line {}: not UTF-8 text (byte {} of the file); save the file as UTF-8",
                            e.line, e.byte
                        ),
                    )
                })?
            }
        };
        self.read.borrow_mut().insert(file.to_owned(), text.clone());
        Ok(text)
    }
}

/// Where a point of a table came from, for its error: an inline point (`key[i]`), or a line
/// of a file (the `file` key, the file and the line named in the message).
enum Origin<'a> {
    Inline(&'a str),
    File { key: &'a str, file: &'a str },
}

impl<'a> Origin<'a> {
    /// A table under `key`, read from `file` where one is given.
    fn of(key: &'a str, file: Option<&'a str>) -> Self {
        match file {
            Some(file) => Origin::File { key, file },
            None => Origin::Inline(key),
        }
    }

    fn at(&self, i: usize, line: usize, message: String) -> Invalid {
        match self {
            Origin::Inline(key) => Invalid::new(format!("{key}[{i}]"), message),
            Origin::File { key, file } => {
                Invalid::new(*key, format!("{file}: line {line}: {message}"))
            }
        }
    }

    fn whole(&self, message: String) -> Invalid {
        match self {
            Origin::Inline(key) => Invalid::new(*key, message),
            Origin::File { key, file } => Invalid::new(*key, format!("{file}: {message}")),
        }
    }
}

/// A CSV file's rows of two named columns: a header naming them (other columns ignored),
/// then one row a line; blank lines and `#` comments skipped. Each row with its line.
fn csv_rows(text: &str, columns: [&str; 2], origin: &Origin) -> Result<Rows, Invalid> {
    let Some(records) = crate::csv::records(text) else {
        return Err(origin.whole(format!(
            "the file is empty: it needs a header line ({},{}) and rows",
            columns[0], columns[1]
        )));
    };
    let mut at = [0usize; 2];
    for (slot, c) in at.iter_mut().zip(columns) {
        *slot = records.header.iter().position(|n| *n == c).ok_or_else(|| {
            origin.whole(format!(
                "no column {c:?} in the header {:?} (it needs {},{})",
                records.header.join(","),
                columns[0],
                columns[1]
            ))
        })?;
    }
    let mut rows = Vec::new();
    for record in records {
        let (line, fields) = record.map_err(|c| {
            origin.at(
                rows.len(),
                c.line,
                format!("{} fields, the header has {}", c.fields, c.header),
            )
        })?;
        let mut p = [0.0; 2];
        for (k, (&j, c)) in at.iter().zip(columns).enumerate() {
            let t = fields[j];
            p[k] = t
                .parse::<f64>()
                .map_err(|_| origin.at(rows.len(), line, format!("{c}: {t:?} is not a number")))?;
        }
        rows.push((p, line));
    }
    Ok(rows)
}

/// Largest force a measured part's table may give, N: a hundred meganewtons, beyond any
/// suspension part.
const MAX_PART_FORCE_N: f64 = 1e8;
/// Largest velocity (m/s) or deflection (mm) a measured part's table may give.
const MAX_PART_X: f64 = 1e6;

/// A table's points (with the line of each in a file, else their position): 2 to
/// [`MAX_PART_POINTS`], finite, both columns strictly increasing, `[0, 0]` among them (the
/// first, where `from_zero`). `unit` names the columns in the messages.
fn curve(
    rows: &[([f64; 2], usize)],
    origin: &Origin,
    from_zero: bool,
    x_scale: f64,
) -> Result<Curve, Invalid> {
    if rows.len() < 2 || rows.len() > MAX_PART_POINTS {
        return Err(origin.whole(format!(
            "{} points: a measured curve needs 2 to {MAX_PART_POINTS} points",
            rows.len()
        )));
    }
    let show = |p: &[f64; 2]| format!("[{}, {}]", Num(p[0]), Num(p[1]));
    for (i, (p, line)) in rows.iter().enumerate() {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return Err(origin.at(i, *line, format!("{} is not a finite point", show(p))));
        }
        // Finite but so large that the coefficients read from it overflow: bad input.
        if p[0].abs() > MAX_PART_X || p[1].abs() > MAX_PART_FORCE_N {
            return Err(origin.at(
                i,
                *line,
                format!(
                    "{} is out of range: a part's first column is within ±{} (m/s or mm) and its force within ±{} N",
                    show(p),
                    Num(MAX_PART_X),
                    Num(MAX_PART_FORCE_N)
                ),
            ));
        }
        if i > 0 {
            let q = &rows[i - 1].0;
            if !(p[0] > q[0]) {
                return Err(origin.at(
                    i,
                    *line,
                    format!(
                        "{} is not allowed: the first column must increase strictly (the point before is {})",
                        show(p),
                        show(q)
                    ),
                ));
            }
            if !(p[1] > q[1]) {
                return Err(origin.at(
                    i,
                    *line,
                    format!(
                        "{} is not allowed: the force must increase strictly, the curve is not monotonic (the point before is {})",
                        show(p),
                        show(q)
                    ),
                ));
            }
        }
    }
    let zero = rows.iter().position(|(p, _)| p[0] == 0.0);
    match zero {
        Some(i) if rows[i].0[1] != 0.0 => {
            return Err(origin.at(
                i,
                rows[i].1,
                format!(
                    "{} is not allowed: the curve passes through [0.0, 0.0] (no force at rest)",
                    show(&rows[i].0)
                ),
            ));
        }
        Some(i) if from_zero && i != 0 => {
            return Err(origin.at(
                0,
                rows[0].1,
                format!(
                    "{} is not allowed: the curve starts at [0.0, 0.0] (compression from the free length)",
                    show(&rows[0].0)
                ),
            ));
        }
        None => {
            return Err(origin.whole(
                "the curve has no point [0.0, 0.0]: it must pass through it (no force at rest)"
                    .into(),
            ));
        }
        Some(_) => {}
    }
    let si: Vec<[f64; 2]> = rows.iter().map(|(p, _)| [p[0] * x_scale, p[1]]).collect();
    Ok(Curve::new(&si))
}

/// A table's points, each with its line in a file (else its position).
type Rows = Vec<([f64; 2], usize)>;

/// Inline points or a file's rows, exactly one of them.
fn rows_of(
    section: &str,
    inline_key: &str,
    inline: Option<&Vec<[f64; 2]>>,
    file: Option<&String>,
    columns: [&str; 2],
    reader: &PartReader,
) -> Result<Option<(Rows, String)>, Invalid> {
    let key = format!("{section}.{inline_key}");
    let file_key = format!("{section}.file");
    match (inline, file) {
        (Some(_), Some(f)) => Err(Invalid::new(
            file_key,
            format!(
                "{f:?} is not allowed with {key}: give the curve inline or in a file, not both"
            ),
        )),
        (Some(t), None) => {
            for (i, p) in t.iter().enumerate() {
                finite(&format!("{key}[{i}]"), p[0])?;
                finite(&format!("{key}[{i}]"), p[1])?;
            }
            Ok(Some((
                t.iter().enumerate().map(|(i, p)| (*p, i)).collect(),
                key,
            )))
        }
        (None, Some(f)) => {
            let text = reader.text(&file_key, f)?;
            let origin = Origin::File {
                key: &file_key,
                file: f,
            };
            Ok(Some((csv_rows(&text, columns, &origin)?, file_key.clone())))
        }
        (None, None) => Ok(None),
    }
}

/// A measured damper in `[<prefix>damper]`, if it gives a curve; the knee keys refused with
/// it, `rating_velocity_m_s` without it.
pub fn damper_table(
    prefix: &str,
    d: &RawDamper,
    reader: &PartReader,
) -> Result<Option<DamperTable>, Invalid> {
    let section = format!("{prefix}damper");
    let Some((rows, key)) = rows_of(
        &section,
        "force_velocity_n",
        d.force_velocity_n.as_ref(),
        d.file.as_ref(),
        ["velocity_m_s", "force_n"],
        reader,
    )?
    else {
        if let Some(v) = d.rating_velocity_m_s {
            return Err(Invalid::new(
                format!("{section}.rating_velocity_m_s"),
                format!(
                    "{} m/s reads a measured curve's coefficients, but [{section}] gives no curve: add force_velocity_n or file",
                    Num(v)
                ),
            ));
        }
        return Ok(None);
    };
    for (name, given) in [
        ("knee_velocity_m_s", d.knee_velocity_m_s.is_some()),
        (
            "tension_knee_velocity_m_s",
            d.tension_knee_velocity_m_s.is_some(),
        ),
        (
            "compression_knee_velocity_m_s",
            d.compression_knee_velocity_m_s.is_some(),
        ),
        ("slope_after_knee", d.slope_after_knee.is_some()),
    ] {
        if given {
            return Err(Invalid::new(
                format!("{section}.{name}"),
                format!(
                    "not allowed with a measured curve ({key}): the curve is the damper, knee and all; leave out the knee keys of a blow-off damper"
                ),
            ));
        }
    }
    let origin = Origin::of(&key, d.file.as_deref());
    let curve = curve(&rows, &origin, false, 1.0)?;
    let vr_key = format!("{section}.rating_velocity_m_s");
    let vr = positive(
        &vr_key,
        d.rating_velocity_m_s.unwrap_or(DEFAULT_RATING_VELOCITY_M_S),
    )?;
    Ok(Some(DamperTable {
        curve,
        rating_velocity_m_s: vr,
    }))
}

/// A measured spring's curve in `[<prefix>spring]`, if it gives one (compression in m),
/// `kind = "levelled"` refused with it.
pub fn spring_curve(
    prefix: &str,
    s: &RawSpring,
    reader: &PartReader,
) -> Result<Option<Curve>, Invalid> {
    let section = format!("{prefix}spring");
    let Some((rows, key)) = rows_of(
        &section,
        "force_deflection_n",
        s.force_deflection_n.as_ref(),
        s.file.as_ref(),
        ["deflection_mm", "force_n"],
        reader,
    )?
    else {
        return Ok(None);
    };
    if s.kind == Some(crate::scenario::raw::RawSpringKind::Levelled) {
        return Err(Invalid::new(
            format!("{section}.kind"),
            format!(
                "\"levelled\" is not allowed with a measured curve ({key}): a levelled air spring's rate follows the load, a measured spring's its curve; give one of them"
            ),
        ));
    }
    let origin = Origin::of(&key, s.file.as_deref());
    curve(&rows, &origin, true, 1e-3).map(Some)
}

/// A corner's measured parts, read before the plan (the stages start from them).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Measured {
    pub damper: Option<DamperTable>,
    pub spring: Option<SpringTable>,
}

/// The measured parts of a corner's `[damper]` and `[spring]` sections (keys under
/// `prefix`), the spring's nominal rate under the corner's full-load sprung mass.
pub fn measured(
    prefix: &str,
    damper: Option<&RawDamper>,
    spring: Option<&RawSpring>,
    sprung_full_kg: f64,
    reader: &PartReader,
) -> Result<Measured, Invalid> {
    Ok(Measured {
        damper: damper
            .map(|d| damper_table(prefix, d, reader))
            .transpose()?
            .flatten(),
        spring: spring
            .map(|s| spring_curve(prefix, s, reader))
            .transpose()?
            .flatten()
            .map(|c| SpringTable::new(c, sprung_full_kg)),
    })
}

/// Where the measured parts of `[<prefix>damper]` and `[<prefix>spring]` are written.
pub fn sources(
    prefix: &str,
    measured: &Measured,
    damper: Option<&RawDamper>,
    spring: Option<&RawSpring>,
) -> crate::scenario::PartSources {
    let of = |file: Option<&String>, key: String| file.cloned().unwrap_or(key);
    crate::scenario::PartSources {
        damper: measured.damper.map(|_| {
            of(
                damper.and_then(|d| d.file.as_ref()),
                format!("{prefix}damper.force_velocity_n"),
            )
        }),
        spring: measured.spring.map(|_| {
            of(
                spring.and_then(|s| s.file.as_ref()),
                format!("{prefix}spring.force_deflection_n"),
            )
        }),
    }
}

impl Measured {
    /// The initial selection with each measured part as given (scale 1) in place of the
    /// frequency-domain value: the spring's nominal rate for `k0`; the damper's geometric
    /// mean equivalent coefficient for `c0`, and its ratio as the ratio the stages start at.
    pub fn initial(&self, i: Initial) -> Initial {
        let mut out = i;
        if let Some(s) = &self.spring {
            out.stiffness_n_per_m = s.nominal_rate_n_per_m;
            out.spring_measured = true;
        }
        if let Some(d) = &self.damper {
            let (ct, cc) = (d.tension_coefficient(), d.compression_coefficient());
            out.damping_ns_per_m = (ct * cc).sqrt();
            out.ratio = ct / cc;
            out.damper_measured = true;
        }
        out
    }
}
