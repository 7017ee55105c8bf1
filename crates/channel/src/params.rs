//! Channel parameters: the configuration surface (dB/dBm where natural) and the
//! `paper()` preset.

use serde::{Deserialize, Serialize};

use crate::ChannelError;
use crate::units::{db_to_linear, dbm_to_watts};

/// Speed of light in vacuum, m/s.
pub const SPEED_OF_LIGHT_M_PER_S: f64 = 299_792_458.0;

/// Carrier frequency assumed by the paper preset (the paper gives none): the
/// 2.4 GHz ISM band used by most IoT radios, Hz.
pub const PAPER_CARRIER_HZ: f64 = 2.4e9;

/// Which vertical separation the direct link (eqs. 1-3) uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DirectHeight {
    /// Literal paper: the elevation angle is `atan(z_U / D̂)` and the distance is
    /// `sqrt(D̂² + z_U²)`, i.e. the device height is ignored (eqs. 1-2).
    UavAltitude,
    /// Geometric: use `z_U − z_i` in both, the true elevation and distance.
    HeightDifference,
}

/// Which direct-link gain the model uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum DirectGainModel {
    /// Expected gain over the LoS/NLoS state (eq. 3); deterministic. Paper preset.
    Expected,
    /// A LoS/NLoS state drawn per link and call from the caller's RNG with the
    /// probability of eq. 1, and the gain of that state (eq. 2).
    Sampled,
}

/// Parameters of the channel model (eqs. 1-10).
///
/// Missing fields in a serialised config take their [`ChannelParams::paper`]
/// value; unknown fields are rejected. Call [`validate`](Self::validate) (or
/// build a [`Channel`](crate::Channel), which does) before use. Accessors such as
/// [`rho`](Self::rho) and [`noise_w`](Self::noise_w) return SI linear values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ChannelParams {
    /// `η1` of the LoS probability (eq. 1), environment constant. Must be ≥ 0.
    pub eta_1: f64,
    /// `η2` of the LoS probability (eq. 1), per degree. Must be ≥ 0.
    pub eta_2: f64,
    /// `β1`, path-loss exponent of the direct-link **amplitude** (eq. 2):
    /// `h = D^{-β1}`, so the power falls as `D^{-2β1}`. Must be > 0.
    pub beta_1: f64,
    /// `β2`, NLoS attenuation of the direct-link amplitude (eq. 2), in [0, 1].
    pub beta_2: f64,
    /// `ρ`, power gain of the RIS links at the reference distance 1 m (eqs. 4, 6), dB.
    pub rho_db: f64,
    /// `α`, path-loss exponent (power) of the RIS links (eqs. 4, 6). Must be > 0.
    pub alpha: f64,
    /// Rician factor `K` of the RIS links (eqs. 4, 6), dB. The paper's model
    /// keeps only the LoS part `sqrt(K/(1+K))`; [`fading`](crate::fading)
    /// gives the scattered part.
    pub rician_k_db: f64,
    /// Carrier wavelength `λ`, metres. Must be > 0.
    pub wavelength_m: f64,
    /// RIS element spacing `ζ`, metres. Must be > 0.
    pub element_spacing_m: f64,
    /// Device transmit power `P`, dBm.
    pub tx_power_dbm: f64,
    /// Noise power `σ²`, dBm.
    pub noise_dbm: f64,
    /// Bandwidth `B` of one channel, Hz (eq. 10). Must be > 0.
    pub bandwidth_hz: f64,
    /// Slot length `τ`, seconds (eq. 10). Must be > 0.
    pub slot_s: f64,
    /// Distances below this are evaluated at it, metres (the paper's reference
    /// distance `D0 = 1 m`): the far-field path-loss laws are not valid closer in,
    /// and this keeps gains finite when a device sits on the RIS. Must be > 0.
    pub min_distance_m: f64,
    /// Vertical separation used by the direct link (eqs. 1-2).
    pub direct_height: DirectHeight,
    /// Expected (eq. 3) or sampled (eq. 2) direct gain.
    pub direct_gain: DirectGainModel,
}

impl Default for ChannelParams {
    /// The [`paper`](Self::paper) preset.
    fn default() -> Self {
        Self::paper()
    }
}

impl ChannelParams {
    /// The paper preset: every value the paper's Table of simulation parameters
    /// gives, and a documented choice for each value it leaves open (see
    /// [docs/parameters.md](https://github.com/ris-uav/ris-uav/blob/main/docs/parameters.md) for the reason behind each):
    ///
    /// | field | value | source |
    /// |---|---|---|
    /// | `eta_1`, `eta_2` | 11.95, 0.136 | paper (dense urban) |
    /// | `beta_1` | 3.0 | choice (regime) |
    /// | `beta_2` | 0.1 (−20 dB power) | choice (dense-urban NLoS excess loss) |
    /// | `rho_db` | −10 dB | paper's "10 dBm" read as a 10 dB loss |
    /// | `alpha` | 4 | paper |
    /// | `rician_k_db` | 10 dB | paper |
    /// | `wavelength_m` | c / 2.4 GHz | choice |
    /// | `element_spacing_m` | λ/2 | choice (usual) |
    /// | `tx_power_dbm`, `noise_dbm` | 20, −110 | paper |
    /// | `bandwidth_hz`, `slot_s` | 1, 1 (B·τ = 1) | paper's `l = log2(1 + Γ)` |
    /// | `min_distance_m` | 1 m | paper's reference distance D0 |
    /// | `direct_height` | `UavAltitude` | paper (literal `z_U`) |
    /// | `direct_gain` | `Expected` | paper (eq. 3) |
    ///
    /// ```
    /// use ris_uav_channel::ChannelParams;
    /// let p = ChannelParams::paper();
    /// p.validate()?;
    /// assert_eq!((p.eta_1, p.eta_2, p.alpha), (11.95, 0.136, 4.0)); // the paper's values
    /// assert_eq!((p.tx_power_dbm, p.noise_dbm), (20.0, -110.0));
    /// assert_eq!(p.element_spacing_m, p.wavelength_m / 2.0);
    /// assert_eq!(ChannelParams::default(), p);
    /// # Ok::<(), ris_uav_channel::ChannelError>(())
    /// ```
    #[must_use]
    pub fn paper() -> Self {
        let wavelength_m = SPEED_OF_LIGHT_M_PER_S / PAPER_CARRIER_HZ;
        Self {
            eta_1: 11.95,
            eta_2: 0.136,
            beta_1: 3.0,
            beta_2: 0.1,
            rho_db: -10.0,
            alpha: 4.0,
            rician_k_db: 10.0,
            wavelength_m,
            element_spacing_m: wavelength_m / 2.0,
            tx_power_dbm: 20.0,
            noise_dbm: -110.0,
            bandwidth_hz: 1.0,
            slot_s: 1.0,
            min_distance_m: 1.0,
            direct_height: DirectHeight::UavAltitude,
            direct_gain: DirectGainModel::Expected,
        }
    }

    /// Checks every field; the error names the first bad field and its value.
    ///
    /// ```
    /// use ris_uav_channel::{ChannelError, ChannelParams};
    /// ChannelParams::paper().validate()?;
    /// let amplifying = ChannelParams { beta_2: 1.5, ..ChannelParams::paper() };
    /// assert!(matches!(
    ///     amplifying.validate(),
    ///     Err(ChannelError::InvalidParameter { field: "beta_2", value, .. }) if value == 1.5
    /// ));
    /// # Ok::<(), ChannelError>(())
    /// ```
    pub fn validate(&self) -> Result<(), ChannelError> {
        let finite = |field, value: f64| -> Result<(), ChannelError> {
            if value.is_finite() {
                Ok(())
            } else {
                Err(ChannelError::InvalidParameter {
                    field,
                    value,
                    reason: "must be finite",
                })
            }
        };
        let positive = |field, value: f64| -> Result<(), ChannelError> {
            finite(field, value)?;
            if value > 0.0 {
                Ok(())
            } else {
                Err(ChannelError::InvalidParameter {
                    field,
                    value,
                    reason: "must be > 0",
                })
            }
        };
        let non_negative = |field, value: f64, reason| -> Result<(), ChannelError> {
            finite(field, value)?;
            if value >= 0.0 {
                Ok(())
            } else {
                Err(ChannelError::InvalidParameter {
                    field,
                    value,
                    reason,
                })
            }
        };
        non_negative(
            "eta_1",
            self.eta_1,
            "must be >= 0, otherwise eq. 1 gives probabilities outside [0, 1]",
        )?;
        non_negative(
            "eta_2",
            self.eta_2,
            "must be >= 0 so the LoS probability grows with the elevation angle",
        )?;
        positive("beta_1", self.beta_1)?;
        finite("beta_2", self.beta_2)?;
        if !(0.0..=1.0).contains(&self.beta_2) {
            return Err(ChannelError::InvalidParameter {
                field: "beta_2",
                value: self.beta_2,
                reason: "must lie in [0, 1] (an attenuation of the LoS amplitude)",
            });
        }
        finite("rho_db", self.rho_db)?;
        positive("alpha", self.alpha)?;
        finite("rician_k_db", self.rician_k_db)?;
        positive("wavelength_m", self.wavelength_m)?;
        positive("element_spacing_m", self.element_spacing_m)?;
        finite("tx_power_dbm", self.tx_power_dbm)?;
        finite("noise_dbm", self.noise_dbm)?;
        positive("bandwidth_hz", self.bandwidth_hz)?;
        positive("slot_s", self.slot_s)?;
        positive("min_distance_m", self.min_distance_m)?;
        // Derived values must stay finite and non-zero (e.g. rho_db = 4000 overflows).
        for (field, value, derived) in [
            ("rho_db", self.rho_db, self.rho()),
            ("rician_k_db", self.rician_k_db, self.rician_k()),
            ("tx_power_dbm", self.tx_power_dbm, self.tx_power_w()),
            ("noise_dbm", self.noise_dbm, self.noise_w()),
        ] {
            if !(derived.is_finite() && derived > 0.0) {
                return Err(ChannelError::InvalidParameter {
                    field,
                    value,
                    reason: "its linear value must be finite and > 0",
                });
            }
        }
        let scale = self.snr_scale();
        if !(scale.is_finite() && scale > 0.0) {
            return Err(ChannelError::InvalidParameter {
                field: "tx_power_dbm",
                value: self.tx_power_dbm,
                reason: "P / sigma^2 must be finite and > 0",
            });
        }
        Ok(())
    }

    /// `ρ` as a linear power gain.
    ///
    /// ```
    /// use ris_uav_channel::ChannelParams;
    /// let p = ChannelParams { rho_db: -30.0, ..ChannelParams::paper() };
    /// assert!((p.rho() - 1e-3).abs() < 1e-18);
    /// assert!((ChannelParams::paper().rho() - 0.1).abs() < 1e-15); // −10 dB
    /// ```
    #[must_use]
    pub fn rho(&self) -> f64 {
        db_to_linear(self.rho_db)
    }

    /// Rician factor `K`, linear.
    ///
    /// ```
    /// use ris_uav_channel::ChannelParams;
    /// assert!((ChannelParams::paper().rician_k() - 10.0).abs() < 1e-14); // 10 dB
    /// assert_eq!(ChannelParams { rician_k_db: 0.0, ..ChannelParams::paper() }.rician_k(), 1.0);
    /// ```
    #[must_use]
    pub fn rician_k(&self) -> f64 {
        db_to_linear(self.rician_k_db)
    }

    /// The Rician LoS power fraction `K / (1 + K)` (eqs. 4, 6).
    ///
    /// ```
    /// use ris_uav_channel::ChannelParams;
    /// assert!((ChannelParams::paper().rician_los_fraction() - 10.0 / 11.0).abs() < 1e-15);
    /// // K = 0 dB: LoS and scattered parts carry equal power.
    /// let equal = ChannelParams { rician_k_db: 0.0, ..ChannelParams::paper() };
    /// assert_eq!(equal.rician_los_fraction(), 0.5);
    /// ```
    #[must_use]
    pub fn rician_los_fraction(&self) -> f64 {
        let k = self.rician_k();
        k / (1.0 + k)
    }

    /// Transmit power `P`, watts.
    ///
    /// ```
    /// use ris_uav_channel::ChannelParams;
    /// assert!((ChannelParams::paper().tx_power_w() - 0.1).abs() < 1e-15); // 20 dBm
    /// ```
    #[must_use]
    pub fn tx_power_w(&self) -> f64 {
        dbm_to_watts(self.tx_power_dbm)
    }

    /// Noise power `σ²`, watts.
    ///
    /// ```
    /// use ris_uav_channel::ChannelParams;
    /// assert!((ChannelParams::paper().noise_w() / 1e-14 - 1.0).abs() < 1e-12); // −110 dBm
    /// ```
    #[must_use]
    pub fn noise_w(&self) -> f64 {
        dbm_to_watts(self.noise_dbm)
    }

    /// `P / σ²`, the factor that turns `|amplitude|²` into the SNR (eq. 8).
    ///
    /// ```
    /// use ris_uav_channel::{ChannelParams, units::linear_to_db};
    /// let p = ChannelParams::paper();
    /// assert_eq!(p.snr_scale(), p.tx_power_w() / p.noise_w());
    /// assert!((linear_to_db(p.snr_scale()) - 130.0).abs() < 1e-9); // 20 dBm − (−110 dBm)
    /// ```
    #[must_use]
    pub fn snr_scale(&self) -> f64 {
        self.tx_power_w() / self.noise_w()
    }

    /// `B · τ`, the factor in front of `log2(1 + Γ)` (eq. 10).
    ///
    /// ```
    /// use ris_uav_channel::ChannelParams;
    /// assert_eq!(ChannelParams::paper().bandwidth_slot_product(), 1.0); // l = log2(1 + Γ)
    /// let p = ChannelParams { bandwidth_hz: 1e6, slot_s: 0.1, ..ChannelParams::paper() };
    /// assert!((p.bandwidth_slot_product() - 1e5).abs() < 1e-9);
    /// ```
    #[must_use]
    pub fn bandwidth_slot_product(&self) -> f64 {
        self.bandwidth_hz * self.slot_s
    }

    /// Array phase step per unit direction cosine, `2π ζ / λ` (eqs. 5, 7).
    ///
    /// ```
    /// use ris_uav_channel::ChannelParams;
    /// let half_wave = ChannelParams::paper(); // ζ = λ/2: ψ = π φ
    /// assert!((half_wave.array_wavenumber_spacing() - std::f64::consts::PI).abs() < 1e-15);
    /// let p = ChannelParams { element_spacing_m: half_wave.wavelength_m / 4.0, ..half_wave };
    /// assert!((p.array_wavenumber_spacing() - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    /// ```
    #[must_use]
    pub fn array_wavenumber_spacing(&self) -> f64 {
        std::f64::consts::TAU * self.element_spacing_m / self.wavelength_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn paper_preset_is_valid_and_literal() {
        let p = ChannelParams::paper();
        p.validate().unwrap();
        assert_eq!(p, ChannelParams::default());
        // P/σ² = 20 dBm − (−110 dBm) = 130 dB.
        assert_relative_eq!(p.snr_scale(), 1e13, max_relative = 1e-12);
        assert_relative_eq!(p.rician_los_fraction(), 10.0 / 11.0, max_relative = 1e-15);
        assert_relative_eq!(p.bandwidth_slot_product(), 1.0);
        // ζ = λ/2 gives a phase step of π per unit direction cosine.
        assert_relative_eq!(
            p.array_wavenumber_spacing(),
            std::f64::consts::PI,
            max_relative = 1e-15
        );
    }

    #[test]
    fn each_bad_field_is_named() {
        type Breaker = fn(&mut ChannelParams);
        let cases: [(&str, Breaker); 13] = [
            ("eta_1", |p| p.eta_1 = -1.0),
            ("eta_2", |p| p.eta_2 = f64::NAN),
            ("beta_1", |p| p.beta_1 = 0.0),
            ("beta_2", |p| p.beta_2 = 1.5),
            ("rho_db", |p| p.rho_db = f64::INFINITY),
            ("alpha", |p| p.alpha = -2.0),
            ("wavelength_m", |p| p.wavelength_m = 0.0),
            ("element_spacing_m", |p| p.element_spacing_m = -0.1),
            ("noise_dbm", |p| p.noise_dbm = f64::NAN),
            ("bandwidth_hz", |p| p.bandwidth_hz = 0.0),
            ("slot_s", |p| p.slot_s = -1.0),
            ("min_distance_m", |p| p.min_distance_m = 0.0),
            ("rho_db", |p| p.rho_db = 4000.0),
        ];
        for (name, break_it) in cases {
            let mut p = ChannelParams::paper();
            break_it(&mut p);
            match p.validate() {
                Err(ChannelError::InvalidParameter { field, .. }) => assert_eq!(field, name),
                other => panic!("{name}: expected InvalidParameter, got {other:?}"),
            }
        }
    }

    #[test]
    fn serde_round_trip_and_partial_configs() {
        let p = ChannelParams::paper();
        let json = serde_json::to_string(&p).unwrap();
        let back: ChannelParams = serde_json::from_str(&json).unwrap();
        assert_eq!(back, p);

        let partial: ChannelParams =
            toml::from_str("beta_1 = 2.5\ndirect_height = \"height-difference\"").unwrap();
        assert_eq!(partial.beta_1, 2.5);
        assert_eq!(partial.direct_height, DirectHeight::HeightDifference);
        assert_eq!(partial.alpha, p.alpha);

        let unknown = toml::from_str::<ChannelParams>("beta_3 = 1.0");
        assert!(unknown.is_err());
    }
}
