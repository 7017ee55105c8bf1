//! The crate's one error type.

use num_complex::Complex64;
use thiserror::Error;

/// Everything that can go wrong when building a problem, a codebook or a
/// solver, or when solving. Each variant names the offending field and value.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum PhaseError {
    /// The codebook resolution `b` is outside `1..=8`.
    #[error("codebook bits must be in 1..=8, got bits = {bits}")]
    CodebookBits {
        /// The rejected number of bits.
        bits: u32,
    },
    /// The problem has no device (`direct` is empty).
    #[error("direct has length 0: a problem needs at least one device")]
    NoDevices,
    /// `cascaded` is not a `K x M` row-major matrix.
    #[error("cascaded has {len} coefficients, not a multiple of the device count K = {devices}")]
    CascadedLength {
        /// Length of the `cascaded` slice.
        len: usize,
        /// Number of devices `K` (length of `direct`).
        devices: usize,
    },
    /// `snr_scale` does not have one entry per device.
    #[error("snr_scale has length {got}, expected one per device ({expected})")]
    SnrScaleLength {
        /// Number of devices `K`.
        expected: usize,
        /// Length of the `snr_scale` slice.
        got: usize,
    },
    /// The rates buffer does not have one entry per device.
    #[error("rates has length {got}, expected one per device ({expected})")]
    RatesLength {
        /// Number of devices `K`.
        expected: usize,
        /// Length of the given buffer.
        got: usize,
    },
    /// A channel coefficient is NaN or infinite.
    #[error("{field}[{index}] = {value} is not finite")]
    NonFiniteCoefficient {
        /// `"direct"` or `"cascaded"`.
        field: &'static str,
        /// Flat index into that slice.
        index: usize,
        /// The rejected value.
        value: Complex64,
    },
    /// An SNR scale `P / sigma^2` is negative, NaN or infinite.
    #[error("snr_scale[{index}] = {value} must be finite and >= 0")]
    SnrScale {
        /// Device index.
        index: usize,
        /// The rejected value.
        value: f64,
    },
    /// The phase-index buffer does not have one entry per RIS element.
    #[error("indices has length {got}, expected one per RIS element ({expected})")]
    IndicesLength {
        /// Number of RIS elements `M`.
        expected: usize,
        /// Length of the given buffer.
        got: usize,
    },
    /// A phase index is not a codebook level.
    #[error("indices[{element}] = {index} is not a codebook level (Q = {levels})")]
    IndexOutOfRange {
        /// RIS element.
        element: usize,
        /// The rejected index.
        index: usize,
        /// Number of codebook levels `Q`.
        levels: usize,
    },
    /// A device chosen by the caller does not exist.
    #[error("device = {device} is out of range (K = {devices})")]
    DeviceOutOfRange {
        /// The rejected device index.
        device: usize,
        /// Number of devices `K`.
        devices: usize,
    },
    /// A single-user solver was given several devices.
    #[error("{solver} solves single-device problems only, got K = {devices}")]
    SingleUserOnly {
        /// The solver's name.
        solver: &'static str,
        /// Number of devices in the problem.
        devices: usize,
    },
    /// Exhaustive search would visit more configurations than allowed.
    #[error(
        "exhaustive search over Q^M = {levels}^{elements} configurations exceeds max_configurations = {limit}"
    )]
    TooManyConfigurations {
        /// Codebook levels `Q`.
        levels: usize,
        /// RIS elements `M`.
        elements: usize,
        /// The configured limit.
        limit: u64,
    },
    /// A solver configuration field is out of range.
    #[error("{field} = {value} is invalid: expected {expected}")]
    InvalidConfig {
        /// The field's name.
        field: &'static str,
        /// The rejected value, formatted.
        value: String,
        /// What the field accepts.
        expected: &'static str,
    },
}
