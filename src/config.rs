//! Loading TOML data files (aircraft, platforms, scenarios, cueing parameters) with errors that
//! name the file, the line and the field.
//!
//! Parsing is serde + `toml` with `deny_unknown_fields` on every file struct; the parser's own
//! span gives the line for syntax, type, missing-field and unknown-field errors. Values that
//! parse but are not acceptable (non-finite, out of range) are checked afterwards by
//! [`Checker`], which finds the line of the offending key in the source text.

use crate::error::{InputError, Num};
use serde::de::DeserializeOwned;

/// Where a TOML document came from: a file path or a built-in name, and its text.
#[derive(Debug, Clone)]
pub struct Source<'a> {
    /// File path or built-in name, used in messages.
    pub name: String,
    /// The TOML text.
    pub text: &'a str,
}

impl<'a> Source<'a> {
    /// A document named `name` with text `text`.
    pub fn new(name: impl Into<String>, text: &'a str) -> Self {
        Self {
            name: name.into(),
            text,
        }
    }

    /// Parse the whole document into `T`, mapping parser errors to an [`InputError`] that
    /// names the line and the dotted key (`trim.airspeed_mps`) where the parser stopped.
    pub fn parse<T: DeserializeOwned>(&self) -> Result<T, InputError> {
        toml::from_str::<T>(self.text).map_err(|e| self.parse_error(&e))
    }

    /// The [`InputError`] for a `toml` error: line from its span, field from the key path
    /// the deserializer was in (plus the field a "missing/unknown field" message names), or
    /// for a syntax error the key written on that line under its table header. A value or
    /// a token quoted in the message is never taken for the field.
    pub fn parse_error(&self, e: &toml::de::Error) -> InputError {
        let offset = e.span().map(|span| span.start);
        let line = offset.map(|o| line_of_offset(self.text, o));
        let message = e.message().trim().to_string();
        let mut path = error_keys(e);
        if let Some(named) = field_named_by(&message) {
            path.push(named);
        }
        if path.is_empty()
            && let Some(o) = offset
        {
            path = key_path_at(self.text, o);
        }
        // A missing field has no span of its own: point at its table's header, or line 1
        // for the top level (the whole document).
        let line = line.or_else(|| {
            let table = &path[..path.len().saturating_sub(1)];
            (!table.is_empty())
                .then(|| find_key_line(self.text, &table.join(".")))
                .flatten()
                .or(Some(1))
        });
        // Inside the k-th `[[name]]` table the field is `name[k-1].key`, as the checker
        // names it (the parser's path has no index). Only where the parser gave a place: a
        // missing field's line below is its table's first header, not its element's.
        if path.len() >= 2
            && offset.is_some()
            && let Some(l) = line
            && let Some(index) = array_table_index(self.text, &path[0], l)
        {
            path[0] = format!("{}[{index}]", path[0]);
        } else if let Some(o) = offset {
            // An inline array (`event = [{…}, {…}]`): the element whose span holds the place.
            path = indexed_by_span(self.text, &path, o);
        }
        let mut err = InputError::new(&self.name, message).at_line(line);
        if !path.is_empty() {
            err = err.field(path.join("."));
        }
        err
    }

    /// A checker for values of this document.
    pub fn checker(&self) -> Checker<'_> {
        Checker { source: self }
    }
}

/// Largest data file (TOML: aircraft, platform, scenario, cueing, controls, rig profile) read,
/// in bytes: the shipped ones are a few kB, and without a bound a path such as `/dev/zero`
/// was read until memory ran out.
pub const MAX_DATA_FILE_BYTES: u64 = 16 << 20;

/// The UTF-8 text of the file at `path`, at most `limit` bytes: a longer one (or an endless
/// device) is an error of kind `InvalidData` saying so, without reading past the limit.
pub fn read_text_at_most(path: impl AsRef<std::path::Path>, limit: u64) -> std::io::Result<String> {
    use std::io::Read as _;
    let mut bytes = Vec::new();
    std::fs::File::open(path)?
        .take(limit + 1)
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("larger than {} MiB", limit >> 20),
        ));
    }
    String::from_utf8(bytes)
        .map_err(|_| std::io::Error::new(std::io::ErrorKind::InvalidData, "not UTF-8 text"))
}

/// The text of a built-in data file by name, or of a file by path. `kind` names what it is
/// ("aircraft", "platform", "scenario") for the messages. Returns (source name, text).
pub fn read_named(
    built_in: &[(&str, &str)],
    name_or_path: &str,
    kind: &str,
) -> Result<(String, String), InputError> {
    if let Some((name, text)) = built_in.iter().find(|(n, _)| *n == name_or_path) {
        return Ok((format!("built-in {kind} {name}"), text.to_string()));
    }
    let text = read_text_at_most(name_or_path, MAX_DATA_FILE_BYTES).map_err(|e| {
        let names: Vec<&str> = built_in.iter().map(|b| b.0).collect();
        InputError::new(
            name_or_path,
            format!(
                "cannot read {kind} file ({e}); built-in: {}",
                names.join(", ")
            ),
        )
    })?;
    Ok((name_or_path.to_string(), text))
}

/// Index of the top-level `[[name]]` table that the 1-based `line` is in: how many such
/// headers come at or before it, less one; `None` where none does, or where another table
/// header comes between the last of them and the line.
fn array_table_index(text: &str, name: &str, line: usize) -> Option<usize> {
    let mut count = 0usize;
    let mut inside = false;
    // Inside a multi-line string (`"""` or `'''`), nothing is a header.
    let mut in_string: Option<&str> = None;
    for l in text.lines().take(line) {
        for quote in ["\"\"\"", "'''"] {
            if in_string.is_none_or(|q| q == quote) && l.matches(quote).count() % 2 == 1 {
                in_string = if in_string.is_some() {
                    None
                } else {
                    Some(quote)
                };
            }
        }
        if in_string.is_some() {
            continue;
        }
        // Header lines only ([`header_of`]: not the rows of a multi-line array).
        let Some((keys, array)) = header_of(l) else {
            continue;
        };
        if array && keys.len() == 1 {
            inside = keys[0] == name;
            count += usize::from(inside);
        } else {
            // `[name.sub]` is a table of the current element.
            inside = inside && keys.len() > 1 && keys[0] == name;
        }
    }
    (inside && count > 0).then(|| count - 1)
}

/// `path` with `[k]` added to each key whose value is an array, k the element whose span
/// (in the parsed `text`) holds the byte `offset`; `path` unchanged where the text does not
/// parse or a key is not found.
fn indexed_by_span(text: &str, path: &[String], offset: usize) -> Vec<String> {
    use toml::de::{DeTable, DeValue};
    let Ok(document) = DeTable::parse(text) else {
        return path.to_vec();
    };
    let mut table = Some(document.get_ref());
    let mut indexed = Vec::with_capacity(path.len());
    for key in path {
        let value = table.and_then(|t| {
            t.iter()
                .find(|(k, _)| k.get_ref().as_ref() == key.as_str())
                .map(|(_, v)| v)
        });
        table = None;
        let Some(value) = value else {
            indexed.push(key.clone());
            continue;
        };
        // Down through nested arrays to the innermost element holding the place. An element
        // spanning just what its array spans (the first table of `[[key]]`, whose span is
        // the header's) does not tell which element is meant.
        let mut name = key.clone();
        let mut current = value;
        while let DeValue::Array(elements) = current.get_ref() {
            let found = elements
                .iter()
                .enumerate()
                .find(|(_, e)| e.span().contains(&offset) && e.span() != current.span());
            let Some((k, element)) = found else {
                break;
            };
            name = format!("{name}[{k}]");
            current = element;
        }
        if let DeValue::Table(t) = current.get_ref() {
            table = Some(t);
        }
        indexed.push(name);
    }
    indexed
}

/// 1-based line of a byte offset.
pub fn line_of_offset(text: &str, offset: usize) -> usize {
    let end = offset.min(text.len());
    text.as_bytes()[..end]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// The key path `toml` records for a deserialization error (`["trim", "airspeed_mps"]`).
/// `toml` keeps it private but prints it as ``in `a.b` `` when the error has no input
/// attached, so a copy without the input gives it.
fn error_keys(e: &toml::de::Error) -> Vec<String> {
    let mut bare = e.clone();
    bare.set_input(None);
    let text = bare.to_string();
    let Some(last) = text.lines().rev().find(|l| !l.trim().is_empty()) else {
        return Vec::new();
    };
    match last
        .trim()
        .strip_prefix("in `")
        .and_then(|r| r.strip_suffix('`'))
    {
        Some(path) if !path.is_empty() => path.split('.').map(str::to_string).collect(),
        _ => Vec::new(),
    }
}

/// The field serde names in "missing field `x`", "unknown field `x`", "duplicate field `x`"
/// (and `toml`'s "duplicate key `x`"); no other back-quoted text is a field name.
fn field_named_by(message: &str) -> Option<String> {
    for prefix in [
        "missing field `",
        "unknown field `",
        "duplicate field `",
        "duplicate key `",
    ] {
        if let Some(start) = message.find(prefix) {
            let rest = &message[start + prefix.len()..];
            let len = rest.find('`')?;
            return Some(rest[..len].to_string());
        }
    }
    None
}

/// For a syntax error at byte `offset`: the table header in force there and the key written
/// on that line (`["trim", "airspeed_mps"]`), or the header itself when the line is one.
pub fn key_path_at(text: &str, offset: usize) -> Vec<String> {
    let target = line_of_offset(text, offset);
    let mut table: Vec<String> = Vec::new();
    // The key of a multi-line array still open (`lift_alpha_table = [` … `]`).
    let mut open: Option<(Vec<String>, i32)> = None;
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        let header = if open.is_none() {
            header_of(line)
        } else {
            None
        };
        let is_header = header.is_some();
        if let Some((name, _)) = header {
            table = name;
        }
        let key = if is_header || open.is_some() {
            None
        } else {
            line.find('=').map(|eq| split_key(&line[..eq]))
        };
        if i + 1 == target {
            if is_header {
                return table;
            }
            let mut path = table;
            match (key, open) {
                (Some(k), _) => path.extend(k),
                (None, Some((k, _))) => path.extend(k),
                (None, None) => {}
            }
            return path;
        }
        // Track brackets (outside strings and comments) to know when an array stays open.
        let value = match (&key, line.find('=')) {
            (Some(_), Some(eq)) => &line[eq + 1..],
            _ => line,
        };
        let depth = bracket_depth(value);
        open = match (open, key) {
            (Some((k, d)), _) if d + depth > 0 => Some((k, d + depth)),
            (Some(_), _) => None,
            (None, Some(k)) if depth > 0 => Some((k, depth)),
            _ => None,
        };
    }
    table
}

/// Net `[` minus `]` of a line, outside strings and after no `#`.
fn bracket_depth(line: &str) -> i32 {
    let (mut depth, mut quote) = (0, None);
    for c in line.chars() {
        match (quote, c) {
            (None, '"' | '\'') => quote = Some(c),
            (Some(q), c) if c == q => quote = None,
            (None, '#') => break,
            (None, '[') => depth += 1,
            (None, ']') => depth -= 1,
            _ => {}
        }
    }
    depth
}

/// The table a header line opens (`[a.b]` → `(["a", "b"], false)`, `[[event]]` → array),
/// or `None` for any other line, including rows of a multi-line array (`[0.1, 0.2],`).
pub fn header_of(line: &str) -> Option<(Vec<String>, bool)> {
    let line = line.trim();
    let array = line.starts_with("[[");
    let inner = line.strip_prefix('[')?.trim_start_matches('[');
    let end = inner.find(']')?;
    let name = inner[..end].trim();
    let first = name.chars().next()?;
    let keyish = |c: char| c.is_ascii_alphanumeric() || "_-.\"' ".contains(c);
    if !(first.is_ascii_alphabetic() || first == '_' || first == '"' || first == '\'')
        || !name.chars().all(keyish)
    {
        return None;
    }
    let rest = inner[end..].trim_start_matches(']').trim();
    if !(rest.is_empty() || rest.starts_with('#')) {
        return None;
    }
    Some((split_key(name), array))
}

/// `a . "b c"` → `["a", "b c"]`; an empty or unreadable key gives no parts.
fn split_key(key: &str) -> Vec<String> {
    key.split('.')
        .map(|p| p.trim().trim_matches('"').trim_matches('\'').to_string())
        .filter(|p| !p.is_empty())
        .collect()
}

/// `[f64; N]` read from an array of exactly `N` numbers: too few *and* too many elements are
/// an error at the array's own line (serde's array impl silently drops extra elements).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exact<const N: usize>(pub [f64; N]);

impl<'de, const N: usize> serde::Deserialize<'de> for Exact<N> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<const N: usize>;
        impl<'de, const N: usize> serde::de::Visitor<'de> for V<N> {
            type Value = Exact<N>;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                write!(f, "an array of {N} numbers")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<Self::Value, A::Error> {
                let mut out = [0.0; N];
                let mut len = 0usize;
                while let Some(v) = seq.next_element::<f64>()? {
                    if len < N {
                        out[len] = v;
                    }
                    len += 1;
                }
                if len != N {
                    return Err(serde::de::Error::custom(format!(
                        "expected an array of exactly {N} numbers, found {len}"
                    )));
                }
                Ok(Exact(out))
            }
        }
        d.deserialize_seq(V::<N>)
    }
}

/// Deserialize `[f64; N]` from an array of exactly `N` numbers. Use as
/// `#[serde(deserialize_with = "crate::config::exact_array")]`.
pub fn exact_array<'de, D, const N: usize>(d: D) -> Result<[f64; N], D::Error>
where
    D: serde::Deserializer<'de>,
{
    <Exact<N> as serde::Deserialize>::deserialize(d).map(|e| e.0)
}

/// Deserialize `[[f64; M]; N]` (e.g. six `[x, y, z]` joints): exactly `N` rows of exactly `M`
/// numbers each.
pub fn exact_rows<'de, D, const N: usize, const M: usize>(d: D) -> Result<[[f64; M]; N], D::Error>
where
    D: serde::Deserializer<'de>,
{
    struct V<const N: usize, const M: usize>;
    impl<'de, const N: usize, const M: usize> serde::de::Visitor<'de> for V<N, M> {
        type Value = [[f64; M]; N];
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            write!(f, "an array of {N} arrays of {M} numbers")
        }
        fn visit_seq<A: serde::de::SeqAccess<'de>>(
            self,
            mut seq: A,
        ) -> Result<Self::Value, A::Error> {
            let mut out = [[0.0; M]; N];
            let mut len = 0usize;
            while let Some(row) = seq.next_element::<Exact<M>>()? {
                if len < N {
                    out[len] = row.0;
                }
                len += 1;
            }
            if len != N {
                return Err(serde::de::Error::custom(format!(
                    "expected exactly {N} rows of {M} numbers, found {len} rows"
                )));
            }
            Ok(out)
        }
    }
    d.deserialize_seq(V::<N, M>)
}

/// Line of `key = ...` in the TOML text; `path` is dotted (`trim.airspeed_mps`, with an
/// index for arrays of tables: `event[3].value`, `joystick.axis[1].expo`): the table part
/// picks the table (the n-th `[[…]]` for an index), dotted keys inside a table count too.
/// Where the key is not written, the line of the table's header (or of a header named
/// `path`), else the first line with that key anywhere.
pub fn find_key_line(text: &str, path: &str) -> Option<usize> {
    // Split `a.b[2].c` into plain parts and the index of the indexed table, if any.
    let mut parts: Vec<String> = Vec::new();
    let mut index: Option<(usize, usize)> = None; // (number of table parts, index)
    for seg in path.split('.') {
        match seg.split_once('[') {
            Some((name, rest)) => {
                parts.push(name.to_string());
                if let Ok(i) = rest.trim_end_matches(']').parse::<usize>() {
                    index = Some((parts.len(), i));
                }
            }
            None => parts.push(seg.to_string()),
        }
    }
    let key = parts.last().cloned().unwrap_or_default();
    let table_len = parts.len().saturating_sub(1);
    let mut header: Vec<String> = Vec::new();
    let mut counts: std::collections::HashMap<Vec<String>, usize> = Default::default();
    let mut header_index = 0usize;
    let (mut table_line, mut named_header_line, mut loose) = (None, None, None);
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if let Some((name, array)) = header_of(line) {
            header = name;
            if array {
                let n = counts.entry(header.clone()).or_insert(0);
                header_index = *n;
                *n += 1;
            } else {
                header_index = 0;
            }
            let index_ok = |len: usize| match index {
                Some((n, want)) if n == len => header_index == want,
                _ => true,
            };
            if header == parts && index_ok(parts.len()) {
                named_header_line.get_or_insert(i + 1);
            }
            if table_len > 0 && header == parts[..table_len] && index_ok(table_len) {
                table_line.get_or_insert(i + 1);
            }
            continue;
        }
        if line.starts_with('#') {
            continue;
        }
        let Some(eq) = line.find('=') else { continue };
        let written = split_key(&line[..eq]);
        if written.last() == Some(&key) {
            loose.get_or_insert(i + 1);
        }
        let mut full = header.clone();
        full.extend(written);
        let index_ok = match index {
            Some((n, want)) => header.len() >= n && header_index == want,
            None => true,
        };
        if full == parts && index_ok {
            return Some(i + 1);
        }
    }
    named_header_line.or(table_line).or(loose)
}

/// Checks values after parsing and reports the first bad one with its line.
pub struct Checker<'a> {
    source: &'a Source<'a>,
}

impl Checker<'_> {
    /// An error at the dotted field `path`, with the line of its key where found.
    pub fn error(&self, path: &str, message: impl Into<String>) -> InputError {
        InputError::new(&self.source.name, message)
            .at_line(find_key_line(self.source.text, path))
            .field(path)
    }

    /// The value must be finite.
    pub fn finite(&self, path: &str, value: f64) -> Result<f64, InputError> {
        if value.is_finite() {
            Ok(value)
        } else {
            Err(self.error(path, format!("value {} is not a finite number", Num(value))))
        }
    }

    /// The value must be finite and within `[min, max]`.
    pub fn range(&self, path: &str, value: f64, min: f64, max: f64) -> Result<f64, InputError> {
        self.finite(path, value)?;
        if value < min || value > max {
            return Err(self.error(
                path,
                format!(
                    "value {} is out of range (allowed {} to {})",
                    Num(value),
                    Num(min),
                    Num(max)
                ),
            ));
        }
        Ok(value)
    }

    /// The value must be finite and strictly positive.
    pub fn positive(&self, path: &str, value: f64) -> Result<f64, InputError> {
        self.finite(path, value)?;
        if value <= 0.0 {
            return Err(self.error(path, format!("value {} must be greater than 0", Num(value))));
        }
        Ok(value)
    }

    /// Every element must be finite.
    pub fn all_finite(&self, path: &str, values: &[f64]) -> Result<(), InputError> {
        for v in values {
            self.finite(path, *v)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    /// The error of parsing `text` as `T` (it must fail).
    fn parse_error<T: serde::de::DeserializeOwned + std::fmt::Debug>(
        text: &str,
    ) -> super::InputError {
        super::Source::new("s.toml", text).parse::<T>().unwrap_err()
    }

    #[test]
    fn parser_errors_in_an_array_of_tables_name_the_element() {
        #[derive(Debug, serde::Deserialize)]
        #[serde(deny_unknown_fields)]
        #[allow(dead_code)]
        struct Doc {
            name: String,
            event: Vec<Event>,
        }
        #[derive(Debug, serde::Deserialize)]
        #[serde(deny_unknown_fields)]
        #[allow(dead_code)]
        struct Event {
            t_s: f64,
        }
        let text =
            "name = \"s\"\n[[event]]\nt_s = 1.0\n[[event]]\nt_s = 2.0\n\n[[event]]\nt_s = \"x\"\n";
        let e = parse_error::<Doc>(text);
        assert_eq!(e.line, Some(8));
        assert_eq!(e.field.as_deref(), Some("event[2].t_s"), "{e}");
        let text = "name = \"s\"\n[[event]]\nbogus = 1\n";
        let e = parse_error::<Doc>(text);
        assert_eq!(e.field.as_deref(), Some("event[0].bogus"), "{e}");
        assert_eq!(
            super::array_table_index("[[a]]\nx=1\n[b]\ny=2\n", "a", 4),
            None
        );
        assert_eq!(
            super::array_table_index("[[a]]\n[a.c]\ny=2\n", "a", 3),
            Some(0)
        );
        // Nor a header in a multi-line string.
        let quoted = "d = \"\"\"\n[[a]]\n\"\"\"\n[[a]]\nx=1\n[[a]]\ny=2\n";
        assert_eq!(super::array_table_index(quoted, "a", 7), Some(1));
        // Rows of a multi-line array are not headers.
        let rows = "[[a]]\nx=1\n[[a]]\nm = [\n[1, 2],\n]\ny=2\n";
        assert_eq!(super::array_table_index(rows, "a", 7), Some(1));
        // A missing field: the parser points at its element's header.
        let text = "name = \"s\"\n[[event]]\nt_s = 1.0\n[[event]]\n";
        let e = parse_error::<Doc>(text);
        assert_eq!(
            (e.line, e.field.as_deref()),
            (Some(4), Some("event[1].t_s"))
        );
        // An inline array of tables names its element by the value's place.
        let text = "name = \"s\"\nevent = [{ t_s = 1.0 },\n  { t_s = 2.0 }, { t_s = \"x\" }]\n";
        let e = parse_error::<Doc>(text);
        assert_eq!(
            (e.line, e.field.as_deref()),
            (Some(3), Some("event[2].t_s")),
            "{e}"
        );
        // Nested inline arrays name each level.
        #[derive(Debug, serde::Deserialize)]
        #[allow(dead_code)]
        struct Nested {
            m: Vec<Vec<Event>>,
        }
        let text = "m = [[{ t_s = 1.0 }], [{ t_s = 2.0 }, { t_s = \"x\" }]]\n";
        let e = parse_error::<Nested>(text);
        assert_eq!(e.field.as_deref(), Some("m[1][1].t_s"), "{e}");
        // An error about a whole `[[name]]` array names no element of it.
        #[derive(Debug, serde::Deserialize)]
        #[allow(dead_code)]
        struct Named {
            event: String,
        }
        let text = "[[event]]\nt_s = 1.0\n[[event]]\nt_s = 2.0\n";
        let e = parse_error::<Named>(text);
        assert_eq!(e.field.as_deref(), Some("event"), "{e}");
    }

    use super::*;

    /// A file beyond the limit, or an endless device, is an error after reading the limit
    /// and no more; one at the limit is read.
    #[test]
    fn data_files_are_read_up_to_a_limit() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.toml");
        std::fs::write(&path, "x".repeat(100)).unwrap();
        assert_eq!(read_text_at_most(&path, 100).unwrap().len(), 100);
        let e = read_text_at_most(&path, 99).unwrap_err();
        assert_eq!(e.kind(), std::io::ErrorKind::InvalidData);
        #[cfg(unix)]
        assert!(read_text_at_most("/dev/zero", 1 << 20).is_err());
    }

    #[test]
    fn key_line_respects_tables() {
        let text = "a = 1\n[trim]\nairspeed_mps = 5\n[other]\nairspeed_mps = 6\n";
        assert_eq!(find_key_line(text, "trim.airspeed_mps"), Some(3));
        assert_eq!(find_key_line(text, "other.airspeed_mps"), Some(5));
        assert_eq!(find_key_line(text, "a"), Some(1));
        assert_eq!(find_key_line(text, "missing"), None);
    }

    #[test]
    fn syntax_errors_name_the_key_of_their_line_or_open_array() {
        let text =
            "a = 1\n[aero]\ntable = [\n  [0.1, 0.2],\n  [0.3 0.4],\n]\nb = 2\n[x.y]\nc = = 3\n";
        let offset = text.find("0.3 0.4").unwrap();
        assert_eq!(key_path_at(text, offset), ["aero", "table"]);
        assert_eq!(
            key_path_at(text, text.find("b = 2").unwrap()),
            ["aero", "b"]
        );
        assert_eq!(
            key_path_at(text, text.find("c = =").unwrap()),
            ["x", "y", "c"]
        );
        assert_eq!(key_path_at(text, text.find("[x.y]").unwrap()), ["x", "y"]);
        assert_eq!(find_key_line(text, "aero.b"), Some(7));
        assert_eq!(find_key_line(text, "x.y.c"), Some(9));
        assert_eq!(header_of("[0.1, 0.2],"), None);
        assert_eq!(
            header_of("[[event]] # x"),
            Some((vec!["event".to_string()], true))
        );
    }

    #[test]
    fn parse_error_names_line_and_field() {
        #[derive(serde::Deserialize, Debug)]
        #[serde(deny_unknown_fields)]
        #[allow(dead_code)]
        struct T {
            mass_kg: f64,
        }
        let src = Source::new("x.toml", "\n\nmass_kgg = 3.0\n");
        let err = src.parse::<T>().unwrap_err();
        assert_eq!(err.line, Some(3));
        assert_eq!(err.field.as_deref(), Some("mass_kgg"));
        let err = Source::new("x.toml", "mass_kg = \"heavy\"\n")
            .parse::<T>()
            .unwrap_err();
        assert_eq!(err.line, Some(1));
    }
}
