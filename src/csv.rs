//! Comma-separated text as suspviz reads it (road profiles, measured parts, `suspviz
//! rainflow`): a header line naming the columns, then one record a line; blank lines and lines
//! starting with `#` are skipped; every field trimmed, and a field in double quotes (RFC 4180,
//! as pandas and spreadsheets quote a text with a comma) read without them, its commas kept
//! (a quoted field that spans lines is not read). Each reader names its own columns and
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
        header: fields(header),
        lines: Box::new(lines),
    })
}

/// A line's fields, split at its commas outside double quotes, each trimmed; a quoted field
/// is its text inside the quotes (a doubled quote in it stays doubled: no number has one).
/// Text between a closing quote and the next comma is dropped; an unclosed quote runs to the
/// end of the line.
fn fields(line: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let mut rest = line;
    loop {
        let t = rest.trim_start();
        let (field, after) = match t.strip_prefix('"') {
            Some(q) => {
                // The closing quote: the first one not doubled.
                let mut at = 0;
                let end = loop {
                    match q[at..].find('"') {
                        None => break None,
                        Some(p) if q[at + p + 1..].starts_with('"') => at += p + 2,
                        Some(p) => break Some(at + p),
                    }
                };
                match end {
                    None => (q.trim(), ""),
                    Some(e) => {
                        let tail = &q[e + 1..];
                        (q[..e].trim(), tail.find(',').map_or("", |c| &tail[c..]))
                    }
                }
            }
            None => match t.find(',') {
                None => (t.trim(), ""),
                Some(c) => (t[..c].trim(), &t[c..]),
            },
        };
        out.push(field);
        match after.strip_prefix(',') {
            Some(r) => rest = r,
            None => return out,
        }
    }
}

impl<'a> Iterator for Records<'a> {
    /// A record's line and its fields, or its line with the wrong number of fields.
    type Item = Result<(usize, Vec<&'a str>), FieldCount>;

    fn next(&mut self) -> Option<Self::Item> {
        let (line, l) = self.lines.next()?;
        let fields = fields(l);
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

#[cfg(test)]
mod tests {
    use super::fields;

    #[test]
    fn quoted_fields_keep_their_commas_and_lose_their_quotes() {
        assert_eq!(fields("0.5, 1.25 ,x"), ["0.5", "1.25", "x"]);
        assert_eq!(fields("0.0,0.0,\"a, b\""), ["0.0", "0.0", "a, b"]);
        assert_eq!(fields("\"0.00\",\"1.5\""), ["0.00", "1.5"]);
        assert_eq!(
            fields(" \"say \"\"hi\"\", ok\" ,2"),
            ["say \"\"hi\"\", ok", "2"]
        );
        assert_eq!(fields("1,,3,"), ["1", "", "3", ""]);
        assert_eq!(fields("\"open, 2"), ["open, 2"]);
        assert_eq!(fields(""), [""]);
    }
}
