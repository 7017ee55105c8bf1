//! [`Channel`]: validated parameters plus the derived linear constants.

use crate::{ChannelError, ChannelParams};

/// A validated channel model. Build it once from [`ChannelParams`]; every model
/// function (eqs. 1-10) is a method on it, so parameters are checked once, not
/// per call.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    params: ChannelParams,
    rho: f64,
    los_fraction: f64,
    snr_scale: f64,
    bits_scale: f64,
    wavenumber_spacing: f64,
}

impl Channel {
    /// Validates `params` and precomputes the linear constants.
    ///
    /// ```
    /// use ris_uav_channel::{Channel, ChannelError, ChannelParams};
    /// let channel = Channel::new(ChannelParams { slot_s: 0.5, ..ChannelParams::paper() })?;
    /// assert_eq!(channel.params().slot_s, 0.5);
    /// let bad = ChannelParams { wavelength_m: -1.0, ..ChannelParams::paper() };
    /// assert!(matches!(
    ///     Channel::new(bad),
    ///     Err(ChannelError::InvalidParameter { field: "wavelength_m", .. })
    /// ));
    /// # Ok::<(), ChannelError>(())
    /// ```
    pub fn new(params: ChannelParams) -> Result<Self, ChannelError> {
        params.validate()?;
        Ok(Self::from_valid(params))
    }

    /// Precomputes the linear constants of parameters already validated.
    fn from_valid(params: ChannelParams) -> Self {
        Self {
            rho: params.rho(),
            los_fraction: params.rician_los_fraction(),
            snr_scale: params.snr_scale(),
            bits_scale: params.bandwidth_slot_product(),
            wavenumber_spacing: params.array_wavenumber_spacing(),
            params,
        }
    }

    /// The channel of the [`ChannelParams::paper`] preset.
    #[must_use]
    pub fn paper() -> Self {
        // The preset is valid (tested: `paper_equals_validated_construction`), so
        // it skips validation rather than carrying an impossible error.
        Self::from_valid(ChannelParams::paper())
    }

    /// The parameters this channel was built from.
    ///
    /// ```
    /// use ris_uav_channel::{Channel, ChannelParams};
    /// assert_eq!(Channel::paper().params(), &ChannelParams::paper());
    /// ```
    #[must_use]
    pub fn params(&self) -> &ChannelParams {
        &self.params
    }

    /// `ρ`, linear.
    ///
    /// ```
    /// use ris_uav_channel::Channel;
    /// let channel = Channel::paper(); // ρ = −10 dB
    /// assert_eq!(channel.rho(), channel.params().rho());
    /// assert!((channel.rho() - 0.1).abs() < 1e-15);
    /// ```
    #[must_use]
    pub fn rho(&self) -> f64 {
        self.rho
    }

    /// `K / (1 + K)`.
    ///
    /// ```
    /// use ris_uav_channel::Channel;
    /// let channel = Channel::paper(); // K = 10 dB
    /// assert_eq!(channel.rician_los_fraction(), channel.params().rician_los_fraction());
    /// assert!((channel.rician_los_fraction() - 10.0 / 11.0).abs() < 1e-15);
    /// ```
    #[must_use]
    pub fn rician_los_fraction(&self) -> f64 {
        self.los_fraction
    }

    /// `P / σ²`.
    ///
    /// ```
    /// use ris_uav_channel::Channel;
    /// let channel = Channel::paper(); // P = 20 dBm, σ² = −110 dBm: 130 dB
    /// assert_eq!(channel.snr_scale(), channel.params().snr_scale());
    /// assert!((channel.snr_scale() / 1e13 - 1.0).abs() < 1e-12);
    /// ```
    #[must_use]
    pub fn snr_scale(&self) -> f64 {
        self.snr_scale
    }

    /// `B · τ`.
    ///
    /// ```
    /// use ris_uav_channel::{Channel, ChannelParams};
    /// assert_eq!(Channel::paper().bandwidth_slot_product(), 1.0);
    /// let params = ChannelParams { bandwidth_hz: 2e6, slot_s: 0.5, ..ChannelParams::paper() };
    /// assert_eq!(Channel::new(params)?.bandwidth_slot_product(), 1e6);
    /// # Ok::<(), ris_uav_channel::ChannelError>(())
    /// ```
    #[must_use]
    pub fn bandwidth_slot_product(&self) -> f64 {
        self.bits_scale
    }

    /// `2π ζ / λ`.
    ///
    /// ```
    /// use ris_uav_channel::Channel;
    /// let channel = Channel::paper(); // ζ = λ/2
    /// assert_eq!(channel.array_wavenumber_spacing(), channel.params().array_wavenumber_spacing());
    /// assert!((channel.array_wavenumber_spacing() - std::f64::consts::PI).abs() < 1e-15);
    /// ```
    #[must_use]
    pub fn array_wavenumber_spacing(&self) -> f64 {
        self.wavenumber_spacing
    }

    /// A distance floored at `min_distance_m` (see [`ChannelParams::min_distance_m`]).
    pub(crate) fn floor_distance(&self, d: f64) -> f64 {
        d.max(self.params.min_distance_m)
    }
}

impl Default for Channel {
    /// The paper preset.
    fn default() -> Self {
        Self::paper()
    }
}

impl TryFrom<ChannelParams> for Channel {
    type Error = ChannelError;

    fn try_from(params: ChannelParams) -> Result<Self, ChannelError> {
        Self::new(params)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_equals_validated_construction() {
        assert_eq!(
            Channel::paper(),
            Channel::new(ChannelParams::paper()).unwrap()
        );
    }

    #[test]
    fn invalid_params_are_rejected() {
        let params = ChannelParams {
            wavelength_m: -1.0,
            ..ChannelParams::paper()
        };
        assert!(matches!(
            Channel::new(params),
            Err(ChannelError::InvalidParameter {
                field: "wavelength_m",
                ..
            })
        ));
    }
}
