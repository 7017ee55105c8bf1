//! The RIS links: UAV-RIS channel `h_RU` (eq. 4), RIS-device channel `h_Ri`
//! (eq. 6), and the cascaded coefficients `a_m = conj(h_RU[m]) h_Ri[m]` that
//! make eq. 8's received amplitude `h_d + Σ_m a_m e^{jθ_m}`.

use num_complex::Complex64;
use serde::Serialize;

use crate::array::{check_elements, scaled_array_response};
use crate::geometry::distance;
use crate::{Channel, ChannelError, Point3};

/// One RIS link (to the UAV, eq. 4, or to a device, eq. 6), reduced to the two
/// numbers its channel vector depends on: `h[m] = amplitude · exp(−j m phase_step)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RisLink {
    /// Distance RIS-endpoint `D`, floored at `min_distance_m`, metres.
    pub distance_m: f64,
    /// Direction cosine along the array axis `φ = (x_R − x)/D` (eqs. 5, 7).
    pub direction_cosine: f64,
    /// `sqrt(ρ D^{-α} K/(1+K))`: path loss and Rician LoS part (eqs. 4, 6).
    pub amplitude: f64,
    /// `ψ = (2π/λ) ζ φ`, radians (eqs. 5, 7).
    pub phase_step: f64,
}

impl RisLink {
    /// Fills `out` with the channel vector `h[m] = amplitude · exp(−j m ψ)`,
    /// `M = out.len()` (eq. 4 or 6, with the array response of eq. 5 or 7).
    pub fn fill_channel(&self, out: &mut [Complex64]) -> Result<(), ChannelError> {
        check_elements(out.len())?;
        self.fill_channel_unchecked(out);
        Ok(())
    }

    pub(crate) fn fill_channel_unchecked(&self, out: &mut [Complex64]) {
        scaled_array_response(self.amplitude, self.phase_step, out);
    }
}

/// The cascaded coefficients `a[m] = conj(h_RU[m]) · h_Ri[m]` (the summands of
/// `h_RU^H Θ h_Ri` in eq. 8, without the phase shifts).
///
/// Errors if the three slices differ in length.
///
/// ```
/// use ris_uav_channel::{cascade, Complex64 as C};
/// let h_ru = [C::new(1.0, 1.0), C::new(0.0, 2.0)];
/// let h_ri = [C::new(1.0, 1.0), C::new(3.0, 0.0)];
/// let mut a = [C::default(); 2];
/// cascade(&h_ru, &h_ri, &mut a)?;
/// assert_eq!(a, [C::new(2.0, 0.0), C::new(0.0, -6.0)]); // |1 + j|², conj(2j) · 3
/// assert!(cascade(&h_ru, &h_ri[..1], &mut a).is_err());
/// # Ok::<(), ris_uav_channel::ChannelError>(())
/// ```
pub fn cascade(
    h_ru: &[Complex64],
    h_ri: &[Complex64],
    out: &mut [Complex64],
) -> Result<(), ChannelError> {
    for (name, len) in [("h_ri", h_ri.len()), ("out", out.len())] {
        if len != h_ru.len() {
            return Err(ChannelError::BufferLength {
                name,
                expected: h_ru.len(),
                got: len,
            });
        }
    }
    cascade_unchecked(h_ru, h_ri, out);
    Ok(())
}

pub(crate) fn cascade_unchecked(h_ru: &[Complex64], h_ri: &[Complex64], out: &mut [Complex64]) {
    for ((a, u), d) in out.iter_mut().zip(h_ru).zip(h_ri) {
        *a = u.conj() * d;
    }
}

/// In place: `row[m] = conj(h_RU[m]) · row[m]`, where `row` holds `h_Ri` on
/// entry (the same product as [`cascade_unchecked`], bit for bit).
pub(crate) fn cascade_in_place(h_ru: &[Complex64], row: &mut [Complex64]) {
    for (a, u) in row.iter_mut().zip(h_ru) {
        *a = u.conj() * *a;
    }
}

impl Channel {
    /// The link between the RIS at `ris` and an endpoint `end` (UAV or device).
    pub fn ris_link(&self, ris: Point3, end: Point3) -> Result<RisLink, ChannelError> {
        let ris = ris.checked("ris")?;
        let end = end.checked("end")?;
        Ok(self.ris_link_unchecked(ris, end))
    }

    pub(crate) fn ris_link_unchecked(&self, ris: Point3, end: Point3) -> RisLink {
        let p = self.params();
        let distance_m = self.floor_distance(distance(ris, end));
        // The floored distance keeps |φ| ≤ 1 and finite even at zero range.
        let direction_cosine = (ris.x - end.x) / distance_m;
        let amplitude =
            (self.rho() * distance_m.powf(-p.alpha) * self.rician_los_fraction()).sqrt();
        RisLink {
            distance_m,
            direction_cosine,
            amplitude,
            phase_step: self.array_wavenumber_spacing() * direction_cosine,
        }
    }

    /// Fills `out` with the UAV-RIS channel `h_RU` (eq. 4), `M = out.len()`.
    ///
    /// ```
    /// use ris_uav_channel::{Channel, Complex64, Point3};
    /// let (ris, uav) = (Point3::new(150.0, 0.0, 1.0), Point3::new(120.0, 40.0, 50.0));
    /// let mut h = [Complex64::default(); 4];
    /// Channel::paper().ris_uav_channel(ris, uav, &mut h)?;
    /// let d = 4901f64.sqrt(); // |(30, −40, −49)|
    /// let amplitude = (0.1 * d.powi(-4) * 10.0 / 11.0).sqrt(); // sqrt(ρ D^-α K/(1+K))
    /// assert!(h.iter().all(|x| (x.norm() - amplitude).abs() < 1e-12 * amplitude));
    /// // Array response (eq. 5): step exp(−jψ), ψ = π φ for ζ = λ/2, φ = 30 / D.
    /// let psi = std::f64::consts::PI * 30.0 / d;
    /// assert!((h[1] / h[0] - Complex64::cis(-psi)).norm() < 1e-12);
    /// # Ok::<(), ris_uav_channel::ChannelError>(())
    /// ```
    pub fn ris_uav_channel(
        &self,
        ris: Point3,
        uav: Point3,
        out: &mut [Complex64],
    ) -> Result<(), ChannelError> {
        let uav = uav.checked("uav")?;
        self.ris_link(ris, uav)?.fill_channel(out)
    }

    /// Fills `out` with the RIS-device channel `h_Ri` (eq. 6), `M = out.len()`.
    ///
    /// ```
    /// use ris_uav_channel::{Channel, Complex64, Point3};
    /// let ris = Point3::new(150.0, 0.0, 1.0);
    /// let device = Point3::new(150.0, 30.0, 41.0); // D = 50 m, broadside: φ = 0
    /// let mut h = [Complex64::default(); 4];
    /// Channel::paper().ris_device_channel(ris, device, &mut h)?;
    /// // No phase progression across the array (eq. 7): every entry is sqrt(ρ D^-α K/(1+K)).
    /// let amplitude = (0.1 * 50f64.powi(-4) * 10.0 / 11.0).sqrt();
    /// assert!(h.iter().all(|x| (x - amplitude).norm() < 1e-12 * amplitude));
    /// # Ok::<(), ris_uav_channel::ChannelError>(())
    /// ```
    pub fn ris_device_channel(
        &self,
        ris: Point3,
        device: Point3,
        out: &mut [Complex64],
    ) -> Result<(), ChannelError> {
        let device = device.checked("device")?;
        self.ris_link(ris, device)?.fill_channel(out)
    }

    /// The `M = elements` cascaded coefficients `a_m = conj(h_RU[m]) h_Ri[m]` of
    /// one UAV-RIS-device path (eqs. 4-8). Allocates; the per-slot path is
    /// [`ChannelBatch`](crate::ChannelBatch), which gives bit-identical values.
    ///
    /// ```
    /// use ris_uav_channel::{Channel, Point3};
    /// let ris = Point3::new(150.0, 0.0, 1.0);
    /// let (uav, device) = (Point3::new(120.0, 40.0, 50.0), Point3::new(150.0, 30.0, 41.0));
    /// let a = Channel::paper().cascaded_coefficients(ris, uav, device, 8)?;
    /// // |a_m| = ρ K/(K+1) / (sqrt(D_Ri^α) sqrt(D_RU^α)), the coefficient of eq. 9.
    /// let magnitude = 0.1 * (10.0 / 11.0) / (50f64.powi(2) * 4901.0);
    /// assert_eq!(a.len(), 8);
    /// assert!(a.iter().all(|x| (x.norm() - magnitude).abs() < 1e-12 * magnitude));
    /// # Ok::<(), ris_uav_channel::ChannelError>(())
    /// ```
    pub fn cascaded_coefficients(
        &self,
        ris: Point3,
        uav: Point3,
        device: Point3,
        elements: usize,
    ) -> Result<Vec<Complex64>, ChannelError> {
        check_elements(elements)?;
        let mut h_ru = vec![Complex64::default(); elements];
        let mut h_ri = vec![Complex64::default(); elements];
        self.ris_uav_channel(ris, uav, &mut h_ru)?;
        self.ris_device_channel(ris, device, &mut h_ri)?;
        let mut a = vec![Complex64::default(); elements];
        cascade_unchecked(&h_ru, &h_ri, &mut a);
        Ok(a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn ris_link_by_hand() {
        // Paper preset: ρ = 0.1, K/(1+K) = 10/11, α = 4, ζ = λ/2 (ψ = π φ).
        // RIS at (150, 0, 1), UAV at (120, 40, 50): Δ = (30, −40, −49),
        // D = sqrt(900 + 1600 + 2401) = 70.007142..., φ = 30 / D.
        let ch = Channel::paper();
        let ris = Point3::new(150.0, 0.0, 1.0);
        let uav = Point3::new(120.0, 40.0, 50.0);
        let link = ch.ris_link(ris, uav).unwrap();
        let d = 4901f64.sqrt();
        assert_relative_eq!(link.distance_m, d, max_relative = 1e-15);
        assert_relative_eq!(link.direction_cosine, 30.0 / d, max_relative = 1e-15);
        let amplitude = (0.1f64 * (10.0 / 11.0)).sqrt() / (d * d);
        assert_relative_eq!(link.amplitude, amplitude, max_relative = 1e-13);
        assert_relative_eq!(
            link.phase_step,
            std::f64::consts::PI * 30.0 / d,
            max_relative = 1e-14
        );

        let mut h = [Complex64::default(); 3];
        ch.ris_uav_channel(ris, uav, &mut h).unwrap();
        for (m, hm) in h.iter().enumerate() {
            let want = Complex64::from_polar(amplitude, -(m as f64) * link.phase_step);
            assert_relative_eq!((hm - want).norm(), 0.0, epsilon = 1e-15 * amplitude);
        }
    }

    #[test]
    fn zero_range_is_floored() {
        let ch = Channel::paper();
        let p = Point3::new(10.0, 10.0, 1.0);
        let link = ch.ris_link(p, p).unwrap();
        assert_eq!(link.distance_m, 1.0);
        assert_eq!(link.direction_cosine, 0.0);
        assert!(link.amplitude.is_finite());
    }

    #[test]
    fn cascade_checks_lengths() {
        let a = [Complex64::new(1.0, 1.0); 3];
        let mut out = [Complex64::default(); 2];
        assert_eq!(
            cascade(&a, &a, &mut out),
            Err(ChannelError::BufferLength {
                name: "out",
                expected: 3,
                got: 2
            })
        );
        let mut out = [Complex64::default(); 3];
        cascade(&a, &a, &mut out).unwrap();
        // conj(1+j)(1+j) = |1+j|² = 2.
        assert!(out.iter().all(|&x| x == Complex64::new(2.0, 0.0)));
    }
}
