//! The crate's error type.

/// Everything that can go wrong in this crate. Each variant names the offending
/// field or input and carries its value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ChannelError {
    /// A [`ChannelParams`](crate::ChannelParams) field is out of its domain.
    #[error("channel parameter `{field}` = {value} is invalid: {reason}")]
    InvalidParameter {
        /// Field name as written in the configuration.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// What the field must satisfy.
        reason: &'static str,
    },
    /// A scalar input (distance, gain, SNR, phase) is out of its domain.
    #[error("input `{name}` = {value} is invalid: {reason}")]
    InvalidInput {
        /// Name of the argument.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// What the argument must satisfy.
        reason: &'static str,
    },
    /// A position has a non-finite coordinate.
    #[error("position `{name}` = ({x}, {y}, {z}) has a non-finite coordinate")]
    NonFinitePosition {
        /// Which position (e.g. `uav`, `ris`, `device`).
        name: &'static str,
        /// x coordinate in metres.
        x: f64,
        /// y coordinate in metres.
        y: f64,
        /// z coordinate in metres.
        z: f64,
    },
    /// The number of RIS elements exceeds [`MAX_ELEMENTS`](crate::MAX_ELEMENTS).
    #[error("number of RIS elements M = {elements} exceeds the supported limit {limit}")]
    TooManyElements {
        /// Requested number of elements.
        elements: usize,
        /// The supported limit.
        limit: usize,
    },
    /// A caller-owned buffer has the wrong length.
    #[error("buffer `{name}` has length {got}, expected {expected}")]
    BufferLength {
        /// Name of the buffer argument.
        name: &'static str,
        /// Required length.
        expected: usize,
        /// Length passed in.
        got: usize,
    },
    /// A device index is not in the device set.
    #[error("device index {index} is out of range for {len} devices")]
    DeviceIndexOutOfRange {
        /// The rejected index.
        index: usize,
        /// Number of devices available.
        len: usize,
    },
}
