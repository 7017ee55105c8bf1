//! The rotary-wing propulsion model of Zeng, Xu, Zhang 2019, eq. (12).

use serde::{Deserialize, Serialize};

use crate::error::{EnergyError, Result, non_negative_finite, positive_finite};
use crate::model::{PowerTerms, PropulsionModel};
use crate::speed::Speed;

/// Physical parameters of a rotary-wing UAV, as in Table I of Zeng, Xu, Zhang,
/// "Energy Minimization for Wireless Communication With Rotary-Wing UAV",
/// IEEE TWC 2019 (the paper's ref. `zeng2019energy`). SI units throughout.
///
/// [`RotaryWingParams::zeng2019`] (also the `Default`) is that table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotaryWingParams {
    /// Aircraft weight `W` in newtons (Table I: 20 N).
    pub weight_n: f64,
    /// Air density `rho` in kg/m^3 (Table I: 1.225).
    pub air_density_kg_m3: f64,
    /// Rotor radius `R` in metres (Table I: 0.4 m).
    pub rotor_radius_m: f64,
    /// Rotor disc area `A` in m^2 (Table I: 0.503 m^2, i.e. `pi R^2` rounded).
    pub disc_area_m2: f64,
    /// Blade angular velocity `Omega` in rad/s (Table I: 300 rad/s).
    pub blade_angular_velocity_rad_s: f64,
    /// Rotor solidity `s`, dimensionless (Table I: 0.05).
    pub rotor_solidity: f64,
    /// Fuselage drag ratio `d0`, dimensionless (Table I: 0.6).
    pub fuselage_drag_ratio: f64,
    /// Profile drag coefficient `delta`, dimensionless (Table I: 0.012).
    pub profile_drag_coefficient: f64,
    /// Incremental correction factor to induced power `k`, dimensionless,
    /// `>= 0` (Table I: 0.1).
    pub induced_power_correction: f64,
}

impl RotaryWingParams {
    /// Table I of Zeng, Xu, Zhang 2019.
    ///
    /// Derived values: `P0` = 79.86 W, `Pi` = 88.63 W, `v0` = 4.03 m/s,
    /// `U_tip` = 120 m/s, hover power `P(0)` = 168.49 W.
    pub const fn zeng2019() -> Self {
        RotaryWingParams {
            weight_n: 20.0,
            air_density_kg_m3: 1.225,
            rotor_radius_m: 0.4,
            disc_area_m2: 0.503,
            blade_angular_velocity_rad_s: 300.0,
            rotor_solidity: 0.05,
            fuselage_drag_ratio: 0.6,
            profile_drag_coefficient: 0.012,
            induced_power_correction: 0.1,
        }
    }

    /// Checks every parameter: all positive and finite, except
    /// `induced_power_correction`, which may be zero.
    ///
    /// ```
    /// use ris_uav_energy::{EnergyError, RotaryWingParams};
    /// let table_i = RotaryWingParams::zeng2019();
    /// table_i.validate()?;
    /// RotaryWingParams { induced_power_correction: 0.0, ..table_i }.validate()?;
    /// let bad = RotaryWingParams { rotor_radius_m: f64::NAN, ..table_i };
    /// assert!(matches!(
    ///     bad.validate(),
    ///     Err(EnergyError::InvalidParameter { field: "rotor_radius_m", .. })
    /// ));
    /// # Ok::<(), EnergyError>(())
    /// ```
    ///
    /// # Errors
    /// [`EnergyError::InvalidParameter`] naming the first bad field;
    /// [`EnergyError::PowerOverflow`] if the parameters are so large that the
    /// power would not be finite at [`Speed::MAX_M_S`].
    pub fn validate(&self) -> Result<()> {
        RotaryWing::new(*self).map(|_| ())
    }
}

impl Default for RotaryWingParams {
    /// [`RotaryWingParams::zeng2019`].
    fn default() -> Self {
        Self::zeng2019()
    }
}

/// The rotary-wing power model, Zeng, Xu, Zhang 2019, eq. (12):
///
/// ```text
/// P(v) = P0 (1 + 3 v^2 / U_tip^2)
///      + Pi (sqrt(1 + v^4 / (4 v0^4)) - v^2 / (2 v0^2))^(1/2)
///      + 1/2 d0 rho s A v^3
/// ```
///
/// with `P0 = delta/8 rho s A Omega^3 R^3` (blade profile power in hover),
/// `Pi = (1 + k) W^(3/2) / sqrt(2 rho A)` (induced power in hover),
/// `v0 = sqrt(W / (2 rho A))` (mean rotor induced velocity in hover) and
/// `U_tip = Omega R` (tip speed). It is the physically complete form of the
/// paper's eq. 13 (see [`crate::PaperEq13`] for the form the paper prints).
///
/// ```
/// use ris_uav_energy::{PropulsionModel, RotaryWing};
/// let uav = RotaryWing::zeng2019();
/// let hover = uav.power(0.0).unwrap();
/// assert!((hover - 168.49).abs() < 0.1);
/// assert!(uav.power(10.0).unwrap() < hover); // forward flight is cheaper
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotaryWing {
    params: RotaryWingParams,
    p0: f64,
    pi: f64,
    v0: f64,
    u_tip: f64,
    parasite_coefficient: f64,
}

impl RotaryWing {
    /// Builds the model from validated physical parameters.
    ///
    /// # Errors
    /// See [`RotaryWingParams::validate`].
    pub fn new(params: RotaryWingParams) -> Result<Self> {
        positive_finite("weight_n", params.weight_n)?;
        positive_finite("air_density_kg_m3", params.air_density_kg_m3)?;
        positive_finite("rotor_radius_m", params.rotor_radius_m)?;
        positive_finite("disc_area_m2", params.disc_area_m2)?;
        positive_finite(
            "blade_angular_velocity_rad_s",
            params.blade_angular_velocity_rad_s,
        )?;
        positive_finite("rotor_solidity", params.rotor_solidity)?;
        positive_finite("fuselage_drag_ratio", params.fuselage_drag_ratio)?;
        positive_finite("profile_drag_coefficient", params.profile_drag_coefficient)?;
        non_negative_finite("induced_power_correction", params.induced_power_correction)?;

        // Inputs are fine; extreme magnitudes can still over- or underflow the
        // derived constants, so check those too.
        let model = Self::derive(params);
        positive_finite("derived tip speed Omega R", model.u_tip)?;
        positive_finite("derived blade profile power P0", model.p0)?;
        positive_finite("derived hover induced velocity v0", model.v0)?;
        positive_finite("derived hover induced power Pi", model.pi)?;
        positive_finite("derived parasite coefficient", model.parasite_coefficient)?;

        // Every term is bounded on [0, MAX]: profile and parasite grow with v,
        // induced falls from Pi. A finite bound means a finite power everywhere.
        let v_max = Speed::MAX_M_S;
        let bound = model.p0 * (1.0 + 3.0 * (v_max / model.u_tip).powi(2))
            + model.pi
            + model.parasite_coefficient * v_max.powi(3);
        if !bound.is_finite() {
            return Err(EnergyError::PowerOverflow { power_w: bound });
        }
        Ok(model)
    }

    /// The derived constants of eq. (12), without any checks.
    fn derive(params: RotaryWingParams) -> Self {
        let RotaryWingParams {
            weight_n: w,
            air_density_kg_m3: rho,
            rotor_radius_m: r,
            disc_area_m2: a,
            blade_angular_velocity_rad_s: omega,
            rotor_solidity: s,
            fuselage_drag_ratio: d0,
            profile_drag_coefficient: delta,
            induced_power_correction: k,
        } = params;
        let u_tip = omega * r;
        let v0 = (w / (2.0 * rho * a)).sqrt();
        RotaryWing {
            params,
            p0: delta / 8.0 * rho * s * a * u_tip.powi(3),
            // (1 + k) W^(3/2) / sqrt(2 rho A) = (1 + k) W v0.
            pi: (1.0 + k) * w * v0,
            v0,
            u_tip,
            parasite_coefficient: 0.5 * d0 * rho * s * a,
        }
    }

    /// The model with Zeng's Table I ([`RotaryWingParams::zeng2019`]).
    pub fn zeng2019() -> Self {
        // Table I passes `new`'s checks (tested); no need to repeat them here.
        Self::derive(RotaryWingParams::zeng2019())
    }

    /// The parameters the model was built from.
    ///
    /// ```
    /// use ris_uav_energy::{RotaryWing, RotaryWingParams};
    /// assert_eq!(RotaryWing::zeng2019().params(), &RotaryWingParams::zeng2019());
    /// ```
    pub fn params(&self) -> &RotaryWingParams {
        &self.params
    }

    /// Blade profile power in hover `P0 = delta/8 rho s A Omega^3 R^3`, in W.
    ///
    /// ```
    /// use ris_uav_energy::RotaryWing;
    /// // Table I: delta = 0.012, rho = 1.225, s = 0.05, A = 0.503, Omega R = 120 m/s.
    /// let p0 = 0.012 / 8.0 * 1.225 * 0.05 * 0.503 * 120f64.powi(3);
    /// assert!((RotaryWing::zeng2019().blade_profile_power_w() - p0).abs() < 1e-9);
    /// assert!((p0 - 79.86).abs() < 0.01);
    /// ```
    pub fn blade_profile_power_w(&self) -> f64 {
        self.p0
    }

    /// Induced power in hover `Pi = (1 + k) W^(3/2) / sqrt(2 rho A)`, in W.
    ///
    /// ```
    /// use ris_uav_energy::RotaryWing;
    /// let uav = RotaryWing::zeng2019();
    /// // Table I: k = 0.1, W = 20 N; Pi = (1 + k) W v0.
    /// let pi = 1.1 * 20.0 * uav.hover_induced_velocity_m_s();
    /// assert!((uav.induced_power_w() - pi).abs() < 1e-9);
    /// assert!((pi - 88.63).abs() < 0.01);
    /// ```
    pub fn induced_power_w(&self) -> f64 {
        self.pi
    }

    /// Mean rotor induced velocity in hover `v0 = sqrt(W / (2 rho A))`, in m/s.
    ///
    /// ```
    /// use ris_uav_energy::RotaryWing;
    /// let v0 = (20.0f64 / (2.0 * 1.225 * 0.503)).sqrt(); // Table I
    /// assert!((RotaryWing::zeng2019().hover_induced_velocity_m_s() - v0).abs() < 1e-12);
    /// assert!((v0 - 4.03).abs() < 0.005);
    /// ```
    pub fn hover_induced_velocity_m_s(&self) -> f64 {
        self.v0
    }

    /// Rotor blade tip speed `U_tip = Omega R`, in m/s.
    ///
    /// ```
    /// use ris_uav_energy::RotaryWing;
    /// // Table I: Omega = 300 rad/s, R = 0.4 m.
    /// assert!((RotaryWing::zeng2019().tip_speed_m_s() - 120.0).abs() < 1e-12);
    /// ```
    pub fn tip_speed_m_s(&self) -> f64 {
        self.u_tip
    }

    /// Parasite-power coefficient `1/2 d0 rho s A`, in W s^3 / m^3
    /// (parasite power is this times `v^3`).
    ///
    /// ```
    /// use ris_uav_energy::{RotaryWing, Speed};
    /// let uav = RotaryWing::zeng2019();
    /// // Table I: d0 = 0.6, rho = 1.225, s = 0.05, A = 0.503.
    /// assert!((uav.parasite_coefficient() - 0.5 * 0.6 * 1.225 * 0.05 * 0.503).abs() < 1e-15);
    /// let parasite = uav.terms(Speed::new(20.0)?).parasite_w;
    /// assert!((parasite - uav.parasite_coefficient() * 8000.0).abs() < 1e-9);
    /// # Ok::<(), ris_uav_energy::EnergyError>(())
    /// ```
    pub fn parasite_coefficient(&self) -> f64 {
        self.parasite_coefficient
    }

    /// The three terms of eq. (12) at speed `v`.
    ///
    /// ```
    /// use ris_uav_energy::{RotaryWing, Speed};
    /// let uav = RotaryWing::zeng2019();
    /// // In hover: P0, no parasite power, and Pi.
    /// let hover = uav.terms(Speed::ZERO);
    /// assert_eq!(hover.blade_profile_w, uav.blade_profile_power_w());
    /// assert_eq!(hover.parasite_w, 0.0);
    /// assert!((hover.induced_w - uav.induced_power_w()).abs() < 1e-12);
    /// // Forward flight: more blade-profile drag, less induced power.
    /// let cruise = uav.terms(Speed::new(15.0)?);
    /// assert!(cruise.blade_profile_w > hover.blade_profile_w);
    /// assert!(cruise.induced_w < hover.induced_w);
    /// # Ok::<(), ris_uav_energy::EnergyError>(())
    /// ```
    pub fn terms(&self, speed: Speed) -> PowerTerms {
        let v = speed.get();
        let v2 = v * v;
        // sqrt(1 + x^2) - x = 1 / (sqrt(1 + x^2) + x): no cancellation at high speed.
        let x = v2 / (2.0 * self.v0 * self.v0);
        let induced_factor = (1.0 / (1.0f64.hypot(x) + x)).sqrt();
        PowerTerms {
            blade_profile_w: self.p0 * (1.0 + 3.0 * v2 / (self.u_tip * self.u_tip)),
            parasite_w: self.parasite_coefficient * v2 * v,
            induced_w: self.pi * induced_factor,
        }
    }
}

impl PropulsionModel for RotaryWing {
    fn power_at(&self, speed: Speed) -> f64 {
        self.terms(speed).total_w()
    }
}
