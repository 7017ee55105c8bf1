//! Rician fading on the RIS links: the scattered part of eqs. 4 and 6.
//!
//! Eqs. 4 and 6 write each RIS link as
//! `h = sqrt(ρ D^{-α}) (sqrt(K/(1+K)) h^LoS + sqrt(1/(1+K)) h^NLoS)` with
//! `h^NLoS` of i.i.d. `CN(0, 1)` entries. The paper's model (and
//! [`RisLink::amplitude`]) keeps only the LoS part; this module gives the
//! scattered part, so a caller can add it per slot:
//! `h[m] += scattered_amplitude · CN(0, 1)`. Each entry then has mean power
//! `ρ D^{-α}` and LoS-to-scattered power ratio `K`.
//!
//! ```
//! use ris_uav_channel::{Channel, Complex64, Point3, add_scattered};
//! use rand::SeedableRng;
//!
//! let channel = Channel::paper();
//! let ris = Point3::new(0.0, 0.0, 10.0);
//! let link = channel.ris_link(ris, Point3::new(30.0, 40.0, 0.0))?;
//! let mut h = vec![Complex64::default(); 8];
//! link.fill_channel(&mut h)?; // the LoS part
//! let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
//! add_scattered(channel.scattered_amplitude(&link), &mut rng, &mut h);
//! assert!(h.iter().all(|x| x.re.is_finite() && x.im.is_finite()));
//! # Ok::<(), ris_uav_channel::ChannelError>(())
//! ```

use num_complex::Complex64;
use rand::Rng;

use crate::{Channel, RisLink};

impl Channel {
    /// The scattered part's amplitude of a RIS link, `sqrt(ρ D^{-α} / (1 + K))`
    /// (eqs. 4, 6): the standard deviation of each complex entry it adds.
    ///
    /// ```
    /// use ris_uav_channel::{Channel, Point3};
    /// let channel = Channel::paper();
    /// let link = channel.ris_link(Point3::new(0.0, 0.0, 10.0), Point3::new(30.0, 40.0, 10.0))?;
    /// let scattered = channel.scattered_amplitude(&link);
    /// // LoS to scattered power is K = 10 dB, and together they carry ρ D^-α.
    /// assert!((link.amplitude.powi(2) / scattered.powi(2) - 10.0).abs() < 1e-12);
    /// let total = link.amplitude.powi(2) + scattered.powi(2);
    /// assert!((total / (0.1 * 50f64.powi(-4)) - 1.0).abs() < 1e-12);
    /// # Ok::<(), ris_uav_channel::ChannelError>(())
    /// ```
    #[must_use]
    pub fn scattered_amplitude(&self, link: &RisLink) -> f64 {
        let p = self.params();
        (self.rho() * link.distance_m.powf(-p.alpha) / (1.0 + p.rician_k())).sqrt()
    }
}

/// One `CN(0, 1)` draw (circularly symmetric, `E|z|² = 1`), from two uniform
/// `f64`s by the Box-Muller transform: `|z|² = −ln u₁` is exponential with
/// mean 1 and the phase `2π u₂` uniform.
///
/// ```
/// use ris_uav_channel::{standard_complex_normal, Complex64};
/// use rand::SeedableRng;
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
/// let z: Vec<Complex64> = (0..10_000).map(|_| standard_complex_normal(&mut rng)).collect();
/// let power = z.iter().map(|z| z.norm_sqr()).sum::<f64>() / 1e4;
/// let mean = z.iter().sum::<Complex64>() / 1e4;
/// assert!((power - 1.0).abs() < 0.05 && mean.norm() < 0.05); // E|z|² = 1, E z = 0
/// ```
pub fn standard_complex_normal<R: Rng + ?Sized>(rng: &mut R) -> Complex64 {
    // `1 − u` lies in (0, 1], so the logarithm is finite.
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random();
    Complex64::from_polar((-u1.ln()).sqrt(), std::f64::consts::TAU * u2)
}

/// Adds `amplitude · CN(0, 1)` to every entry of `h`, drawing two `f64`s per
/// entry from `rng` in order: the scattered part of a RIS link (eqs. 4, 6)
/// on top of its LoS part.
pub fn add_scattered<R: Rng + ?Sized>(amplitude: f64, rng: &mut R, h: &mut [Complex64]) {
    for x in h {
        *x += standard_complex_normal(rng) * amplitude;
    }
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    use super::*;
    use crate::{ChannelParams, Point3};

    /// 10 000 slots of one element of a RIS link: the mean is the LoS part,
    /// the mean power is `ρ D^{-α}`, and `K = |mean|² / variance` comes back
    /// within 5 %.
    #[test]
    fn scattered_part_has_the_power_and_k_of_eqs_4_and_6() {
        for k_db in [0.0, 10.0] {
            let channel = Channel::new(ChannelParams {
                rician_k_db: k_db,
                ..ChannelParams::paper()
            })
            .unwrap();
            let ris = Point3::new(0.0, 0.0, 10.0);
            let link = channel.ris_link(ris, Point3::new(25.0, -5.0, 0.0)).unwrap();
            let sigma = channel.scattered_amplitude(&link);
            let mut rng = ChaCha8Rng::seed_from_u64(42);
            let samples = 10_000;
            let mut los = vec![Complex64::default(); 4];
            link.fill_channel(&mut los).unwrap();
            let (mut sum, mut power) = (Complex64::default(), 0.0);
            let mut values = Vec::with_capacity(samples);
            for _ in 0..samples {
                let mut h = los.clone();
                add_scattered(sigma, &mut rng, &mut h);
                sum += h[2];
                power += h[2].norm_sqr();
                values.push(h[2]);
            }
            let mean = sum / samples as f64;
            let variance =
                values.iter().map(|v| (v - mean).norm_sqr()).sum::<f64>() / (samples - 1) as f64;
            let path_power = channel.rho() * link.distance_m.powf(-channel.params().alpha);
            let k = channel.params().rician_k();
            let mean_power = power / samples as f64;
            assert!(
                (mean_power / path_power - 1.0).abs() < 0.05,
                "K = {k_db} dB: mean power {mean_power} vs {path_power}"
            );
            let k_hat = mean.norm_sqr() / variance;
            assert!(
                (k_hat / k - 1.0).abs() < 0.05,
                "K = {k_db} dB: estimated {k_hat} vs {k}"
            );
            // The LoS part is the mean.
            assert!((mean - los[2]).norm() < 0.05 * los[2].norm().max(sigma));
        }
    }

    #[test]
    fn standard_complex_normal_has_unit_power_and_no_mean() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let n = 20_000;
        let draws: Vec<Complex64> = (0..n).map(|_| standard_complex_normal(&mut rng)).collect();
        let mean = draws.iter().sum::<Complex64>() / n as f64;
        let power = draws.iter().map(|z| z.norm_sqr()).sum::<f64>() / n as f64;
        assert!(mean.norm() < 0.03, "mean {mean}");
        assert!((power - 1.0).abs() < 0.03, "power {power}");
        // Real and imaginary parts carry half the power each.
        let re = draws.iter().map(|z| z.re * z.re).sum::<f64>() / n as f64;
        assert!((re - 0.5).abs() < 0.02, "real power {re}");
    }
}
