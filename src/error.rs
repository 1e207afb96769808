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
