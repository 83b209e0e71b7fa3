//! ASAM OpenCRG road files (docs/model.md §3.6): the header blocks, the long sections, and the
//! four data formats, read.
//!
//! A file is text header blocks (`$CT`, `$ROAD_CRG`, `$KD_Definition`, ...; each opened by a
//! `$KEYWORD` line and closed by a line starting with `$`), then a separator line starting
//! with `$$$$`, then the data: one row per cross section `u = start + i·increment`, one
//! value per `D:` channel. Formats: LRFI / LDFI text, 10 / 20 characters a number, 8 / 4
//! numbers per 80-byte record, each row starting a new record, NaN written as a field
//! starting with `*`; KRBI / KDBI big-endian IEEE float32 / float64, 20 / 10 numbers per
//! 80-byte record, records filled one after the other, the last one padded with NaN.
//!
//! Channels: `long section ...` (elevation along u at a lateral offset v, m), `reference
//! line slope` (m/m, integrated into the reference line's elevation), `reference line
//! banking` (m/m, adds `banking·v`); `reference line phi` (heading) and `x`/`y` do not change
//! the vertical profile along u and are read past. NaN in a long section is handled as
//! OpenCRG's default (`GRID_NAN_MODE = 2`, keep last): the nearest value of the same cross
//! section in the direction of v.
//!
//! suspviz reads CRG files; the shipped binary one is written by `scripts/make_roads.py`.

use std::path::Path;

/// The four data formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Lrfi,
    Ldfi,
    Krbi,
    Kdbi,
}

impl Format {
    pub fn as_str(self) -> &'static str {
        match self {
            Format::Lrfi => "LRFI",
            Format::Ldfi => "LDFI",
            Format::Krbi => "KRBI",
            Format::Kdbi => "KDBI",
        }
    }
    fn parse(s: &str) -> Option<Self> {
        match s.trim().to_ascii_uppercase().as_str() {
            "LRFI" => Some(Format::Lrfi),
            "LDFI" => Some(Format::Ldfi),
            "KRBI" => Some(Format::Krbi),
            "KDBI" => Some(Format::Kdbi),
            _ => None,
        }
    }
}

/// A CRG file read: cross sections every `increment_m` along the reference line, and the
/// elevation of each long section.
#[derive(Debug, Clone, PartialEq)]
pub struct Crg {
    pub format: Format,
    pub increment_m: f64,
    /// Lateral offset of each long section, m (left positive), increasing.
    pub v_m: Vec<f64>,
    /// `z[section][row]`, m, the reference line's slope and banking included; NaN kept.
    pub z: Vec<Vec<f64>>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Channel {
    Long,
    Slope,
    Banking,
    Other,
}

/// Removes an in-line `!` comment.
fn strip(line: &str) -> &str {
    line.split('!').next().unwrap_or("").trim_end()
}

/// The lateral offset in a long section's name (`long section at v = -1.500,m`), if any.
fn v_of_name(name: &str) -> Option<f64> {
    let at = name
        .to_ascii_lowercase()
        .find("v =")
        .or_else(|| name.to_ascii_lowercase().find("v="))?;
    let rest = &name[at..];
    let rest = &rest[rest.find('=')? + 1..];
    rest.split(',').next()?.trim().parse().ok()
}

/// Reads a CRG file. Errors name the line or record and what is wrong (the caller adds the
/// file's name).
pub fn read(path: &Path) -> Result<Crg, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read the file: {e}"))?;
    parse(&bytes)
}

pub fn parse(bytes: &[u8]) -> Result<Crg, String> {
    // Header lines up to the `$$$$` separator; the data follows its newline.
    let mut pos = 0;
    let mut lines: Vec<(usize, String)> = Vec::new();
    let mut data_start = None;
    let mut line_no = 0;
    while pos < bytes.len() {
        let end = bytes[pos..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |i| pos + i);
        line_no += 1;
        // ISO-8859-1: every byte is a character.
        let line: String = bytes[pos..end]
            .iter()
            .map(|&b| b as char)
            .collect::<String>()
            .trim_end_matches('\r')
            .to_owned();
        pos = (end + 1).min(bytes.len());
        if line.starts_with("$$$$") {
            data_start = Some((pos, line_no));
            break;
        }
        lines.push((line_no, line));
    }
    let Some((data_start, sep_line)) = data_start else {
        return Err("no data: the file has no `$$$$` line starting the data block".into());
    };
    if !lines
        .first()
        .is_some_and(|(_, l)| l.trim_start().to_ascii_uppercase().starts_with("$CT"))
    {
        return Err(
            "line 1: not an OpenCRG file (it must start with a `$CT` comment block)".into(),
        );
    }

    // Header blocks.
    let mut block = String::new();
    let mut format = None;
    let mut channels: Vec<(Channel, String, usize)> = Vec::new();
    let mut keys: Vec<(String, f64, usize)> = Vec::new();
    for (n, line) in &lines {
        if line.starts_with('*') {
            continue;
        }
        if let Some(rest) = line.strip_prefix('$') {
            block = strip(rest).trim().to_ascii_uppercase();
            if block == "ROAD_CRG_FILE" {
                return Err(format!(
                    "line {n}: $ROAD_CRG_FILE refers to another file: give the file that holds the data"
                ));
            }
            continue;
        }
        let l = strip(line);
        match block.as_str() {
            "ROAD_CRG" | "CRG_ROAD" => {
                if l.trim().is_empty() {
                    continue;
                }
                let Some((k, v)) = l.split_once('=') else {
                    return Err(format!("line {n}: {:?} is not `KEY = value`", l.trim()));
                };
                let v: f64 = v.trim().parse().map_err(|_| {
                    format!("line {n}: {} = {:?} is not a number", k.trim(), v.trim())
                })?;
                keys.push((k.trim().to_ascii_uppercase(), v, *n));
            }
            "KD_DEFINITION" => {
                let t = l.trim();
                if let Some(f) = t.strip_prefix("#:") {
                    format = Some(Format::parse(f).ok_or_else(|| {
                        format!(
                            "line {n}: data format {:?} is not one of LRFI, LDFI, KRBI, KDBI",
                            f.trim()
                        )
                    })?);
                } else if let Some(d) = t.strip_prefix("D:") {
                    let name = d
                        .split(',')
                        .next()
                        .unwrap_or("")
                        .trim()
                        .to_ascii_lowercase();
                    let kind = if name.starts_with("long section") {
                        Channel::Long
                    } else if name.contains("slope") {
                        Channel::Slope
                    } else if name.contains("banking") {
                        Channel::Banking
                    } else {
                        Channel::Other
                    };
                    channels.push((kind, d.trim().to_owned(), *n));
                }
            }
            _ => {}
        }
    }
    let key = |k: &str| {
        keys.iter()
            .find(|(name, ..)| name == k)
            .map(|&(_, v, n)| (v, n))
    };
    let format = format.ok_or("no data format: the $KD_Definition block needs a `#:LRFI`, `#:LDFI`, `#:KRBI` or `#:KDBI` line")?;
    let (increment, inc_line) = key("REFERENCE_LINE_INCREMENT")
        .ok_or("$ROAD_CRG has no REFERENCE_LINE_INCREMENT (the spacing of the cross sections)")?;
    if !(increment.is_finite() && increment > 0.0) {
        return Err(format!(
            "line {inc_line}: REFERENCE_LINE_INCREMENT = {increment} must be > 0"
        ));
    }
    let longs: Vec<&(Channel, String, usize)> =
        channels.iter().filter(|c| c.0 == Channel::Long).collect();
    if longs.is_empty() {
        return Err("no long sections: $KD_Definition defines no `D:long section` channel".into());
    }
    // Lateral offsets: from the names, else from LONG_SECTION_V_RIGHT/LEFT/INCREMENT.
    let named: Vec<Option<f64>> = longs.iter().map(|c| v_of_name(&c.1)).collect();
    let v_m: Vec<f64> = if named.iter().all(Option::is_some) {
        named.into_iter().flatten().collect()
    } else {
        let right = key("LONG_SECTION_V_RIGHT").map(|k| k.0);
        let left = key("LONG_SECTION_V_LEFT").map(|k| k.0);
        let inc = key("LONG_SECTION_V_INCREMENT").map(|k| k.0);
        let (r, i) = match (right, left, inc) {
            (Some(r), _, Some(i)) => (r, i),
            (None, Some(l), Some(i)) => (l - i * (longs.len() - 1) as f64, i),
            (Some(r), Some(l), None) if longs.len() > 1 => (r, (l - r) / (longs.len() - 1) as f64),
            // Only the increment: the sections centred on the reference line.
            (None, None, Some(i)) => (-((longs.len() - 1) as f64) * 0.5 * i, i),
            _ if longs.len() == 1 => (0.0, 1.0),
            _ => {
                return Err(format!(
                    "{} long sections without lateral positions: give LONG_SECTION_V_INCREMENT (and _RIGHT or _LEFT) in $ROAD_CRG, or name them `long section at v = ...`",
                    longs.len()
                ));
            }
        };
        if let (Some(r), Some(l)) = (right, left) {
            let count = ((l - r) / i).round() as i64 + 1;
            if count != longs.len() as i64 {
                return Err(format!(
                    "LONG_SECTION_V_RIGHT = {r}, LONG_SECTION_V_LEFT = {l} and LONG_SECTION_V_INCREMENT = {i} give {count} long sections, but $KD_Definition defines {}",
                    longs.len()
                ));
            }
        }
        (0..longs.len()).map(|k| r + k as f64 * i).collect()
    };
    if let Some(w) = v_m
        .windows(2)
        .position(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
    {
        return Err(format!(
            "line {}: long sections must be in increasing v (right to left); {} follows {}",
            longs[w + 1].2,
            v_m[w + 1],
            v_m[w]
        ));
    }

    // Data rows.
    let nch = channels.len();
    let data = &bytes[data_start..];
    let values: Vec<Vec<f64>> = match format {
        Format::Lrfi | Format::Ldfi => text_rows(data, nch, format, sep_line)?,
        Format::Krbi | Format::Kdbi => binary_rows(data, nch, format)?,
    };
    if values.is_empty() {
        return Err("no data: the data block after the `$$$$` line holds no rows".into());
    }
    let rows = values.len();
    if let (Some((s, _)), Some((e, n))) =
        (key("REFERENCE_LINE_START_U"), key("REFERENCE_LINE_END_U"))
    {
        let expected = ((e - s) / increment).round() as i64 + 1;
        if expected != rows as i64 {
            return Err(format!(
                "line {n}: REFERENCE_LINE_END_U = {e} with START_U = {s} and INCREMENT = {increment} means {expected} cross sections, but the data holds {rows}"
            ));
        }
    }
    // Reference line elevation from its slope; banking adds banking·v.
    let col = |k: Channel| channels.iter().position(|c| c.0 == k);
    let mut zref = vec![0.0; rows];
    if let Some(c) = col(Channel::Slope) {
        for i in 1..rows {
            let (a, b) = (values[i - 1][c], values[i][c]);
            let s = if a.is_finite() && b.is_finite() {
                0.5 * (a + b)
            } else {
                0.0
            };
            zref[i] = zref[i - 1] + s * increment;
        }
    }
    let bank = col(Channel::Banking);
    let mut z = Vec::with_capacity(longs.len());
    let long_cols: Vec<usize> = channels
        .iter()
        .enumerate()
        .filter(|(_, c)| c.0 == Channel::Long)
        .map(|(i, _)| i)
        .collect();
    for (k, &c) in long_cols.iter().enumerate() {
        z.push(
            (0..rows)
                .map(|i| {
                    let b = bank.map_or(0.0, |b| values[i][b]);
                    values[i][c] + zref[i] + if b.is_finite() { b * v_m[k] } else { 0.0 }
                })
                .collect(),
        );
    }
    Ok(Crg {
        format,
        increment_m: increment,
        v_m,
        z,
    })
}

fn text_rows(
    data: &[u8],
    nch: usize,
    format: Format,
    sep_line: usize,
) -> Result<Vec<Vec<f64>>, String> {
    let (width, per_record) = if format == Format::Lrfi {
        (10, 8)
    } else {
        (20, 4)
    };
    let records_per_row = nch.div_ceil(per_record);
    let text: String = data.iter().map(|&b| b as char).collect();
    let mut rows = Vec::new();
    let mut row: Vec<f64> = Vec::with_capacity(nch);
    let mut rec_in_row = 0;
    for (i, line) in text.split('\n').enumerate() {
        let line = line.trim_end_matches('\r');
        let n = sep_line + 1 + i;
        if line.trim().is_empty() {
            continue;
        }
        let chars: Vec<char> = line.chars().collect();
        if chars.len() > 80 {
            return Err(format!(
                "line {n}: a record is at most 80 characters ({} here)",
                chars.len()
            ));
        }
        let expect = if rec_in_row + 1 == records_per_row {
            nch - rec_in_row * per_record
        } else {
            per_record
        };
        let fields = chars.len().div_ceil(width);
        if fields != expect {
            return Err(format!(
                "line {n}: wrong record length: {} characters hold {fields} numbers of {width} characters, expected {expect} ({} format, {nch} channels)",
                chars.len(),
                format.as_str()
            ));
        }
        for f in 0..fields {
            let s: String = chars[f * width..((f + 1) * width).min(chars.len())]
                .iter()
                .collect();
            let t = s.trim();
            let v = if t.starts_with('*') {
                f64::NAN
            } else {
                t.parse::<f64>()
                    .map_err(|_| format!("line {n}, number {}: {t:?} is not a number", f + 1))?
            };
            row.push(v);
        }
        rec_in_row += 1;
        if rec_in_row == records_per_row {
            rows.push(std::mem::replace(&mut row, Vec::with_capacity(nch)));
            rec_in_row = 0;
        }
    }
    if !row.is_empty() {
        return Err(format!(
            "the data ends inside a row: its last row has {} of {nch} numbers",
            row.len()
        ));
    }
    Ok(rows)
}

fn binary_rows(data: &[u8], nch: usize, format: Format) -> Result<Vec<Vec<f64>>, String> {
    if !data.len().is_multiple_of(80) {
        return Err(format!(
            "wrong record length: the binary data is {} bytes, not a whole number of 80-byte records (record {} has {} bytes)",
            data.len(),
            data.len() / 80 + 1,
            data.len() % 80
        ));
    }
    let size = if format == Format::Krbi { 4 } else { 8 };
    let vals: Vec<f64> = data
        .chunks_exact(size)
        .map(|c| {
            if size == 4 {
                f32::from_be_bytes([c[0], c[1], c[2], c[3]]) as f64
            } else {
                f64::from_be_bytes(c.try_into().expect("8 bytes"))
            }
        })
        .collect();
    let rows = vals.len() / nch;
    if let Some(i) = vals[rows * nch..].iter().position(|v| !v.is_nan()) {
        let at = rows * nch + i;
        return Err(format!(
            "record {}: the data ends inside a row ({} numbers after the last whole row of {nch}); the last record must be padded with NaN",
            at * size / 80 + 1,
            vals.len() - rows * nch
        ));
    }
    // Padding is at most one record's worth; a whole NaN row at the end is padding too.
    let mut out: Vec<Vec<f64>> = vals.chunks_exact(nch).map(<[f64]>::to_vec).collect();
    while out.last().is_some_and(|r| r.iter().all(|v| v.is_nan()))
        && out.len() * nch * size > data.len() - 80
    {
        out.pop();
    }
    Ok(out)
}

/// The long section at lateral offset `v`: linear between the two neighbouring sections, a
/// NaN replaced by the nearest value of its cross section in v (keep last). Errors: `v`
/// outside the sections, a long section it uses holding only NaN, a cross section all NaN.
pub fn long_section(c: &Crg, v: f64) -> Result<Vec<f64>, String> {
    let (lo, hi) = (c.v_m[0], *c.v_m.last().expect("at least one section"));
    if !(v >= lo - 1e-9 && v <= hi + 1e-9) {
        return Err(format!(
            "lateral_m = {v} is outside the road: its long sections span v = {lo} to {hi} m"
        ));
    }
    let k = c
        .v_m
        .iter()
        .rposition(|&s| s <= v + 1e-9)
        .unwrap_or(0)
        .min(c.v_m.len().saturating_sub(2));
    let (a, b, w) = if c.v_m.len() == 1 {
        (0, 0, 0.0)
    } else {
        (
            k,
            k + 1,
            ((v - c.v_m[k]) / (c.v_m[k + 1] - c.v_m[k])).clamp(0.0, 1.0),
        )
    };
    for s in [a, b] {
        if c.z[s].iter().all(|z| z.is_nan()) {
            return Err(format!(
                "long section {} (v = {} m) holds only NaN: there is no road there",
                s + 1,
                c.v_m[s]
            ));
        }
    }
    let rows = c.z[0].len();
    let mut out = Vec::with_capacity(rows);
    for i in 0..rows {
        let at = |s: usize| -> Option<f64> {
            if c.z[s][i].is_finite() {
                return Some(c.z[s][i]);
            }
            // Nearest finite value of this cross section, towards the reference line first.
            (1..c.v_m.len()).find_map(|d| {
                let toward = if c.v_m[s] > 0.0 {
                    s.checked_sub(d)
                } else {
                    Some(s + d).filter(|&j| j < c.v_m.len())
                };
                let away = if c.v_m[s] > 0.0 {
                    Some(s + d).filter(|&j| j < c.v_m.len())
                } else {
                    s.checked_sub(d)
                };
                [toward, away]
                    .into_iter()
                    .flatten()
                    .map(|j| c.z[j][i])
                    .find(|z| z.is_finite())
            })
        };
        match (at(a), at(b)) {
            (Some(za), Some(zb)) => out.push(za + w * (zb - za)),
            _ => {
                return Err(format!(
                    "data row {} (u = {} m): the cross section holds only NaN",
                    i + 1,
                    i as f64 * c.increment_m
                ));
            }
        }
    }
    Ok(out)
}
