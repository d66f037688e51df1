//! One error type for the whole program. Input errors name the file, line, column and the
//! field path; solver errors name the time and the states that misbehaved.

use std::fmt;
use std::path::PathBuf;

/// Where in the user's input a problem sits.
#[derive(Clone, Debug, Default)]
pub struct Location {
    pub file: PathBuf,
    pub line: Option<usize>,
    pub column: Option<usize>,
    /// Field path such as `components.tank_a.volume`.
    pub field: String,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some(l) = self.line {
            write!(f, ":{l}")?;
            if let Some(c) = self.column {
                write!(f, ":{c}")?;
            }
        }
        if !self.field.is_empty() {
            write!(f, ": field `{}`", self.field)?;
        }
        Ok(())
    }
}

#[derive(thiserror::Error, Debug)]
pub enum Error {
    /// Bad user input: YAML syntax, unknown kinds, missing or mistyped parameters, units, ports.
    #[error("{loc}: {msg}")]
    Input { loc: Location, msg: String },
    /// The integrator could not continue.
    #[error("solver failed at t = {t:.6} s: {msg}")]
    Solver { t: f64, msg: String },
    /// Reading or writing files.
    #[error("{path}: {msg}")]
    Io { path: PathBuf, msg: String },
    /// A scenario or command asked for something the model does not have.
    #[error("{0}")]
    Usage(String),
}

pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    pub fn io(path: impl Into<PathBuf>, e: impl fmt::Display) -> Error {
        Error::Io { path: path.into(), msg: e.to_string() }
    }
}
