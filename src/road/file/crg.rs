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

/// The four data formats of OpenCRG.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CrgFormat {
    /// LRFI: text, 10 characters a number, 8 numbers per 80-character record.
    Lrfi,
    /// LDFI: text, 20 characters a number, 4 numbers per 80-character record.
    Ldfi,
    /// KRBI: big-endian IEEE float32, 20 numbers per 80-byte record.
    Krbi,
    /// KDBI: big-endian IEEE float64, 10 numbers per 80-byte record.
    Kdbi,
}

impl CrgFormat {
    pub const ALL: [CrgFormat; 4] = [
        CrgFormat::Lrfi,
        CrgFormat::Ldfi,
        CrgFormat::Krbi,
        CrgFormat::Kdbi,
    ];

    /// The name as a CRG file writes it (`#:LRFI`).
    pub fn as_str(self) -> &'static str {
        match self {
            CrgFormat::Lrfi => "LRFI",
            CrgFormat::Ldfi => "LDFI",
            CrgFormat::Krbi => "KRBI",
            CrgFormat::Kdbi => "KDBI",
        }
    }

    /// The format named `s` (any case, surrounding blanks ignored).
    pub fn parse(s: &str) -> Option<Self> {
        let s = s.trim();
        Self::ALL
            .into_iter()
            .find(|f| f.as_str().eq_ignore_ascii_case(s))
    }

    fn is_text(self) -> bool {
        matches!(self, CrgFormat::Lrfi | CrgFormat::Ldfi)
    }
}

/// A CRG file that cannot be read: the line or record, and what is wrong (the caller adds the
/// file's name).
#[derive(Debug, thiserror::Error)]
pub enum CrgError {
    #[error("cannot read the file: {0}")]
    Unreadable(#[source] std::io::Error),
    #[error("no data: the file has no `$$$$` line starting the data block")]
    NoSeparator,
    #[error("line 1: not an OpenCRG file (it must start with a `$CT` comment block)")]
    NotCrg,
    #[error(
        "line {line}: $ROAD_CRG_FILE refers to another file: give the file that holds the data"
    )]
    OtherFile { line: usize },
    #[error("line {line}: {text:?} is not `KEY = value`")]
    NotKeyValue { line: usize, text: String },
    #[error("line {line}: {key} = {text:?} is not a number")]
    KeyNotANumber {
        line: usize,
        key: String,
        text: String,
    },
    #[error("line {line}: data format {text:?} is not one of LRFI, LDFI, KRBI, KDBI")]
    UnknownFormat { line: usize, text: String },
    #[error(
        "no data format: the $KD_Definition block needs a `#:LRFI`, `#:LDFI`, `#:KRBI` or `#:KDBI` line"
    )]
    NoFormat,
    #[error("$ROAD_CRG has no REFERENCE_LINE_INCREMENT (the spacing of the cross sections)")]
    NoIncrement,
    #[error("line {line}: REFERENCE_LINE_INCREMENT = {} must be > 0", num(.increment))]
    BadIncrement { line: usize, increment: f64 },
    #[error("line {line}: LONG_SECTION_V_INCREMENT = {} must be > 0", num(.increment))]
    BadVIncrement { line: usize, increment: f64 },
    #[error(
        "line {line}: {key} is given again (first on line {first}): which one holds is not clear"
    )]
    DuplicateKey {
        line: usize,
        key: String,
        first: usize,
    },
    #[error("no long sections: $KD_Definition defines no `D:long section` channel")]
    NoLongSections,
    #[error(
        "{count} long sections without lateral positions: give LONG_SECTION_V_INCREMENT (and _RIGHT or _LEFT) in $ROAD_CRG, or name them `long section at v = ...`"
    )]
    NoLateralPositions { count: usize },
    #[error(
        "LONG_SECTION_V_RIGHT = {}, LONG_SECTION_V_LEFT = {} and LONG_SECTION_V_INCREMENT = {} give {} long sections, but $KD_Definition defines {defined}",
        num(.right), num(.left), num(.increment), num(.count)
    )]
    SectionCount {
        right: f64,
        left: f64,
        increment: f64,
        count: f64,
        defined: usize,
    },
    #[error(
        "line {line}: long sections must be in increasing v (right to left); {v} follows {before}"
    )]
    LateralOrder { line: usize, v: f64, before: f64 },
    #[error("no data: the data block after the `$$$$` line holds no rows")]
    NoRows,
    #[error(
        "line {line}: REFERENCE_LINE_END_U = {} with START_U = {} and INCREMENT = {} means {} cross sections, but the data holds {rows}",
        num(.end), num(.start), num(.increment), num(.expected)
    )]
    RowCount {
        line: usize,
        end: f64,
        start: f64,
        increment: f64,
        expected: f64,
        rows: usize,
    },
    #[error("line {line}: a record is at most 80 characters ({chars} here)")]
    LongRecord { line: usize, chars: usize },
    #[error(
        "line {line}: wrong record length: {chars} characters hold {fields} numbers of {width} characters, expected {expected} ({} format, {channels} channels)",
        format.as_str()
    )]
    RecordLength {
        line: usize,
        chars: usize,
        fields: usize,
        width: usize,
        expected: usize,
        format: CrgFormat,
        channels: usize,
    },
    #[error("line {line}, number {number}: {text:?} is not a number")]
    NotANumber {
        line: usize,
        number: usize,
        text: String,
    },
    #[error("the data ends inside a row: its last row has {numbers} of {channels} numbers")]
    TextEndsInRow { numbers: usize, channels: usize },
    #[error(
        "wrong record length: the binary data is {bytes} bytes, not a whole number of 80-byte records (record {record} has {rest} bytes)"
    )]
    BinaryLength {
        bytes: usize,
        record: usize,
        rest: usize,
    },
    #[error(
        "record {record}: the data ends inside a row ({numbers} numbers after the last whole row of {channels}); the last record must be padded with NaN"
    )]
    BinaryEndsInRow {
        record: usize,
        numbers: usize,
        channels: usize,
    },
    #[error(
        "lateral_m = {} is outside the road: its long sections span v = {from} to {to} m",
        num(.lateral_m)
    )]
    LateralOutside { lateral_m: f64, from: f64, to: f64 },
    #[error("long section {section} (v = {v} m) holds only NaN: there is no road there")]
    SectionAllNan { section: usize, v: f64 },
    #[error("data row {row} (u = {u} m): the cross section holds only NaN")]
    CrossSectionAllNan { row: usize, u: f64 },
}

/// A number of a header as an error gives it: as written where it reads so, with an
/// exponent where it is absurdly large or small (1e-300, not 300 digits).
fn num(x: &f64) -> String {
    let a = x.abs();
    if a != 0.0 && !(1e-6..1e15).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// A CRG file read: cross sections every `increment_m` along the reference line, and the
/// elevation of each long section.
#[derive(Debug, Clone, PartialEq)]
pub struct Crg {
    pub format: CrgFormat,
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

/// A `D:` channel of `$KD_Definition`: its kind, its definition as written, and its line.
struct ChannelDef {
    kind: Channel,
    text: String,
    line: usize,
}

/// The header as read: the data format, the channels in data order, and the `KEY = value`
/// pairs of `$ROAD_CRG` (key in upper case, value, line).
struct Header {
    format: Option<CrgFormat>,
    channels: Vec<ChannelDef>,
    keys: Vec<(String, f64, usize)>,
}

impl Header {
    /// The value of `$ROAD_CRG` key `k` and its line.
    fn key(&self, k: &str) -> Option<(f64, usize)> {
        self.keys
            .iter()
            .find(|(name, ..)| name == k)
            .map(|&(_, v, n)| (v, n))
    }

    fn long_sections(&self) -> impl Iterator<Item = (usize, &ChannelDef)> {
        self.channels
            .iter()
            .enumerate()
            .filter(|(_, c)| c.kind == Channel::Long)
    }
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
pub fn read(path: &Path) -> Result<Crg, CrgError> {
    let bytes = std::fs::read(path).map_err(CrgError::Unreadable)?;
    parse(&bytes)
}

/// Reads the bytes of a CRG file.
pub fn parse(bytes: &[u8]) -> Result<Crg, CrgError> {
    let (lines, data_start, sep_line) = header_lines(bytes)?;
    let header = header_blocks(&lines)?;
    let format = header.format.ok_or(CrgError::NoFormat)?;
    let (increment, inc_line) = header
        .key("REFERENCE_LINE_INCREMENT")
        .ok_or(CrgError::NoIncrement)?;
    if !(increment.is_finite() && increment > 0.0) {
        return Err(CrgError::BadIncrement {
            line: inc_line,
            increment,
        });
    }
    let v_m = lateral_offsets(&header)?;

    // Data rows.
    let nch = header.channels.len();
    let data = &bytes[data_start..];
    let values: Vec<Vec<f64>> = if format.is_text() {
        text_rows(data, nch, format, sep_line)?
    } else {
        binary_rows(data, nch, format)?
    };
    if values.is_empty() {
        return Err(CrgError::NoRows);
    }
    let rows = values.len();
    if let (Some((s, _)), Some((e, n))) = (
        header.key("REFERENCE_LINE_START_U"),
        header.key("REFERENCE_LINE_END_U"),
    ) {
        let expected = ((e - s) / increment).round() + 1.0;
        if expected != rows as f64 {
            return Err(CrgError::RowCount {
                line: n,
                end: e,
                start: s,
                increment,
                expected,
                rows,
            });
        }
    }
    let z = long_sections(&header, &values, increment, &v_m);
    Ok(Crg {
        format,
        increment_m: increment,
        v_m,
        z,
    })
}

/// The header lines (number, text), where the data starts and the separator's line number.
type HeaderLines = (Vec<(usize, String)>, usize, usize);

/// The header lines (number, text) up to the `$$$$` separator, where the data starts (after
/// the separator's newline) and the separator's line number.
fn header_lines(bytes: &[u8]) -> Result<HeaderLines, CrgError> {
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
        return Err(CrgError::NoSeparator);
    };
    if !lines
        .first()
        .is_some_and(|(_, l)| l.trim_start().to_ascii_uppercase().starts_with("$CT"))
    {
        return Err(CrgError::NotCrg);
    }
    Ok((lines, data_start, sep_line))
}

/// The header blocks read: `$ROAD_CRG`'s keys and `$KD_Definition`'s format and channels.
fn header_blocks(lines: &[(usize, String)]) -> Result<Header, CrgError> {
    let mut block = String::new();
    let mut header = Header {
        format: None,
        channels: Vec::new(),
        keys: Vec::new(),
    };
    for (n, line) in lines {
        if line.starts_with('*') {
            continue;
        }
        if let Some(rest) = line.strip_prefix('$') {
            block = strip(rest).trim().to_ascii_uppercase();
            if block == "ROAD_CRG_FILE" {
                return Err(CrgError::OtherFile { line: *n });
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
                    return Err(CrgError::NotKeyValue {
                        line: *n,
                        text: l.trim().to_owned(),
                    });
                };
                let v: f64 = v.trim().parse().map_err(|_| CrgError::KeyNotANumber {
                    line: *n,
                    key: k.trim().to_owned(),
                    text: v.trim().to_owned(),
                })?;
                let key = k.trim().to_ascii_uppercase();
                if let Some(&(_, _, first)) = header.keys.iter().find(|(name, ..)| *name == key) {
                    return Err(CrgError::DuplicateKey {
                        line: *n,
                        key,
                        first,
                    });
                }
                header.keys.push((key, v, *n));
            }
            "KD_DEFINITION" => {
                let t = l.trim();
                if let Some(f) = t.strip_prefix("#:") {
                    let format = CrgFormat::parse(f).ok_or_else(|| CrgError::UnknownFormat {
                        line: *n,
                        text: f.trim().to_owned(),
                    })?;
                    header.format = Some(format);
                } else if let Some(d) = t.strip_prefix("D:") {
                    header.channels.push(ChannelDef {
                        kind: channel_kind(d),
                        text: d.trim().to_owned(),
                        line: *n,
                    });
                }
            }
            _ => {}
        }
    }
    Ok(header)
}

/// What a `D:` channel holds, from its name.
fn channel_kind(definition: &str) -> Channel {
    let name = definition
        .split(',')
        .next()
        .unwrap_or("")
        .trim()
        .to_ascii_lowercase();
    if name.starts_with("long section") {
        Channel::Long
    } else if name.contains("slope") {
        Channel::Slope
    } else if name.contains("banking") {
        Channel::Banking
    } else {
        Channel::Other
    }
}

/// The lateral offset of each long section: from the names, else from
/// LONG_SECTION_V_RIGHT/LEFT/INCREMENT; increasing.
fn lateral_offsets(header: &Header) -> Result<Vec<f64>, CrgError> {
    let longs: Vec<&ChannelDef> = header.long_sections().map(|(_, c)| c).collect();
    if longs.is_empty() {
        return Err(CrgError::NoLongSections);
    }
    let named: Vec<Option<f64>> = longs.iter().map(|c| v_of_name(&c.text)).collect();
    let v_m: Vec<f64> = if named.iter().all(Option::is_some) {
        named.into_iter().flatten().collect()
    } else {
        let right = header.key("LONG_SECTION_V_RIGHT").map(|k| k.0);
        let left = header.key("LONG_SECTION_V_LEFT").map(|k| k.0);
        let inc = match header.key("LONG_SECTION_V_INCREMENT") {
            Some((i, line)) if !(i > 0.0 && i.is_finite()) => {
                return Err(CrgError::BadVIncrement { line, increment: i });
            }
            k => k.map(|k| k.0),
        };
        let (r, i) = match (right, left, inc) {
            (Some(r), _, Some(i)) => (r, i),
            (None, Some(l), Some(i)) => (l - i * (longs.len() - 1) as f64, i),
            (Some(r), Some(l), None) if longs.len() > 1 => (r, (l - r) / (longs.len() - 1) as f64),
            // Only the increment: the sections centred on the reference line.
            (None, None, Some(i)) => (-((longs.len() - 1) as f64) * 0.5 * i, i),
            _ if longs.len() == 1 => (0.0, 1.0),
            _ => {
                return Err(CrgError::NoLateralPositions { count: longs.len() });
            }
        };
        if let (Some(r), Some(l)) = (right, left) {
            let count = ((l - r) / i).round() + 1.0;
            if count != longs.len() as f64 {
                return Err(CrgError::SectionCount {
                    right: r,
                    left: l,
                    increment: i,
                    count,
                    defined: longs.len(),
                });
            }
        }
        (0..longs.len()).map(|k| r + k as f64 * i).collect()
    };
    if let Some(w) = v_m
        .windows(2)
        .position(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
    {
        return Err(CrgError::LateralOrder {
            line: longs[w + 1].line,
            v: v_m[w + 1],
            before: v_m[w],
        });
    }
    Ok(v_m)
}

/// The elevation of each long section at each row: its channel, plus the reference line's
/// elevation (integrated from its slope) and banking·v.
fn long_sections(
    header: &Header,
    values: &[Vec<f64>],
    increment: f64,
    v_m: &[f64],
) -> Vec<Vec<f64>> {
    let rows = values.len();
    let col = |k: Channel| header.channels.iter().position(|c| c.kind == k);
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
    header
        .long_sections()
        .enumerate()
        .map(|(k, (c, _))| {
            (0..rows)
                .map(|i| {
                    let b = bank.map_or(0.0, |b| values[i][b]);
                    values[i][c] + zref[i] + if b.is_finite() { b * v_m[k] } else { 0.0 }
                })
                .collect()
        })
        .collect()
}

fn text_rows(
    data: &[u8],
    nch: usize,
    format: CrgFormat,
    sep_line: usize,
) -> Result<Vec<Vec<f64>>, CrgError> {
    let (width, per_record) = if format == CrgFormat::Lrfi {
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
            return Err(CrgError::LongRecord {
                line: n,
                chars: chars.len(),
            });
        }
        let expect = if rec_in_row + 1 == records_per_row {
            nch - rec_in_row * per_record
        } else {
            per_record
        };
        let fields = chars.len().div_ceil(width);
        if fields != expect {
            return Err(CrgError::RecordLength {
                line: n,
                chars: chars.len(),
                fields,
                width,
                expected: expect,
                format,
                channels: nch,
            });
        }
        for f in 0..fields {
            let s: String = chars[f * width..((f + 1) * width).min(chars.len())]
                .iter()
                .collect();
            let t = s.trim();
            let v = if t.starts_with('*') {
                f64::NAN
            } else {
                t.parse::<f64>().map_err(|_| CrgError::NotANumber {
                    line: n,
                    number: f + 1,
                    text: t.to_owned(),
                })?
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
        return Err(CrgError::TextEndsInRow {
            numbers: row.len(),
            channels: nch,
        });
    }
    Ok(rows)
}

fn binary_rows(data: &[u8], nch: usize, format: CrgFormat) -> Result<Vec<Vec<f64>>, CrgError> {
    if !data.len().is_multiple_of(80) {
        return Err(CrgError::BinaryLength {
            bytes: data.len(),
            record: data.len() / 80 + 1,
            rest: data.len() % 80,
        });
    }
    let size = if format == CrgFormat::Krbi { 4 } else { 8 };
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
        return Err(CrgError::BinaryEndsInRow {
            record: at * size / 80 + 1,
            numbers: vals.len() - rows * nch,
            channels: nch,
        });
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
pub fn long_section(c: &Crg, v: f64) -> Result<Vec<f64>, CrgError> {
    let (lo, hi) = (c.v_m[0], *c.v_m.last().expect("at least one section"));
    if !(v >= lo - 1e-9 && v <= hi + 1e-9) {
        return Err(CrgError::LateralOutside {
            lateral_m: v,
            from: lo,
            to: hi,
        });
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
            return Err(CrgError::SectionAllNan {
                section: s + 1,
                v: c.v_m[s],
            });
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
                return Err(CrgError::CrossSectionAllNan {
                    row: i + 1,
                    u: i as f64 * c.increment_m,
                });
            }
        }
    }
    Ok(out)
}
