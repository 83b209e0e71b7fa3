//! Comma-separated text as suspviz reads it (road profiles, measured parts, `suspviz
//! rainflow`): a header line naming the columns, then one record a line; blank lines and lines
//! starting with `#` are skipped; every field trimmed. Each reader names its own columns and
//! words its own errors; the lines they name are the file's (1-based).

/// Where a file's bytes stop being UTF-8 text: the 1-based line and byte of the first
/// byte that is not (a Latin-1 or Windows-1252 export, say).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct NotUtf8 {
    pub line: usize,
    pub byte: usize,
}

/// A file's `bytes` as text, or where they are not UTF-8 (lines counted as [`records`]
/// counts them).
pub(crate) fn text(bytes: Vec<u8>) -> Result<String, NotUtf8> {
    String::from_utf8(bytes).map_err(|e| {
        let ok = e.utf8_error().valid_up_to();
        NotUtf8 {
            line: 1 + e.as_bytes()[..ok].iter().filter(|&&b| b == b'\n').count(),
            byte: ok + 1,
        }
    })
}

/// A record whose field count is not the header's.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct FieldCount {
    pub line: usize,
    pub fields: usize,
    pub header: usize,
}

/// The header's names and the records after it, read one at a time.
pub(crate) struct Records<'a> {
    pub header: Vec<&'a str>,
    lines: Box<dyn Iterator<Item = (usize, &'a str)> + 'a>,
}

/// `text`'s header and records; `None` when it has no header (no line but blank ones and
/// comments).
pub(crate) fn records(text: &str) -> Option<Records<'_>> {
    // A byte-order mark (as spreadsheet programs write) is not part of the first name.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l))
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (_, header) = lines.next()?;
    Some(Records {
        // A quoted name is the name without its quotes.
        header: header
            .split(',')
            .map(|n| {
                let n = n.trim();
                n.strip_prefix('"')
                    .and_then(|n| n.strip_suffix('"'))
                    .unwrap_or(n)
            })
            .collect(),
        lines: Box::new(lines),
    })
}

impl<'a> Iterator for Records<'a> {
    /// A record's line and its fields, or its line with the wrong number of fields.
    type Item = Result<(usize, Vec<&'a str>), FieldCount>;

    fn next(&mut self) -> Option<Self::Item> {
        let (line, l) = self.lines.next()?;
        let fields: Vec<&str> = l.split(',').map(str::trim).collect();
        Some(if fields.len() == self.header.len() {
            Ok((line, fields))
        } else {
            Err(FieldCount {
                line,
                fields: fields.len(),
                header: self.header.len(),
            })
        })
    }
}
