//! Loading TOML data files (aircraft, platforms, scenarios, cueing parameters) with errors that
//! name the file, the line and the field.
//!
//! Parsing is serde + `toml` with `deny_unknown_fields` on every file struct; the parser's own
//! span gives the line for syntax, type, missing-field and unknown-field errors. Values that
//! parse but are not acceptable (non-finite, out of range) are checked afterwards by
//! [`Checker`], which finds the line of the offending key in the source text.

use crate::error::InputError;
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

    /// Parse the whole document into `T`, mapping parser errors to an [`InputError`].
    pub fn parse<T: DeserializeOwned>(&self) -> Result<T, InputError> {
        toml::from_str::<T>(self.text).map_err(|e| {
            let line = e.span().map(|span| line_of_offset(self.text, span.start));
            let message = e.message().trim().to_string();
            let mut err = InputError::new(&self.name, message.clone()).at_line(line);
            if let Some(field) = field_in_message(&message) {
                err = err.field(field);
            }
            err
        })
    }

    /// A checker for values of this document.
    pub fn checker(&self) -> Checker<'_> {
        Checker { source: self }
    }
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
    let text = std::fs::read_to_string(name_or_path).map_err(|e| {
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

/// 1-based line of a byte offset.
pub fn line_of_offset(text: &str, offset: usize) -> usize {
    let end = offset.min(text.len());
    text.as_bytes()[..end]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// serde names the field in back-quotes: "missing field `mass_kg`".
fn field_in_message(message: &str) -> Option<String> {
    let start = message.find('`')? + 1;
    let len = message[start..].find('`')?;
    Some(message[start..start + len].to_string())
}

/// Line of `key = ...` in the TOML text; `path` is dotted (`trim.airspeed_mps`): the table part
/// narrows the search to lines after that table's header.
pub fn find_key_line(text: &str, path: &str) -> Option<usize> {
    let (table, key) = match path.rfind('.') {
        Some(i) => (&path[..i], &path[i + 1..]),
        None => ("", path),
    };
    // Strip array indices such as `event[3]` from the table part for header matching.
    let table_plain: String = table.split('[').next().unwrap_or("").to_string();
    let mut in_table = table.is_empty();
    let mut first_match = None;
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.starts_with('[') {
            let name = line.trim_matches(|c| c == '[' || c == ']').trim();
            in_table = table.is_empty() || name == table_plain || name.starts_with(&table_plain);
            continue;
        }
        let Some(eq) = line.find('=') else { continue };
        if line[..eq].trim().trim_matches('"') == key {
            if in_table {
                return Some(i + 1);
            }
            first_match.get_or_insert(i + 1);
        }
    }
    first_match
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
            Err(self.error(path, format!("value {value} is not a finite number")))
        }
    }

    /// The value must be finite and within `[min, max]`.
    pub fn range(&self, path: &str, value: f64, min: f64, max: f64) -> Result<f64, InputError> {
        self.finite(path, value)?;
        if value < min || value > max {
            return Err(self.error(
                path,
                format!("value {value} is out of range (allowed {min} to {max})"),
            ));
        }
        Ok(value)
    }

    /// The value must be finite and strictly positive.
    pub fn positive(&self, path: &str, value: f64) -> Result<f64, InputError> {
        self.finite(path, value)?;
        if value <= 0.0 {
            return Err(self.error(path, format!("value {value} must be greater than 0")));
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
    use super::*;

    #[test]
    fn key_line_respects_tables() {
        let text = "a = 1\n[trim]\nairspeed_mps = 5\n[other]\nairspeed_mps = 6\n";
        assert_eq!(find_key_line(text, "trim.airspeed_mps"), Some(3));
        assert_eq!(find_key_line(text, "other.airspeed_mps"), Some(5));
        assert_eq!(find_key_line(text, "a"), Some(1));
        assert_eq!(find_key_line(text, "missing"), None);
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
