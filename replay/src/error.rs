//! The crate's error type.

use std::path::PathBuf;

/// Everything that can go wrong in this crate. Nothing in the crate panics on bad input; every
/// fallible function returns one of these.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A parameter is out of its valid range (cutoff above Nyquist, even Savitzky–Golay window, ...).
    /// The message says what is wrong; no kind prefix is printed.
    #[error("{0}")]
    InvalidArgument(String),
    /// Two inputs that must have the same length do not.
    #[error("length mismatch in {what}: expected {expected}, found {found}")]
    LengthMismatch {
        /// Which inputs disagree.
        what: String,
        /// The length required.
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// Not enough (valid) samples for the operation.
    #[error("not enough data: {0}")]
    NotEnoughData(String),
    /// A file could not be opened or read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A CSV file has a bad header, row or value.
    #[error("{}: row {row}, column {column}: {message}", path.display())]
    Csv {
        /// The file.
        path: PathBuf,
        /// 1-based line number in the file (the header is row 1).
        row: usize,
        /// The column name (or `"-"` when the whole row is wrong).
        column: String,
        /// What is wrong.
        message: String,
    },
    /// A linear least-squares problem is rank deficient or otherwise unsolvable.
    #[error("least squares: {0}")]
    Singular(String),
    /// A [`crate::pipeline::PipelineConfig`] setting that cannot be used on this recording (a
    /// filter the sample rate cannot carry), named so that callers can point at where it was set.
    #[error("pipeline setting `{name}` {message}")]
    Setting {
        /// The setting, e.g. `phi_filter`.
        name: String,
        /// What is wrong with it.
        message: String,
    },
    /// Any of the above, in the named experiment (the pipeline's entry points add it once).
    #[error("{name}: {source}")]
    InExperiment {
        /// The experiment, e.g. `exp1-1`.
        name: String,
        /// What went wrong there.
        source: Box<Error>,
    },
}

impl Error {
    /// This error attributed to experiment `name` (unchanged if it already is).
    pub fn in_experiment(self, name: &str) -> Error {
        match self {
            Error::InExperiment { .. } => self,
            other => Error::InExperiment { name: name.to_string(), source: Box::new(other) },
        }
    }

    /// The error without its experiment, and the experiment if it has one.
    pub fn experiment(&self) -> (&Error, Option<&str>) {
        match self {
            Error::InExperiment { name, source } => (source, Some(name)),
            other => (other, None),
        }
    }
}

/// Shorthand for `std::result::Result<T, Error>`.
pub type Result<T> = std::result::Result<T, Error>;

pub(crate) fn invalid<T>(msg: impl Into<String>) -> Result<T> {
    Err(Error::InvalidArgument(msg.into()))
}

pub(crate) fn check_len(what: &str, expected: usize, found: usize) -> Result<()> {
    if expected == found { Ok(()) } else { Err(Error::LengthMismatch { what: what.to_string(), expected, found }) }
}
