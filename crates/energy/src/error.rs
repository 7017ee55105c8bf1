//! The crate's single error type.

use thiserror::Error;

/// Everything that can go wrong in this crate. Every variant names the field
/// (or slot, or device) and carries the offending value, so a bad config or a
/// bad trajectory can be fixed from the message alone.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum EnergyError {
    /// A speed that is negative, not finite, or above [`crate::Speed::MAX_M_S`].
    #[error(
        "speed must be finite, non-negative and at most {max} m/s, got {value} m/s",
        max = crate::Speed::MAX_M_S
    )]
    InvalidSpeed {
        /// The rejected speed in m/s.
        value: f64,
    },

    /// The speed of one slot of a trajectory is invalid (see [`EnergyError::InvalidSpeed`]).
    #[error(
        "speed of slot {slot} must be finite, non-negative and at most {max} m/s, got {value} m/s",
        max = crate::Speed::MAX_M_S
    )]
    InvalidSlotSpeed {
        /// Zero-based slot index n (the move from position n to position n + 1).
        slot: usize,
        /// The rejected speed in m/s.
        value: f64,
    },

    /// A coordinate of a trajectory position is not finite.
    #[error("position {index}, axis {axis} must be finite, got {value} m")]
    InvalidPosition {
        /// Zero-based index of the position in the trajectory.
        index: usize,
        /// Zero-based coordinate axis (0 = x, 1 = y, 2 = z).
        axis: usize,
        /// The rejected coordinate in metres.
        value: f64,
    },

    /// A scalar parameter (mass, area, density, tau, energy, ...) is out of its range.
    #[error("{field} must be {requirement}, got {value}")]
    InvalidParameter {
        /// Name of the parameter, as spelled in the config or the function argument.
        field: &'static str,
        /// The rejected value (in the parameter's SI unit).
        value: f64,
        /// What the parameter must be, e.g. "positive and finite".
        requirement: &'static str,
    },

    /// A per-device bit count given to the energy-efficiency numerator is invalid.
    #[error("devices[{index}].{field} must be finite and non-negative, got {value} bits")]
    InvalidDeviceBits {
        /// Zero-based device index.
        index: usize,
        /// `required_bits` or `received_bits`.
        field: &'static str,
        /// The rejected value in bits.
        value: f64,
    },

    /// The parameters are individually valid but so large that the power
    /// would overflow `f64` at some valid speed.
    #[error(
        "parameters give a non-finite power bound ({power_w} W) at the maximum speed {max} m/s",
        max = crate::Speed::MAX_M_S
    )]
    PowerOverflow {
        /// The non-finite upper bound of the power over all valid speeds, in W.
        power_w: f64,
    },

    /// A characteristic-speed search found its minimum on an edge of its grid:
    /// the true minimiser lies outside the searched interval (or does not exist).
    #[error(
        "the minimum of {objective} lies at the edge {edge_m_s} m/s of the search grid; widen or refine the search"
    )]
    NoInteriorMinimum {
        /// What was minimised: "power" or "power per speed".
        objective: &'static str,
        /// The grid point (first positive or last) where the minimum was found, m/s.
        edge_m_s: f64,
    },
}

/// Shorthand for results of this crate.
pub type Result<T> = core::result::Result<T, EnergyError>;

/// `Ok(value)` if `value` is finite and strictly positive.
pub(crate) fn positive_finite(field: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(EnergyError::InvalidParameter {
            field,
            value,
            requirement: "positive and finite",
        })
    }
}

/// `Ok(value)` if `value` is finite and non-negative.
pub(crate) fn non_negative_finite(field: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(EnergyError::InvalidParameter {
            field,
            value,
            requirement: "non-negative and finite",
        })
    }
}
