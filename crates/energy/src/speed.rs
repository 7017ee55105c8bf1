//! A validated horizontal speed.

use crate::error::{EnergyError, Result};

/// A horizontal UAV speed in m/s, validated once: finite, non-negative and at
/// most [`Speed::MAX_M_S`].
///
/// Models evaluate a `Speed` infallibly ([`crate::PropulsionModel::power_at`]);
/// raw `f64` speeds go through [`Speed::new`] (or the fallible
/// [`crate::PropulsionModel::power`]) first, so bad input is an error, never a
/// panic or a NaN.
///
/// The upper bound keeps every term of the power models finite (model
/// constructors check the power bound at this speed); it is far above any
/// rotorcraft, and the models themselves only mean something for advance
/// ratios `v / U_tip` well below 1.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd, Default)]
pub struct Speed(f64);

impl Speed {
    /// Hovering: zero speed.
    pub const ZERO: Speed = Speed(0.0);

    /// The largest accepted speed, 10 km/s.
    pub const MAX_M_S: f64 = 1.0e4;

    /// Validates a speed in m/s.
    ///
    /// ```
    /// use ris_uav_energy::Speed;
    /// assert_eq!(Speed::new(12.5).unwrap().get(), 12.5);
    /// assert!(Speed::new(-1.0).is_err());
    /// assert!(Speed::new(f64::NAN).is_err());
    /// ```
    pub fn new(m_per_s: f64) -> Result<Speed> {
        if m_per_s.is_finite() && (0.0..=Self::MAX_M_S).contains(&m_per_s) {
            // `-0.0` passes the range check; store it as `+0.0` so hover is one value.
            Ok(Speed(m_per_s + 0.0))
        } else {
            Err(EnergyError::InvalidSpeed { value: m_per_s })
        }
    }

    /// The speed in m/s.
    pub fn get(self) -> f64 {
        self.0
    }

    /// True for hovering (zero speed).
    ///
    /// ```
    /// use ris_uav_energy::Speed;
    /// assert!(Speed::ZERO.is_hover());
    /// assert!(Speed::new(-0.0)?.is_hover()); // -0 is stored as +0: one hover value
    /// assert!(!Speed::new(1e-9)?.is_hover());
    /// # Ok::<(), ris_uav_energy::EnergyError>(())
    /// ```
    pub fn is_hover(self) -> bool {
        self.0 == 0.0
    }
}
