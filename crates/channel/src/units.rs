//! Named conversions between decibel and linear quantities.
//!
//! The configuration surface speaks dB and dBm; every computation uses SI linear
//! values. These helpers are the only place where `10^(x/10)` is written.

/// Converts a power ratio in decibels to a linear power ratio: `10^(db / 10)`.
///
/// ```
/// use ris_uav_channel::units::db_to_linear;
/// assert!((db_to_linear(10.0) - 10.0).abs() < 1e-12);
/// ```
#[must_use]
pub fn db_to_linear(db: f64) -> f64 {
    10f64.powf(db / 10.0)
}

/// Converts a linear power ratio to decibels: `10 log10(linear)`.
///
/// Zero maps to `-inf`; negative or NaN input gives NaN.
///
/// ```
/// use ris_uav_channel::units::{db_to_linear, linear_to_db};
/// assert!((linear_to_db(100.0) - 20.0).abs() < 1e-12);
/// for x in [1e-14, 0.5, 3.0, 1e13] {
///     assert!((db_to_linear(linear_to_db(x)) - x).abs() <= 1e-12 * x);
/// }
/// assert_eq!(linear_to_db(0.0), f64::NEG_INFINITY);
/// ```
#[must_use]
pub fn linear_to_db(linear: f64) -> f64 {
    10.0 * linear.log10()
}

/// Converts a power in dBm (decibels relative to 1 mW) to watts.
///
/// ```
/// use ris_uav_channel::units::dbm_to_watts;
/// assert!((dbm_to_watts(20.0) - 0.1).abs() < 1e-15);
/// ```
#[must_use]
pub fn dbm_to_watts(dbm: f64) -> f64 {
    db_to_linear(dbm) * 1e-3
}

/// Converts a power in watts to dBm.
///
/// Zero maps to `-inf`; negative or NaN input gives NaN.
///
/// ```
/// use ris_uav_channel::units::{dbm_to_watts, watts_to_dbm};
/// assert!((watts_to_dbm(1.0) - 30.0).abs() < 1e-12); // 1 W = 1000 mW
/// assert!((watts_to_dbm(dbm_to_watts(-110.0)) + 110.0).abs() < 1e-12);
/// ```
#[must_use]
pub fn watts_to_dbm(watts: f64) -> f64 {
    linear_to_db(watts * 1e3)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    #[test]
    fn known_values() {
        assert_relative_eq!(db_to_linear(0.0), 1.0);
        assert_relative_eq!(db_to_linear(-10.0), 0.1, max_relative = 1e-15);
        assert_relative_eq!(db_to_linear(30.0), 1000.0, max_relative = 1e-15);
        assert_relative_eq!(linear_to_db(100.0), 20.0, max_relative = 1e-15);
        assert_relative_eq!(dbm_to_watts(0.0), 1e-3, max_relative = 1e-15);
        assert_relative_eq!(dbm_to_watts(-110.0), 1e-14, max_relative = 1e-13);
        assert_relative_eq!(watts_to_dbm(1.0), 30.0, max_relative = 1e-15);
        assert_eq!(linear_to_db(0.0), f64::NEG_INFINITY);
    }

    proptest! {
        #[test]
        fn round_trips(x in -200.0f64..200.0) {
            prop_assert!((linear_to_db(db_to_linear(x)) - x).abs() < 1e-11);
            prop_assert!((watts_to_dbm(dbm_to_watts(x)) - x).abs() < 1e-11);
        }
    }
}
