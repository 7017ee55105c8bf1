//! The propulsion power as the paper writes it (eq. 13).

use serde::{Deserialize, Serialize};

use crate::error::{EnergyError, Result, positive_finite};
use crate::model::{PowerTerms, PropulsionModel};
use crate::rotary_wing::RotaryWing;
use crate::speed::Speed;

/// Standard gravity in m/s^2 (exact, by definition).
pub const STANDARD_GRAVITY_M_S2: f64 = 9.806_65;

/// Parameters of the paper's eq. 13, in the paper's own lumped constants
/// (SI units). The paper's symbols map as follows:
///
/// | paper | field | meaning | in Zeng 2019 terms |
/// |---|---|---|---|
/// | `G` | `blade_profile_power_w` | blade profile power in hover, W | `P0 = delta/8 rho s A Omega^3 R^3` |
/// | `M_tip` | `tip_speed_m_s` | "the blade's rotor speed", m/s | `U_tip = Omega R` |
/// | `π` | `air_density_kg_m3` | air density, kg/m^3 (the paper reuses the letter pi) | `rho` |
/// | `H` | `parasite_area_m2` | fuselage equivalent flat-plate area, m^2 | `d0 s A` |
/// | `m_U` | `mass_kg` | UAV mass, kg | `W / g` |
/// | `g` | `gravity_m_s2` | gravitational acceleration, m/s^2 | |
/// | `A` | `disc_area_m2` | "the area of the UAV": rotor disc area, m^2 | `A` |
///
/// `Default` is [`PaperEq13Params::from_rotary_wing`] of Zeng's Table I:
/// `G` = 79.856 W, `M_tip` = 120 m/s, `π` = 1.225 kg/m^3, `H` = 0.01509 m^2,
/// `m_U` = 20 N / g = 2.0394 kg, `g` = 9.80665 m/s^2, `A` = 0.503 m^2.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperEq13Params {
    /// `G`: blade profile power in hover, W.
    pub blade_profile_power_w: f64,
    /// `M_tip`: rotor blade tip speed, m/s.
    pub tip_speed_m_s: f64,
    /// `π` in the paper: air density, kg/m^3.
    pub air_density_kg_m3: f64,
    /// `H`: fuselage equivalent flat-plate area `d0 s A`, m^2.
    pub parasite_area_m2: f64,
    /// `m_U`: UAV mass, kg.
    pub mass_kg: f64,
    /// `g`: gravitational acceleration, m/s^2.
    pub gravity_m_s2: f64,
    /// `A`: rotor disc area, m^2.
    pub disc_area_m2: f64,
}

impl PaperEq13Params {
    /// The lumped constants equivalent to a Zeng model: `G = P0`,
    /// `M_tip = Omega R`, `π = rho`, `H = d0 s A`, `m_U = W / g` with standard
    /// gravity, `A = A`. Zeng's induced-power correction `k` has no place in
    /// eq. 13 and is dropped; see [`PaperEq13`] for what that changes.
    ///
    /// ```
    /// use ris_uav_energy::{PaperEq13Params, RotaryWing};
    /// let zeng = RotaryWing::zeng2019();
    /// let p = PaperEq13Params::from_rotary_wing(&zeng);
    /// assert_eq!(p.blade_profile_power_w, zeng.blade_profile_power_w()); // G = P0
    /// assert_eq!(p.tip_speed_m_s, zeng.tip_speed_m_s()); // M_tip = Omega R = 120 m/s
    /// assert!((p.mass_kg * p.gravity_m_s2 - 20.0).abs() < 1e-12); // m_U g = W = 20 N
    /// assert!((p.parasite_area_m2 - 0.6 * 0.05 * 0.503).abs() < 1e-15); // H = d0 s A
    /// ```
    pub fn from_rotary_wing(model: &RotaryWing) -> Self {
        let p = model.params();
        PaperEq13Params {
            blade_profile_power_w: model.blade_profile_power_w(),
            tip_speed_m_s: model.tip_speed_m_s(),
            air_density_kg_m3: p.air_density_kg_m3,
            parasite_area_m2: p.fuselage_drag_ratio * p.rotor_solidity * p.disc_area_m2,
            mass_kg: p.weight_n / STANDARD_GRAVITY_M_S2,
            gravity_m_s2: STANDARD_GRAVITY_M_S2,
            disc_area_m2: p.disc_area_m2,
        }
    }

    /// Checks that every parameter is positive and finite.
    ///
    /// ```
    /// use ris_uav_energy::{EnergyError, PaperEq13Params};
    /// PaperEq13Params::default().validate()?;
    /// let bad = PaperEq13Params { disc_area_m2: 0.0, ..PaperEq13Params::default() };
    /// assert!(matches!(
    ///     bad.validate(),
    ///     Err(EnergyError::InvalidParameter { field: "disc_area_m2", .. })
    /// ));
    /// # Ok::<(), EnergyError>(())
    /// ```
    ///
    /// # Errors
    /// [`EnergyError::InvalidParameter`] naming the first bad field;
    /// [`EnergyError::PowerOverflow`] if the power would not be finite at
    /// [`Speed::MAX_M_S`].
    pub fn validate(&self) -> Result<()> {
        PaperEq13::new(*self).map(|_| ())
    }
}

impl Default for PaperEq13Params {
    /// [`PaperEq13Params::from_rotary_wing`] of [`RotaryWing::zeng2019`].
    fn default() -> Self {
        Self::from_rotary_wing(&RotaryWing::zeng2019())
    }
}

/// The propulsion power of the paper's eq. 13, with its blade-profile term
/// restored:
///
/// ```text
/// P(v) = G (1 + 3 v^2 / M_tip^2)                                  blade profile
///      + 1/2 π v^3 H                                              parasite
///      + m_U g sqrt((-v^2 + sqrt(v^4 + (m_U g / (π A))^2)) / 2)   induced
/// ```
///
/// (`π` is the paper's symbol for the air density.)
///
/// **What the paper prints vs what this implements.** The paper's blade
/// profile term reads `G (1 + 3 M_tip^2 / w_b^2)`: the speed `v` is missing
/// (and `w_b` is never defined), so read literally it is a constant. It is
/// implemented as `G (1 + 3 v^2 / M_tip^2)`, the form of its source, Zeng,
/// Xu, Zhang 2019, eq. (12). The parasite and induced terms are implemented
/// as printed. Dimensions check: `m_U g / (π A)` is N / (kg/m^3 · m^2) =
/// m^2/s^2, so the inner root is in m^2/s^2 and the induced term is weight
/// times a velocity, W. That velocity is the momentum-theory induced
/// velocity `v_i`, the root of `v_i^2 = (-v^2 + sqrt(v^4 + 4 v_h^4)) / 2`
/// with hover value `v_h = sqrt(m_U g / (2 π A))`; the paper's
/// `(m_U g / (π A))^2` is exactly `4 v_h^4`.
///
/// **Agreement with [`RotaryWing`].** With
/// [`PaperEq13Params::from_rotary_wing`], `v_h` equals Zeng's `v0`, and
/// eq. 13's induced term `W v_i(v)` equals Zeng's induced term divided by
/// `1 + k`, at every speed (the two are algebraically the same function).
/// The other two terms are identical. Hence
///
/// ```text
/// P_eq13(v) = P_zeng(v) - k W v_i(v)
/// ```
///
/// for every `v`: the models agree at every speed (in particular at `v = 0`)
/// exactly when `k = 0`; otherwise eq. 13 is lower by `k W v_i(v)`, which is
/// largest in hover (`k W v0 = k/(1+k) Pi`, 8.06 W for Table I) and decays
/// like `k W v0^2 / v` at speed, where parasite power dominates.
///
/// ```
/// use ris_uav_energy::{PaperEq13, PropulsionModel, RotaryWing, RotaryWingParams};
/// let zeng = RotaryWing::new(RotaryWingParams {
///     induced_power_correction: 0.0,
///     ..RotaryWingParams::zeng2019()
/// })
/// .unwrap();
/// let paper = PaperEq13::consistent_with(&zeng);
/// let (a, b) = (zeng.power(0.0).unwrap(), paper.power(0.0).unwrap());
/// assert!((a - b).abs() < 1e-9 * a);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperEq13 {
    params: PaperEq13Params,
    weight_n: f64,
    hover_disc_loading: f64,
    parasite_coefficient: f64,
}

impl PaperEq13 {
    /// Builds the model from validated parameters.
    ///
    /// ```
    /// use ris_uav_energy::{PaperEq13, PaperEq13Params, PropulsionModel};
    /// let paper = PaperEq13::new(PaperEq13Params::default())?;
    /// // In hover eq. 13 is G + m_U g v_h, with v_h = sqrt(m_U g / (2 π A)).
    /// let p = paper.params();
    /// let weight = p.mass_kg * p.gravity_m_s2;
    /// let v_h = (weight / (2.0 * p.air_density_kg_m3 * p.disc_area_m2)).sqrt();
    /// assert!((paper.hover_power() - (p.blade_profile_power_w + weight * v_h)).abs() < 1e-9);
    /// # Ok::<(), ris_uav_energy::EnergyError>(())
    /// ```
    ///
    /// # Errors
    /// See [`PaperEq13Params::validate`].
    pub fn new(params: PaperEq13Params) -> Result<Self> {
        positive_finite("blade_profile_power_w", params.blade_profile_power_w)?;
        positive_finite("tip_speed_m_s", params.tip_speed_m_s)?;
        positive_finite("air_density_kg_m3", params.air_density_kg_m3)?;
        positive_finite("parasite_area_m2", params.parasite_area_m2)?;
        positive_finite("mass_kg", params.mass_kg)?;
        positive_finite("gravity_m_s2", params.gravity_m_s2)?;
        positive_finite("disc_area_m2", params.disc_area_m2)?;

        let model = Self::derive(params);
        positive_finite("derived weight m_U g", model.weight_n)?;
        positive_finite("derived m_U g / (π A)", model.hover_disc_loading)?;
        positive_finite("derived parasite coefficient", model.parasite_coefficient)?;
        let v_max = Speed::MAX_M_S;
        // Profile and parasite grow with v, induced falls from its hover value.
        let bound = params.blade_profile_power_w
            * (1.0 + 3.0 * (v_max / params.tip_speed_m_s).powi(2))
            + model.terms(Speed::ZERO).induced_w
            + model.parasite_coefficient * v_max.powi(3);
        if !bound.is_finite() {
            return Err(EnergyError::PowerOverflow { power_w: bound });
        }
        Ok(model)
    }

    /// Derived constants, without checks.
    fn derive(params: PaperEq13Params) -> Self {
        let weight_n = params.mass_kg * params.gravity_m_s2;
        PaperEq13 {
            params,
            weight_n,
            hover_disc_loading: weight_n / (params.air_density_kg_m3 * params.disc_area_m2),
            parasite_coefficient: 0.5 * params.air_density_kg_m3 * params.parasite_area_m2,
        }
    }

    /// Eq. 13 with the constants of a Zeng model
    /// ([`PaperEq13Params::from_rotary_wing`]). It equals `model` at every
    /// speed when `k = 0` and is lower by `k W v_i(v)` otherwise.
    pub fn consistent_with(model: &RotaryWing) -> Self {
        // Every term is at most the matching term of `model`, which `RotaryWing::new`
        // already bounded, so (up to last-bit rounding right at f64::MAX) the
        // checks of `new` hold here too.
        Self::derive(PaperEq13Params::from_rotary_wing(model))
    }

    /// The parameters the model was built from.
    ///
    /// ```
    /// use ris_uav_energy::{PaperEq13, PaperEq13Params};
    /// let params = PaperEq13Params { mass_kg: 3.0, ..PaperEq13Params::default() };
    /// assert_eq!(PaperEq13::new(params)?.params(), &params);
    /// # Ok::<(), ris_uav_energy::EnergyError>(())
    /// ```
    pub fn params(&self) -> &PaperEq13Params {
        &self.params
    }

    /// Momentum-theory induced velocity `v_i` at horizontal speed `v`, in m/s:
    /// `sqrt((-v^2 + sqrt(v^4 + (m_U g / (π A))^2)) / 2)`.
    ///
    /// ```
    /// use ris_uav_energy::{PaperEq13, RotaryWing, Speed};
    /// let zeng = RotaryWing::zeng2019();
    /// let paper = PaperEq13::consistent_with(&zeng);
    /// let v_h = zeng.hover_induced_velocity_m_s(); // v_h = Zeng's v0
    /// assert!((paper.induced_velocity_m_s(Speed::ZERO) - v_h).abs() < 1e-12);
    /// // Momentum theory: v_i^4 + v^2 v_i^2 = v_h^4 at every speed.
    /// let (v, v_i) = (15.0, paper.induced_velocity_m_s(Speed::new(15.0)?));
    /// assert!((v_i.powi(4) + v * v * v_i * v_i - v_h.powi(4)).abs() < 1e-9);
    /// # Ok::<(), ris_uav_energy::EnergyError>(())
    /// ```
    pub fn induced_velocity_m_s(&self, speed: Speed) -> f64 {
        let v2 = speed.get() * speed.get();
        let c = self.hover_disc_loading;
        // -v^2 + sqrt(v^4 + c^2) = c^2 / (v^2 + sqrt(v^4 + c^2)), free of cancellation;
        // hypot and c * (c / ..) keep the squares from overflowing.
        let numerator = c * (c / (v2 + v2.hypot(c)));
        (numerator / 2.0).sqrt()
    }

    /// The three terms of eq. 13 at speed `v`.
    ///
    /// ```
    /// use ris_uav_energy::{PaperEq13, RotaryWing, Speed};
    /// let zeng = RotaryWing::zeng2019();
    /// let (v, paper) = (Speed::new(12.0)?, PaperEq13::consistent_with(&zeng));
    /// let (a, b) = (zeng.terms(v), paper.terms(v));
    /// assert!((a.blade_profile_w - b.blade_profile_w).abs() < 1e-9);
    /// assert!((a.parasite_w - b.parasite_w).abs() < 1e-9);
    /// // Eq. 13 lacks Zeng's correction k = 0.1: its induced power is Zeng's / (1 + k).
    /// assert!((a.induced_w / 1.1 - b.induced_w).abs() < 1e-9);
    /// # Ok::<(), ris_uav_energy::EnergyError>(())
    /// ```
    pub fn terms(&self, speed: Speed) -> PowerTerms {
        let v = speed.get();
        let p = &self.params;
        PowerTerms {
            blade_profile_w: p.blade_profile_power_w
                * (1.0 + 3.0 * v * v / (p.tip_speed_m_s * p.tip_speed_m_s)),
            parasite_w: self.parasite_coefficient * v * v * v,
            induced_w: self.weight_n * self.induced_velocity_m_s(speed),
        }
    }
}

impl PropulsionModel for PaperEq13 {
    fn power_at(&self, speed: Speed) -> f64 {
        self.terms(speed).total_w()
    }
}
