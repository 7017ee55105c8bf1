//! SNR (eq. 8), its expanded form (eq. 9), ideally aligned phases, and bits per
//! slot (eq. 10).

use num_complex::Complex64;

use crate::array::check_elements;
use crate::geometry::distance;
use crate::{Channel, ChannelError, Point3};

/// The received amplitude of eq. 8, `h_d + Σ_m a_m e^{jθ_m}`, for the real direct
/// gain `direct_gain` (eq. 2 or 3), cascaded coefficients `a` and phase shifts
/// `theta` (radians).
///
/// Errors if `theta.len() != cascaded.len()` or a phase is not finite.
///
/// ```
/// use ris_uav_channel::{received_amplitude, Complex64 as C};
/// use std::f64::consts::{FRAC_PI_2, PI};
/// let a = [C::new(0.0, 1.0), C::new(-1.0, 0.0)];
/// assert_eq!(received_amplitude(1.0, &a, &[0.0, 0.0])?, C::new(0.0, 1.0)); // 1 + j − 1
/// let turned = received_amplitude(1.0, &a, &[-FRAC_PI_2, PI])?; // both paths onto h_d
/// assert!((turned - C::new(3.0, 0.0)).norm() < 1e-15);
/// assert!(received_amplitude(1.0, &a, &[0.0]).is_err());
/// # Ok::<(), ris_uav_channel::ChannelError>(())
/// ```
pub fn received_amplitude(
    direct_gain: f64,
    cascaded: &[Complex64],
    theta: &[f64],
) -> Result<Complex64, ChannelError> {
    if theta.len() != cascaded.len() {
        return Err(ChannelError::BufferLength {
            name: "theta",
            expected: cascaded.len(),
            got: theta.len(),
        });
    }
    let mut sum = Complex64::new(direct_gain, 0.0);
    for (a, &t) in cascaded.iter().zip(theta) {
        if !t.is_finite() {
            return Err(ChannelError::InvalidInput {
                name: "theta",
                value: t,
                reason: "phase shifts must be finite",
            });
        }
        sum += a * Complex64::cis(t);
    }
    Ok(sum)
}

/// The ideally aligned continuous phases: `θ_m = arg(h_d) − arg(a_m)` wrapped to
/// `[0, 2π)`, which rotate every path onto the direct one, so that
/// `|h_d + Σ a_m e^{jθ_m}| = |h_d| + Σ |a_m|`, the largest value any phase
/// vector can reach (triangle inequality).
///
/// Errors if `out.len() != cascaded.len()`.
pub fn aligned_phases(
    direct_gain: f64,
    cascaded: &[Complex64],
    out: &mut [f64],
) -> Result<(), ChannelError> {
    if out.len() != cascaded.len() {
        return Err(ChannelError::BufferLength {
            name: "out",
            expected: cascaded.len(),
            got: out.len(),
        });
    }
    let reference = if direct_gain < 0.0 {
        std::f64::consts::PI
    } else {
        0.0
    };
    for (t, a) in out.iter_mut().zip(cascaded) {
        *t = (reference - a.arg()).rem_euclid(std::f64::consts::TAU);
    }
    Ok(())
}

/// The received amplitude under [`aligned_phases`]: `|h_d| + Σ_m |a_m|`.
///
/// ```
/// use ris_uav_channel::{aligned_amplitude, received_amplitude, Complex64 as C};
/// let a = [C::new(3.0, 4.0), C::new(0.0, -1.0)];
/// assert_eq!(aligned_amplitude(-2.0, &a), 8.0); // 2 + 5 + 1
/// // No phase vector does better (triangle inequality).
/// for t in [0.0, 1.0, 2.5, 4.0] {
///     assert!(received_amplitude(-2.0, &a, &[t, 2.0 * t])?.norm() <= 8.0);
/// }
/// # Ok::<(), ris_uav_channel::ChannelError>(())
/// ```
#[must_use]
pub fn aligned_amplitude(direct_gain: f64, cascaded: &[Complex64]) -> f64 {
    direct_gain.abs() + cascaded.iter().map(|a| a.norm()).sum::<f64>()
}

impl Channel {
    /// SNR of a received amplitude (eq. 8): `P |amplitude|² / σ²`.
    #[must_use]
    pub fn snr_of_amplitude(&self, amplitude: Complex64) -> f64 {
        self.snr_scale() * amplitude.norm_sqr()
    }

    /// SNR of eq. 8, `P |h_d + h_RU^H Θ h_Ri|² / σ²`, with `h_RU^H Θ h_Ri =
    /// Σ_m a_m e^{jθ_m}`. See [`received_amplitude`] for the errors.
    pub fn snr(
        &self,
        direct_gain: f64,
        cascaded: &[Complex64],
        theta: &[f64],
    ) -> Result<f64, ChannelError> {
        Ok(self.snr_of_amplitude(received_amplitude(direct_gain, cascaded, theta)?))
    }

    /// SNR with ideally aligned continuous phases, `P (|h_d| + Σ|a_m|)² / σ²`:
    /// the single-device optimum of eq. 8.
    #[must_use]
    pub fn aligned_snr(&self, direct_gain: f64, cascaded: &[Complex64]) -> f64 {
        let amplitude = aligned_amplitude(direct_gain, cascaded);
        self.snr_scale() * (amplitude * amplitude)
    }

    /// SNR from the expanded form of eq. 9, evaluated term by term from the
    /// geometry, independently of the channel vectors (one complex exponential
    /// per element, no recurrence):
    ///
    /// `h = P_LoS D^{-β1} + β2 D^{-β1} − P_LoS β2 D^{-β1}
    ///    + ρ K/(K+1) / (sqrt(d_Ri^α) sqrt(d_RU^α)) Σ_m e^{j(θ_m + (2π/λ)(m−1)ζ(φ_RU − φ_Ri))}`,
    /// `Γ = P |h|² / σ²`.
    ///
    /// The exponent's sign is the one eq. 8 implies through `h_RU^H` (the paper
    /// prints the opposite; see [docs/model.md](https://github.com/ris-uav/ris-uav/blob/main/docs/model.md)). The direct term is the expected
    /// gain of eq. 3, as eq. 9 writes it. `M = theta.len()`.
    ///
    /// ```
    /// use ris_uav_channel::{Channel, Point3};
    /// let channel = Channel::paper();
    /// let (ris, uav) = (Point3::new(150.0, 0.0, 1.0), Point3::new(150.0, 20.0, 50.0));
    /// let device = Point3::new(140.0, 40.0, 1.0);
    /// let theta: Vec<f64> = (0..32).map(|m| 0.1 * f64::from(m)).collect();
    /// // Eq. 9 from the geometry agrees with eq. 8 from the channel vectors.
    /// let a = channel.cascaded_coefficients(ris, uav, device, theta.len())?;
    /// let eq8 = channel.snr(channel.expected_direct_gain(uav, device)?, &a, &theta)?;
    /// let eq9 = channel.snr_expanded(ris, uav, device, &theta)?;
    /// assert!((eq9 - eq8).abs() <= 1e-9 * eq8);
    /// # Ok::<(), ris_uav_channel::ChannelError>(())
    /// ```
    pub fn snr_expanded(
        &self,
        ris: Point3,
        uav: Point3,
        device: Point3,
        theta: &[f64],
    ) -> Result<f64, ChannelError> {
        check_elements(theta.len())?;
        let ris = ris.checked("ris")?;
        let uav = uav.checked("uav")?;
        let device = device.checked("device")?;
        let p = self.params();

        let g = self.direct_geometry_unchecked(uav, device);
        let p_los = self.los_probability_at(g.elevation_deg);
        let path = g.distance_m.powf(-p.beta_1);
        let direct = p_los * path + p.beta_2 * path - p_los * p.beta_2 * path;

        let d_ri = self.floor_distance(distance(ris, device));
        let d_ru = self.floor_distance(distance(ris, uav));
        let phi_ri = (ris.x - device.x) / d_ri;
        let phi_ru = (ris.x - uav.x) / d_ru;
        let k = p.rician_k();
        let coefficient =
            p.rho() * (k / (k + 1.0)) / (d_ri.powf(p.alpha).sqrt() * d_ru.powf(p.alpha).sqrt());
        let spacing_phase = std::f64::consts::TAU / p.wavelength_m * p.element_spacing_m;

        let mut sum = Complex64::new(0.0, 0.0);
        for (m, &t) in theta.iter().enumerate() {
            if !t.is_finite() {
                return Err(ChannelError::InvalidInput {
                    name: "theta",
                    value: t,
                    reason: "phase shifts must be finite",
                });
            }
            sum += Complex64::cis(t + spacing_phase * m as f64 * (phi_ru - phi_ri));
        }
        let amplitude = Complex64::new(direct, 0.0) + coefficient * sum;
        Ok(p.tx_power_w() * amplitude.norm_sqr() / p.noise_w())
    }

    /// Bits delivered in one slot on one channel (eq. 10): `B τ log2(1 + Γ)`
    /// (the scheduling indicator `δ` is the caller's).
    ///
    /// Errors unless `snr` is ≥ 0 (and not NaN).
    ///
    /// ```
    /// use ris_uav_channel::{Channel, ChannelParams};
    /// let channel = Channel::paper(); // B τ = 1: l = log2(1 + Γ)
    /// assert!((channel.bits_per_slot(1023.0)? - 10.0).abs() < 1e-12);
    /// assert!((channel.bits_per_slot(37.5)? - 38.5f64.log2()).abs() < 1e-12);
    /// let wide = Channel::new(ChannelParams { bandwidth_hz: 2.0, ..ChannelParams::paper() })?;
    /// assert!((wide.bits_per_slot(1023.0)? - 20.0).abs() < 1e-12); // B τ = 2
    /// assert!(channel.bits_per_slot(-1.0).is_err());
    /// # Ok::<(), ris_uav_channel::ChannelError>(())
    /// ```
    pub fn bits_per_slot(&self, snr: f64) -> Result<f64, ChannelError> {
        if snr >= 0.0 {
            Ok(self.bandwidth_slot_product() * snr.ln_1p() / std::f64::consts::LN_2)
        } else {
            Err(ChannelError::InvalidInput {
                name: "snr",
                value: snr,
                reason: "must be >= 0",
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn bits_per_slot_by_hand() {
        let ch = Channel::paper();
        assert_eq!(ch.bits_per_slot(0.0).unwrap(), 0.0);
        assert_relative_eq!(ch.bits_per_slot(1.0).unwrap(), 1.0, max_relative = 1e-15);
        assert_relative_eq!(
            ch.bits_per_slot(1023.0).unwrap(),
            10.0,
            max_relative = 1e-15
        );
        assert!(ch.bits_per_slot(-1.0).is_err());
        assert!(ch.bits_per_slot(f64::NAN).is_err());
    }

    #[test]
    fn aligned_phases_reach_the_bound() {
        let a = [
            Complex64::new(1.0, 2.0),
            Complex64::new(-3.0, 0.5),
            Complex64::new(0.0, -1.0),
        ];
        let mut theta = [0.0; 3];
        aligned_phases(2.0, &a, &mut theta).unwrap();
        assert!(
            theta
                .iter()
                .all(|t| (0.0..std::f64::consts::TAU).contains(t))
        );
        let amp = received_amplitude(2.0, &a, &theta).unwrap();
        assert_relative_eq!(amp.norm(), aligned_amplitude(2.0, &a), max_relative = 1e-15);
        assert!(amp.im.abs() < 1e-14);
    }

    #[test]
    fn length_mismatch_is_an_error() {
        let a = [Complex64::new(1.0, 0.0); 2];
        assert!(matches!(
            received_amplitude(1.0, &a, &[0.0]),
            Err(ChannelError::BufferLength { name: "theta", .. })
        ));
        assert!(matches!(
            received_amplitude(1.0, &a, &[0.0, f64::NAN]),
            Err(ChannelError::InvalidInput { name: "theta", .. })
        ));
    }
}
