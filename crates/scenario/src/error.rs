//! The error type of this crate.

use std::fmt;
use std::path::PathBuf;

use thiserror::Error;

/// One problem found by [`ScenarioConfig::validate`](crate::ScenarioConfig::validate).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldError {
    /// Dotted path of the field in the config document, e.g. `ris.bits`.
    pub path: String,
    /// The rejected value, as text.
    pub value: String,
    /// What the field must satisfy, e.g. `an integer in 1..=8`.
    pub expected: String,
}

impl FieldError {
    pub(crate) fn new(
        path: impl Into<String>,
        value: impl fmt::Display,
        expected: impl Into<String>,
    ) -> Self {
        FieldError {
            path: path.into(),
            value: value.to_string(),
            expected: expected.into(),
        }
    }
}

impl fmt::Display for FieldError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "`{}` = {}: expected {}",
            self.path, self.value, self.expected
        )
    }
}

/// Every problem of a config, found at once.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldErrors(pub Vec<FieldError>);

impl fmt::Display for FieldErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, e) in self.0.iter().enumerate() {
            if i > 0 {
                f.write_str("; ")?;
            }
            write!(f, "{e}")?;
        }
        Ok(())
    }
}

/// Everything that can go wrong while reading, validating or generating a scenario.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// A file could not be read.
    #[error("cannot read `{path}`: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// A document is not valid TOML or JSON, or does not match the schema
    /// (unknown field, wrong type, missing field). `line` and `column` are 1-based.
    #[error("{format} parse error at line {line}, column {column}: {message}")]
    Parse {
        /// `TOML`, `JSON` or `CSV`.
        format: &'static str,
        /// 1-based line of the problem.
        line: usize,
        /// 1-based column of the problem.
        column: usize,
        /// The parser's message (it names unknown fields).
        message: String,
    },
    /// A file extension this crate cannot read.
    #[error("`{path}`: unknown file type (expected .toml, .json or .csv)")]
    UnknownFormat {
        /// The file.
        path: PathBuf,
    },
    /// The config parsed but some fields are out of range.
    #[error("invalid scenario config: {0}")]
    Invalid(FieldErrors),
    /// No preset of that name.
    #[error("unknown preset `{name}` (available: {available})")]
    UnknownPreset {
        /// The name asked for.
        name: String,
        /// The names that exist, comma-separated.
        available: String,
    },
    /// An explicit device layout does not fit its config.
    #[error("device layout: {0}")]
    Layout(FieldErrors),
}

impl ScenarioError {
    /// The field problems of an [`Invalid`](Self::Invalid) or
    /// [`Layout`](Self::Layout) error; empty for other errors.
    pub fn field_errors(&self) -> &[FieldError] {
        match self {
            ScenarioError::Invalid(e) | ScenarioError::Layout(e) => &e.0,
            _ => &[],
        }
    }
}
