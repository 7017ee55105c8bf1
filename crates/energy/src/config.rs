//! Selecting a propulsion model from configuration.

use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::model::PropulsionModel;
use crate::paper_eq13::{PaperEq13, PaperEq13Params};
use crate::rotary_wing::{RotaryWing, RotaryWingParams};
use crate::speed::Speed;

/// Which propulsion model to use, with its parameters, as read from a config
/// file. Internally tagged by `model`:
///
/// ```toml
/// model = "rotary_wing"          # or "paper_eq13"
/// weight_n = 20.0
/// air_density_kg_m3 = 1.225
/// # ... every field of RotaryWingParams (or PaperEq13Params)
/// ```
///
/// Unknown fields are rejected. `Default` is Zeng's Table I rotary-wing model.
///
/// ```
/// use ris_uav_energy::{PropulsionConfig, PropulsionModel};
/// let json = r#"{"model": "paper_eq13", "blade_profile_power_w": 79.86,
///   "tip_speed_m_s": 120.0, "air_density_kg_m3": 1.225, "parasite_area_m2": 0.01509,
///   "mass_kg": 2.0394, "gravity_m_s2": 9.80665, "disc_area_m2": 0.503}"#;
/// let config: PropulsionConfig = serde_json::from_str(json).unwrap();
/// let model = config.build().unwrap();
/// assert!((model.power(0.0).unwrap() - 160.43).abs() < 0.1);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
#[non_exhaustive]
pub enum PropulsionConfig {
    /// Zeng, Xu, Zhang 2019, eq. (12), from physical parameters.
    RotaryWing(RotaryWingParams),
    /// The paper's eq. 13, from its lumped constants.
    PaperEq13(PaperEq13Params),
}

impl Default for PropulsionConfig {
    /// `RotaryWing(RotaryWingParams::zeng2019())`.
    fn default() -> Self {
        PropulsionConfig::RotaryWing(RotaryWingParams::zeng2019())
    }
}

impl PropulsionConfig {
    /// Checks the parameters of the selected model.
    ///
    /// ```
    /// use ris_uav_energy::{EnergyError, PropulsionConfig, RotaryWingParams};
    /// PropulsionConfig::default().validate()?;
    /// let bad = PropulsionConfig::RotaryWing(RotaryWingParams {
    ///     weight_n: -20.0,
    ///     ..RotaryWingParams::zeng2019()
    /// });
    /// assert!(matches!(
    ///     bad.validate(),
    ///     Err(EnergyError::InvalidParameter { field: "weight_n", .. })
    /// ));
    /// # Ok::<(), EnergyError>(())
    /// ```
    ///
    /// # Errors
    /// The selected model's validation error ([`RotaryWingParams::validate`],
    /// [`PaperEq13Params::validate`]).
    pub fn validate(&self) -> Result<()> {
        self.build().map(|_| ())
    }

    /// Builds the selected model.
    ///
    /// # Errors
    /// As [`PropulsionConfig::validate`].
    pub fn build(&self) -> Result<Propulsion> {
        Ok(match *self {
            PropulsionConfig::RotaryWing(p) => Propulsion::RotaryWing(RotaryWing::new(p)?),
            PropulsionConfig::PaperEq13(p) => Propulsion::PaperEq13(PaperEq13::new(p)?),
        })
    }
}

/// A built propulsion model of either kind (what [`PropulsionConfig::build`]
/// returns). A plain enum rather than a `Box<dyn PropulsionModel>`, so it is
/// `Copy` and needs no allocation.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Propulsion {
    /// Zeng, Xu, Zhang 2019, eq. (12).
    RotaryWing(RotaryWing),
    /// The paper's eq. 13.
    PaperEq13(PaperEq13),
}

impl Default for Propulsion {
    /// [`RotaryWing::zeng2019`].
    fn default() -> Self {
        Propulsion::RotaryWing(RotaryWing::zeng2019())
    }
}

impl PropulsionModel for Propulsion {
    fn power_at(&self, speed: Speed) -> f64 {
        match self {
            Propulsion::RotaryWing(m) => m.power_at(speed),
            Propulsion::PaperEq13(m) => m.power_at(speed),
        }
    }
}
