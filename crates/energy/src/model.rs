//! The propulsion-power abstraction shared by every model.

use crate::error::Result;
use crate::speed::Speed;

/// Propulsion power of a UAV in level flight as a function of its horizontal
/// speed (the paper's eq. 13 and its source, Zeng, Xu, Zhang 2019, eq. (12)).
///
/// Implementors provide the infallible [`power_at`](Self::power_at) on an
/// already validated [`Speed`]; callers holding a raw `f64` use
/// [`power`](Self::power), which validates first. Implementations must return
/// a finite, strictly positive power for every valid speed (both models of
/// this crate guarantee it by checking their parameters at construction).
pub trait PropulsionModel {
    /// Power in watts at a validated horizontal speed.
    fn power_at(&self, speed: Speed) -> f64;

    /// Power in watts at a horizontal speed in m/s.
    ///
    /// # Errors
    /// [`crate::EnergyError::InvalidSpeed`] if `speed_m_s` is negative, not
    /// finite or above [`Speed::MAX_M_S`].
    fn power(&self, speed_m_s: f64) -> Result<f64> {
        Speed::new(speed_m_s).map(|v| self.power_at(v))
    }

    /// Hover power `P(0)` in watts.
    ///
    /// ```
    /// use ris_uav_energy::{PropulsionModel, RotaryWing, Speed};
    /// let uav = RotaryWing::zeng2019();
    /// assert_eq!(uav.hover_power(), uav.power(0.0)?);
    /// assert_eq!(uav.hover_power(), uav.power_at(Speed::ZERO));
    /// // Zeng, Xu, Zhang 2019, Table I: P(0) = P0 + Pi = 168.49 W.
    /// let p0_plus_pi = uav.blade_profile_power_w() + uav.induced_power_w();
    /// assert!((uav.hover_power() - p0_plus_pi).abs() < 1e-12);
    /// assert!((p0_plus_pi - 168.49).abs() < 0.01);
    /// # Ok::<(), ris_uav_energy::EnergyError>(())
    /// ```
    fn hover_power(&self) -> f64 {
        self.power_at(Speed::ZERO)
    }
}

impl<T: PropulsionModel + ?Sized> PropulsionModel for &T {
    fn power_at(&self, speed: Speed) -> f64 {
        (**self).power_at(speed)
    }
}

impl<T: PropulsionModel + ?Sized> PropulsionModel for Box<T> {
    fn power_at(&self, speed: Speed) -> f64 {
        (**self).power_at(speed)
    }
}

/// The three terms of the rotary-wing power at one speed, in watts
/// (the under-braces of the paper's eq. 13).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerTerms {
    /// Blade-profile power `P0 (1 + 3 v^2 / U_tip^2)`: drag on the rotor blades.
    pub blade_profile_w: f64,
    /// Parasite power `1/2 d0 rho s A v^3`: fuselage drag.
    pub parasite_w: f64,
    /// Induced power: the work of pushing air down to carry the weight.
    pub induced_w: f64,
}

impl PowerTerms {
    /// The total power in watts.
    ///
    /// ```
    /// use ris_uav_energy::{PropulsionModel, RotaryWing, Speed};
    /// let uav = RotaryWing::zeng2019();
    /// let v = Speed::new(10.0)?;
    /// let terms = uav.terms(v);
    /// assert_eq!(terms.total_w(), terms.blade_profile_w + terms.parasite_w + terms.induced_w);
    /// assert_eq!(terms.total_w(), uav.power_at(v));
    /// # Ok::<(), ris_uav_energy::EnergyError>(())
    /// ```
    pub fn total_w(&self) -> f64 {
        self.blade_profile_w + self.parasite_w + self.induced_w
    }
}
