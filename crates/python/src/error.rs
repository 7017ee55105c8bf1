//! Rust errors and panics as Python exceptions.
//!
//! Every error of the ris-uav crates becomes a `ValueError` with the Rust
//! error's message (which names the field and the bad value). A panic never
//! crosses into Python: [`guard`] catches it and raises `RuntimeError`.

use std::fmt::Display;
use std::panic::{AssertUnwindSafe, catch_unwind};

use pyo3::PyErr;
use pyo3::exceptions::{PyRuntimeError, PyValueError};

/// A failure inside the bindings: a Rust error's message, or a panic's.
#[derive(Debug)]
pub(crate) enum Failure {
    /// An error of a ris-uav crate or of an argument (a `ValueError`).
    Invalid(String),
    /// A panic (a bug), caught (a `RuntimeError`).
    Panic(String),
}

impl From<Failure> for PyErr {
    fn from(f: Failure) -> PyErr {
        match f {
            Failure::Invalid(m) => PyValueError::new_err(m),
            Failure::Panic(m) => PyRuntimeError::new_err(format!(
                "internal error in ris-uav (please report it): {m}"
            )),
        }
    }
}

/// Any displayable error as [`Failure::Invalid`].
pub(crate) fn invalid(e: impl Display) -> Failure {
    Failure::Invalid(e.to_string())
}

/// Runs `f`, turning a panic into [`Failure::Panic`]. Safe to call with the
/// interpreter detached (it creates no Python object).
pub(crate) fn guard<T>(f: impl FnOnce() -> Result<T, Failure>) -> Result<T, Failure> {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|payload| {
        let message = payload
            .downcast_ref::<&str>()
            .map(|s| (*s).to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "a panic without a message".to_string());
        Err(Failure::Panic(message))
    })
}
