//! Error types of the library.
//!
//! `InputError` is everything a user can fix: a bad argument, a bad file, a malformed CSV row.
//! It always names the place (file, line where known, field). The binary maps it to exit
//! code 2. `Error::Internal` is a failure of the program itself (exit code 1).

use std::fmt;

/// A problem with user-supplied input, naming where it is.
#[derive(Debug, Clone, PartialEq)]
pub struct InputError {
    /// File name, or a description such as `--rate` for a command-line argument.
    pub source_name: String,
    /// 1-based line number in the file, where known.
    pub line: Option<usize>,
    /// Field or column name, where known (`trim.airspeed_mps`, `f_x_mps2`).
    pub field: Option<String>,
    /// What is wrong.
    pub message: String,
}

impl InputError {
    /// An error in `source_name`, with no line or field yet.
    pub fn new(source_name: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            source_name: source_name.into(),
            line: None,
            field: None,
            message: message.into(),
        }
    }

    /// The same error at this 1-based line (or none).
    pub fn at_line(mut self, line: Option<usize>) -> Self {
        self.line = line;
        self
    }

    /// The same error naming this field or column.
    pub fn field(mut self, field: impl Into<String>) -> Self {
        self.field = Some(field.into());
        self
    }
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.source_name)?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        if let Some(field) = &self.field {
            write!(f, ": field `{field}`")?;
        }
        write!(f, ": {}", self.message)
    }
}

impl std::error::Error for InputError {}

#[cfg(test)]
mod tests {
    use super::Num;

    #[test]
    fn numbers_print_short() {
        assert_eq!(Num(1e300).to_string(), "1e300");
        assert_eq!(Num(-1.5e-9).to_string(), "-1.5e-9");
        assert_eq!(Num(0.019).to_string(), "0.019");
        assert_eq!(Num(50.0).to_string(), "50");
        assert_eq!(Num(0.1 + 0.2).to_string(), "0.3");
        assert_eq!(Num(31.310000000000002).to_string(), "31.31");
        assert_eq!(Num(f64::NAN).to_string(), "nan");
        assert_eq!(Num(f64::NEG_INFINITY).to_string(), "-inf");
        assert_eq!(Num(f64::MAX).to_string(), "1.79769313e308");
        assert_eq!(Num(123456789.0).to_string(), "1.23456789e8");
        assert_eq!(super::Approx(25.1632434).to_string(), "25.2");
        assert_eq!(super::Approx(0.00472012179).to_string(), "0.00472");
        assert_eq!(super::Approx(25386.0958).to_string(), "25400");
    }
}

/// A number as a message shows it: short and unambiguous. Finite values between 1e-5 and
/// 1e7 in magnitude print as Rust prints them (shortest round trip) when that is at most
/// 12 characters, else rounded to 9 significant digits; larger and smaller ones print in
/// exponent form (`1e300`, not 301 digits); non-finite ones as TOML spells them (`nan`,
/// `inf`, `-inf`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        if v.is_nan() {
            return f.write_str("nan");
        }
        if v.is_infinite() {
            return f.write_str(if v > 0.0 { "inf" } else { "-inf" });
        }
        if v == 0.0 {
            return f.write_str("0");
        }
        let a = v.abs();
        let plain = v.to_string();
        if (1e-5..1e7).contains(&a) && plain.len() <= 12 {
            return f.write_str(&plain);
        }
        // Round to 9 significant digits, then print that value's shortest form.
        let rounded: f64 = format!("{v:.8e}").parse().unwrap_or(v);
        if (1e-5..1e7).contains(&a) {
            write!(f, "{rounded}")
        } else {
            write!(f, "{rounded:e}")
        }
    }
}

/// A derived quantity as a message shows it: 3 significant digits (`25.2`, `0.00472`,
/// `1.62e4`), for values the program computed rather than the user wrote.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Approx(pub f64);

impl fmt::Display for Approx {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        if !v.is_finite() {
            return Num(v).fmt(f);
        }
        let rounded: f64 = format!("{v:.2e}").parse().unwrap_or(v);
        Num(rounded).fmt(f)
    }
}

/// Any error of the library.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Bad input from the user: exit code 2.
    #[error("{0}")]
    Input(#[from] InputError),
    /// A failure of the program or the machine (I/O, a numerical method that did not converge).
    #[error("{0}")]
    Internal(String),
}

impl Error {
    /// An [`Error::Internal`] with this message.
    pub fn internal(message: impl Into<String>) -> Self {
        Error::Internal(message.into())
    }
}

/// `Result` with the library's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
