//! The error type of this crate.

use thiserror::Error;

/// Everything that can go wrong in `ris-uav-ppo`, each naming the bad field and value.
#[derive(Debug, Error, PartialEq)]
pub enum PpoError {
    /// A network dimension was zero or negative.
    #[error("network field `{field}` must be at least 1, got {value}")]
    BadDimension {
        /// The offending field.
        field: &'static str,
        /// Its value.
        value: i64,
    },
    /// A scalar parameter was outside its allowed range.
    #[error("`{field}` must lie in {range}, got {value}")]
    OutOfRange {
        /// The offending field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range, in words.
        range: &'static str,
    },
    /// Slices that must have matching lengths do not.
    #[error("`{field}` has length {got}, expected {expected}")]
    LengthMismatch {
        /// The offending slice.
        field: &'static str,
        /// Its length.
        got: usize,
        /// The length required.
        expected: usize,
    },
}
