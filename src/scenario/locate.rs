//! Places in a scenario file: the file, line and column of a TOML error or of a key that
//! validation refuses, from toml's spanned document tree (or, for text that is not TOML, read
//! off the text), and the messages made readable.

use std::path::Path;

use toml::de::{DeTable, DeValue};

use super::ScenarioError;

/// The tables every scenario needs (`initial` has defaults; `matching`/`design` are checked
/// in validation).
const TOP_LEVEL_SECTIONS: [&str; 4] = ["vehicle", "limits", "road", "run"];

/// Control characters (a stray `\r`, NUL) escaped, so that an error stays one printable line
/// whatever the file holds.
fn one_line(s: &str) -> String {
    if !s.chars().any(char::is_control) {
        return s.to_owned();
    }
    s.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

/// serde's Rust type names in words a scenario author knows.
fn plain_words(message: &str) -> String {
    [
        ("expected f64", "expected a number"),
        ("expected u64", "expected a whole number >= 0"),
        ("expected u32", "expected a whole number >= 0"),
        ("expected a sequence", "expected a list"),
        ("invalid type: sequence,", "invalid type: list,"),
        ("invalid type: map,", "invalid type: table,"),
        ("expected a map", "expected a table"),
    ]
    .iter()
    .fold(message.to_owned(), |m, (from, to)| m.replace(from, to))
}

/// A TOML syntax error's message, with the offending line quoted.
fn syntax_message(message: &str, line: &str) -> String {
    let code = strip_comment(line);
    if let Some(eq) = find_outside_quotes(code, |c| c == '=')
        && code[eq + 1..].trim().is_empty()
    {
        return format!("no value after `=` in `{}`", code.trim());
    }
    let quoted: String = line.trim().chars().take(80).collect();
    if message == "duplicate key" {
        return format!("duplicate key: `{quoted}` sets a key that is already set above");
    }
    if quoted.is_empty() {
        message.to_owned()
    } else {
        format!("{message}: `{quoted}`")
    }
}

/// Byte index of the first character outside quoted strings that satisfies `pred`.
fn find_outside_quotes(s: &str, pred: impl Fn(char) -> bool) -> Option<usize> {
    let mut quote: Option<char> = None;
    let mut escaped = false;
    for (i, c) in s.char_indices() {
        match quote {
            Some(q) => {
                if escaped {
                    escaped = false;
                } else if c == '\\' && q == '"' {
                    escaped = true;
                } else if c == q {
                    quote = None;
                }
            }
            None if c == '"' || c == '\'' => quote = Some(c),
            None if pred(c) => return Some(i),
            None => {}
        }
    }
    None
}

/// A line without its comment.
fn strip_comment(line: &str) -> &str {
    let line = line.trim_end_matches(['\n', '\r']);
    find_outside_quotes(line, |c| c == '#').map_or(line, |i| &line[..i])
}

/// Open minus closed brackets and braces outside strings.
fn bracket_balance(code: &str) -> i64 {
    let mut depth = 0;
    let mut rest = code;
    while let Some(i) = find_outside_quotes(rest, |c| "[]{}".contains(c)) {
        depth += if matches!(rest.as_bytes()[i], b'[' | b'{') {
            1
        } else {
            -1
        };
        rest = &rest[i + 1..];
    }
    depth
}

/// For text that is not TOML: the dotted key on the line that holds byte `at` (the table
/// header in force, then the key before `=`, or the key whose multi-line value it is in),
/// and that line. A best effort, for error messages only.
fn key_near(text: &str, at: usize) -> (String, &str) {
    let join = |header: &str, key: &str| match (header.is_empty(), key.is_empty()) {
        (true, _) => key.to_owned(),
        (false, true) => header.to_owned(),
        (false, false) => format!("{header}.{key}"),
    };
    let mut header = String::new();
    let mut key = String::new();
    let mut depth = 0i64;
    let mut start = 0;
    for line in text.split_inclusive('\n') {
        let end = start + line.len();
        let here = at < end || end >= text.len();
        let code = strip_comment(line);
        if depth > 0 {
            depth = (depth + bracket_balance(code)).max(0);
        } else if code.trim_start().starts_with('[') {
            let name = code.trim().trim_start_matches('[');
            let name = name.split(']').next().unwrap_or(name).trim();
            header = name.to_owned();
            key.clear();
            if here {
                return (header, line.trim_end());
            }
        } else if let Some(eq) = find_outside_quotes(code, |c| c == '=') {
            key = code[..eq].trim().to_owned();
            depth = bracket_balance(&code[eq + 1..]).max(0);
        } else if here {
            // No `=`: take the first word as the key the author meant to set.
            let word: String = code
                .trim()
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || "_-.\"'".contains(*c))
                .collect();
            key = word;
        }
        if here {
            return (join(&header, &key), line.trim_end());
        }
        start = end;
    }
    (join(&header, &key), "")
}

/// 1-based line and column (in characters) of byte offset `at`.
fn line_col(text: &str, at: usize) -> (usize, usize) {
    let at = at.min(text.len());
    let before = &text[..text.floor_char_boundary(at)];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// Maps key paths to places in the file and back, from toml's spanned document tree.
pub struct Locator<'a> {
    path: &'a Path,
    text: &'a str,
    doc: Option<toml::Spanned<DeTable<'a>>>,
}

impl<'a> Locator<'a> {
    pub fn new(path: &'a Path, text: &'a str) -> Self {
        Self {
            path,
            text,
            doc: DeTable::parse(text).ok(),
        }
    }

    fn error(&self, offset: Option<usize>, key: String, message: String) -> ScenarioError {
        let (line, column) = offset.map_or((0, 0), |o| line_col(self.text, o));
        ScenarioError {
            file: self.path.to_owned(),
            line,
            column,
            key: one_line(&key),
            message: one_line(&message),
        }
    }

    /// A serde/TOML error: its own span, the key found at that span.
    pub fn toml_error(&self, e: &toml::de::Error) -> ScenarioError {
        let span = e.span();
        let offset = span.as_ref().map(|s| s.start).unwrap_or(0);
        let message = e.message().trim().replace('\n', " ");
        if self.doc.is_none() {
            // Not TOML: there is no tree to look the key up in, so read it off the text.
            let (key, line) = key_near(self.text, offset);
            return self.error(Some(offset), key, syntax_message(&message, line));
        }
        if let Some(field) = message
            .strip_prefix("missing field `")
            .and_then(|m| m.strip_suffix('`'))
        {
            // The span is the table that lacks the field, or the empty span of the document.
            return match span.and_then(|s| self.table_with_span(s)) {
                Some(table) => {
                    let place = if table.ends_with(']') {
                        table.clone()
                    } else {
                        format!("[{table}]")
                    };
                    self.error(
                        Some(offset),
                        format!("{table}.{field}"),
                        format!("missing key `{field}`, required in {place}"),
                    )
                }
                None if TOP_LEVEL_SECTIONS.contains(&field) => self.error(
                    Some(0),
                    field.to_owned(),
                    format!("missing section: the scenario needs a [{field}] table"),
                ),
                None => self.error(
                    Some(0),
                    field.to_owned(),
                    format!("missing key `{field}`, required at the top of the file"),
                ),
            };
        }
        let key = self.key_at(offset).unwrap_or_default();
        let mut message = plain_words(&message);
        // Quote the offending text when the message does not (`1e400`, `[0.001]`).
        if let Some(found) = span.and_then(|s| self.text.get(s)).map(str::trim)
            && !found.is_empty()
            && found.len() <= 60
            && !found.contains('\n')
            && !message.contains(found.trim_matches(['"', '\'']))
        {
            message = format!("{message}: `{found}`");
        }
        self.error(Some(offset), key, message)
    }

    /// The dotted path of the table (or array item that is a table) whose span is `span`.
    fn table_with_span(&self, span: std::ops::Range<usize>) -> Option<String> {
        fn walk(t: &DeTable, span: &std::ops::Range<usize>, prefix: &str) -> Option<String> {
            for (k, v) in t.iter() {
                let path = if prefix.is_empty() {
                    k.get_ref().to_string()
                } else {
                    format!("{prefix}.{}", k.get_ref())
                };
                match v.get_ref() {
                    DeValue::Table(inner) => {
                        if v.span() == *span {
                            return Some(path);
                        }
                        if let Some(p) = walk(inner, span, &path) {
                            return Some(p);
                        }
                    }
                    DeValue::Array(a) => {
                        for (i, item) in a.iter().enumerate() {
                            if let DeValue::Table(inner) = item.get_ref() {
                                let ip = format!("{path}[{i}]");
                                if item.span() == *span {
                                    return Some(ip);
                                }
                                if let Some(p) = walk(inner, span, &ip) {
                                    return Some(p);
                                }
                            }
                        }
                    }
                    _ => {}
                }
            }
            None
        }
        walk(self.doc.as_ref()?.get_ref(), &span, "")
    }

    /// A validation error at a dotted key path (`a.b[2].c`): the value's place, or the
    /// deepest existing parent's.
    pub fn at_key(&self, key: &str, message: String) -> ScenarioError {
        let offset = self.doc.as_ref().map(|d| {
            let mut span = 0;
            let mut table: Option<&DeTable> = Some(d.get_ref());
            for part in key.split('.').filter(|p| !p.is_empty()) {
                let (name, idx) = match part.split_once('[') {
                    Some((n, rest)) => (n, rest.trim_end_matches(']').parse::<usize>().ok()),
                    None => (part, None),
                };
                let Some(t) = table else { break };
                let Some(v) = t.get(name) else { break };
                span = v.span().start;
                table = None;
                let mut cur = v;
                if let (Some(i), DeValue::Array(a)) = (idx, v.get_ref())
                    && let Some(item) = a.get(i)
                {
                    span = item.span().start;
                    cur = item;
                }
                if let DeValue::Table(t) = cur.get_ref() {
                    table = Some(t);
                }
            }
            span
        });
        self.error(offset, key.to_owned(), message)
    }

    /// The deepest key whose key or value span contains `offset`.
    fn key_at(&self, offset: usize) -> Option<String> {
        fn walk(t: &DeTable, offset: usize, prefix: &str, best: &mut Option<String>) {
            for (k, v) in t.iter() {
                let path = if prefix.is_empty() {
                    k.get_ref().to_string()
                } else {
                    format!("{prefix}.{}", k.get_ref())
                };
                let ks = k.span();
                let vs = v.span();
                let inside = (ks.start <= offset && offset < ks.end.max(ks.start + 1))
                    || (vs.start <= offset && offset < vs.end);
                if inside {
                    *best = Some(path.clone());
                }
                match v.get_ref() {
                    DeValue::Table(t) => walk(t, offset, &path, best),
                    DeValue::Array(a) => {
                        for (i, item) in a.iter().enumerate() {
                            let ip = format!("{path}[{i}]");
                            let s = item.span();
                            if s.start <= offset && offset < s.end {
                                *best = Some(ip.clone());
                            }
                            if let DeValue::Table(t) = item.get_ref() {
                                walk(t, offset, &ip, best);
                            }
                        }
                    }
                    _ => {}
                }
            }
        }
        let doc = self.doc.as_ref()?;
        let mut best = None;
        walk(doc.get_ref(), offset, "", &mut best);
        best
    }
}

/// A file that is not UTF-8: the place of the first invalid byte, and the key there.
pub fn not_utf8(path: &Path, e: &std::string::FromUtf8Error) -> ScenarioError {
    let at = e.utf8_error().valid_up_to();
    // The bytes before the first invalid one are valid UTF-8.
    let before = std::str::from_utf8(&e.as_bytes()[..at]).unwrap_or_default();
    let (line, column) = line_col(before, at);
    ScenarioError {
        file: path.to_owned(),
        line,
        column,
        key: one_line(&key_near(before, at).0),
        message: format!(
            "the file is not UTF-8 text (invalid byte 0x{:02x}): save it as UTF-8",
            e.as_bytes()[at]
        ),
    }
}
