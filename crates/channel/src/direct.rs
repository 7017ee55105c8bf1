//! The direct UAV-device link: LoS probability (eq. 1), gain per LoS/NLoS state
//! (eq. 2) and expected gain (eq. 3).

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::geometry::{elevation_angle_deg, horizontal_distance};
use crate::{Channel, ChannelError, DirectGainModel, DirectHeight, Point3};

/// State of the direct link, `S_{U→i}` (eq. 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LinkState {
    /// Line of sight.
    Los,
    /// No line of sight.
    Nlos,
}

/// Geometry of one direct link as the model sees it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DirectGeometry {
    /// Horizontal distance `D̂_{U→i}`, metres.
    pub horizontal_m: f64,
    /// Vertical separation (`z_U` or `z_U − z_i`, see [`DirectHeight`]), metres.
    pub vertical_m: f64,
    /// Distance `D_{U,i} = sqrt(D̂² + vertical²)`, floored at `min_distance_m`, metres.
    pub distance_m: f64,
    /// Elevation angle `θ_{U→i}` of eq. 1, degrees.
    pub elevation_deg: f64,
}

/// LoS probability of eq. 1, `1 / (1 + η1 exp(−η2 (θ − η1)))`, with `θ` in degrees.
///
/// Errors if `θ` is not finite or `η1`, `η2` are negative or not finite (those
/// would give values outside [0, 1]).
///
/// ```
/// use ris_uav_channel::los_probability;
/// // At θ = η1 the exponential is 1: P = 1 / (1 + η1).
/// let p = los_probability(11.95, 11.95, 0.136).unwrap();
/// assert!((p - 1.0 / 12.95).abs() < 1e-15);
/// ```
pub fn los_probability(elevation_deg: f64, eta_1: f64, eta_2: f64) -> Result<f64, ChannelError> {
    check_finite("elevation_deg", elevation_deg)?;
    for (name, value) in [("eta_1", eta_1), ("eta_2", eta_2)] {
        if !(value.is_finite() && value >= 0.0) {
            return Err(ChannelError::InvalidInput {
                name,
                value,
                reason: "must be finite and >= 0 for a probability in [0, 1]",
            });
        }
    }
    Ok(los_probability_unchecked(elevation_deg, eta_1, eta_2))
}

/// Direct-link gain in a given state (eq. 2): `D^{-β1}` in LoS, `β2 D^{-β1}` in NLoS.
///
/// Errors unless `distance_m` is finite and > 0, `β1` finite and `β2` finite.
///
/// ```
/// use ris_uav_channel::{direct_gain_in_state, LinkState};
/// // D = 100 m, β1 = 3: 100^-3 = 1e-6 in LoS, β2 = 0.1 times that in NLoS.
/// let los = direct_gain_in_state(100.0, LinkState::Los, 3.0, 0.1)?;
/// let nlos = direct_gain_in_state(100.0, LinkState::Nlos, 3.0, 0.1)?;
/// assert!((los / 1e-6 - 1.0).abs() < 1e-14);
/// assert_eq!(nlos, 0.1 * los);
/// assert!(direct_gain_in_state(0.0, LinkState::Los, 3.0, 0.1).is_err());
/// # Ok::<(), ris_uav_channel::ChannelError>(())
/// ```
pub fn direct_gain_in_state(
    distance_m: f64,
    state: LinkState,
    beta_1: f64,
    beta_2: f64,
) -> Result<f64, ChannelError> {
    check_distance(distance_m)?;
    check_finite("beta_1", beta_1)?;
    check_finite("beta_2", beta_2)?;
    let los = distance_m.powf(-beta_1);
    Ok(match state {
        LinkState::Los => los,
        LinkState::Nlos => beta_2 * los,
    })
}

/// Expected direct-link gain (eq. 3): `P_LoS D^{-β1} + (1 − P_LoS) β2 D^{-β1}`.
///
/// Errors unless `distance_m` is finite and > 0, `p_los` in [0, 1], and the
/// exponents finite.
///
/// ```
/// use ris_uav_channel::{direct_gain_in_state, expected_direct_gain, LinkState};
/// // The mean of eq. 2's two states, weighted by P_LoS = 0.25: 3.25e-7.
/// let mean = expected_direct_gain(100.0, 0.25, 3.0, 0.1)?;
/// let los = direct_gain_in_state(100.0, LinkState::Los, 3.0, 0.1)?;
/// let nlos = direct_gain_in_state(100.0, LinkState::Nlos, 3.0, 0.1)?;
/// assert!((mean - (0.25 * los + 0.75 * nlos)).abs() < 1e-21);
/// assert!(expected_direct_gain(100.0, 1.5, 3.0, 0.1).is_err());
/// # Ok::<(), ris_uav_channel::ChannelError>(())
/// ```
pub fn expected_direct_gain(
    distance_m: f64,
    p_los: f64,
    beta_1: f64,
    beta_2: f64,
) -> Result<f64, ChannelError> {
    check_distance(distance_m)?;
    if !(0.0..=1.0).contains(&p_los) {
        return Err(ChannelError::InvalidInput {
            name: "p_los",
            value: p_los,
            reason: "must lie in [0, 1]",
        });
    }
    check_finite("beta_1", beta_1)?;
    check_finite("beta_2", beta_2)?;
    Ok(expected_direct_gain_unchecked(
        distance_m, p_los, beta_1, beta_2,
    ))
}

pub(crate) fn los_probability_unchecked(elevation_deg: f64, eta_1: f64, eta_2: f64) -> f64 {
    1.0 / (1.0 + eta_1 * (-eta_2 * (elevation_deg - eta_1)).exp())
}

fn expected_direct_gain_unchecked(distance_m: f64, p_los: f64, beta_1: f64, beta_2: f64) -> f64 {
    let los = distance_m.powf(-beta_1);
    p_los * los + (1.0 - p_los) * beta_2 * los
}

fn check_finite(name: &'static str, value: f64) -> Result<(), ChannelError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(ChannelError::InvalidInput {
            name,
            value,
            reason: "must be finite",
        })
    }
}

fn check_distance(distance_m: f64) -> Result<(), ChannelError> {
    if distance_m.is_finite() && distance_m > 0.0 {
        Ok(())
    } else {
        Err(ChannelError::InvalidInput {
            name: "distance_m",
            value: distance_m,
            reason: "must be finite and > 0",
        })
    }
}

impl Channel {
    /// Geometry of the direct link between `uav` and `device`.
    ///
    /// ```
    /// use ris_uav_channel::{Channel, Point3};
    /// let (uav, device) = (Point3::new(0.0, 0.0, 50.0), Point3::new(50.0, 0.0, 1.0));
    /// let g = Channel::paper().direct_geometry(uav, device)?;
    /// // The paper's z_U, not z_U − z_i, is the vertical separation.
    /// assert_eq!((g.horizontal_m, g.vertical_m), (50.0, 50.0));
    /// assert!((g.distance_m - 50.0 * 2f64.sqrt()).abs() < 1e-12);
    /// assert!((g.elevation_deg - 45.0).abs() < 1e-12);
    /// # Ok::<(), ris_uav_channel::ChannelError>(())
    /// ```
    pub fn direct_geometry(
        &self,
        uav: Point3,
        device: Point3,
    ) -> Result<DirectGeometry, ChannelError> {
        let uav = uav.checked("uav")?;
        let device = device.checked("device")?;
        Ok(self.direct_geometry_unchecked(uav, device))
    }

    /// LoS probability of the `uav`-`device` link (eq. 1).
    ///
    /// ```
    /// use ris_uav_channel::{los_probability, Channel, Point3};
    /// let channel = Channel::paper();
    /// let (uav, device) = (Point3::new(0.0, 0.0, 50.0), Point3::new(50.0, 0.0, 1.0)); // θ = 45°
    /// let p = channel.los_probability(uav, device)?;
    /// let (eta_1, eta_2) = (channel.params().eta_1, channel.params().eta_2);
    /// assert!((p - los_probability(45.0, eta_1, eta_2)?).abs() < 1e-12);
    /// assert!((p - 0.882_266).abs() < 1e-6); // 1 / (1 + 11.95 exp(−0.136 · 33.05))
    /// # Ok::<(), ris_uav_channel::ChannelError>(())
    /// ```
    pub fn los_probability(&self, uav: Point3, device: Point3) -> Result<f64, ChannelError> {
        let g = self.direct_geometry(uav, device)?;
        Ok(self.los_probability_at(g.elevation_deg))
    }

    /// Expected direct gain of the `uav`-`device` link (eq. 3), the real
    /// amplitude `h_{U,i}` that enters eq. 8.
    ///
    /// ```
    /// use ris_uav_channel::{expected_direct_gain, Channel, Point3};
    /// let channel = Channel::paper();
    /// let (uav, device) = (Point3::new(0.0, 0.0, 50.0), Point3::new(50.0, 0.0, 1.0));
    /// let h = channel.expected_direct_gain(uav, device)?;
    /// let (p, p_los) = (channel.params(), channel.los_probability(uav, device)?);
    /// let want = expected_direct_gain(50.0 * 2f64.sqrt(), p_los, p.beta_1, p.beta_2)?;
    /// assert!((h - want).abs() <= 1e-12 * want);
    /// assert!((h - 2.528_73e-6).abs() < 1e-10); // D^-3 (P + 0.1 (1 − P)), D = 70.71 m
    /// # Ok::<(), ris_uav_channel::ChannelError>(())
    /// ```
    pub fn expected_direct_gain(&self, uav: Point3, device: Point3) -> Result<f64, ChannelError> {
        let g = self.direct_geometry(uav, device)?;
        Ok(self.expected_gain_at(&g))
    }

    /// Direct gain with a LoS/NLoS state drawn from `rng` (eq. 2): LoS with the
    /// probability of eq. 1. Draws exactly one `f64` from `rng`.
    ///
    /// ```
    /// use ris_uav_channel::{direct_gain_in_state, Channel, LinkState, Point3};
    /// use rand::SeedableRng;
    /// let channel = Channel::paper();
    /// let p = channel.params();
    /// // θ = 45°: P_LoS = 0.882.
    /// let (uav, device) = (Point3::new(0.0, 0.0, 50.0), Point3::new(50.0, 0.0, 1.0));
    /// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    /// let (gain, state) = channel.sampled_direct_gain(uav, device, &mut rng)?;
    /// let d = channel.direct_geometry(uav, device)?.distance_m;
    /// assert_eq!(gain, direct_gain_in_state(d, state, p.beta_1, p.beta_2)?); // eq. 2
    /// let draws = (0..10_000).map(|_| channel.sampled_direct_gain(uav, device, &mut rng));
    /// let los = draws.filter(|g| matches!(g, Ok((_, LinkState::Los)))).count();
    /// assert!((los as f64 / 1e4 - 0.882).abs() < 0.02);
    /// # Ok::<(), ris_uav_channel::ChannelError>(())
    /// ```
    pub fn sampled_direct_gain<R: Rng + ?Sized>(
        &self,
        uav: Point3,
        device: Point3,
        rng: &mut R,
    ) -> Result<(f64, LinkState), ChannelError> {
        let g = self.direct_geometry(uav, device)?;
        Ok(self.sampled_gain_at(&g, rng))
    }

    /// Direct gain as the parameters choose ([`DirectGainModel`]): eq. 3
    /// (draws nothing from `rng`) or eq. 2 (draws one `f64`).
    ///
    /// ```
    /// use ris_uav_channel::{Channel, ChannelParams, DirectGainModel, Point3};
    /// use rand::SeedableRng;
    /// use rand_chacha::ChaCha8Rng;
    /// let (uav, device) = (Point3::new(0.0, 0.0, 50.0), Point3::new(50.0, 0.0, 1.0));
    /// let (channel, mut rng) = (Channel::paper(), ChaCha8Rng::seed_from_u64(3)); // eq. 3
    /// let gain = channel.direct_gain(uav, device, &mut rng)?;
    /// assert_eq!(gain, channel.expected_direct_gain(uav, device)?);
    /// assert_eq!(rng, ChaCha8Rng::seed_from_u64(3)); // nothing drawn
    /// let sampled = Channel::new(ChannelParams {
    ///     direct_gain: DirectGainModel::Sampled, // eq. 2
    ///     ..ChannelParams::paper()
    /// })?;
    /// let gain = sampled.direct_gain(uav, device, &mut rng.clone())?;
    /// assert_eq!(gain, sampled.sampled_direct_gain(uav, device, &mut rng)?.0);
    /// # Ok::<(), ris_uav_channel::ChannelError>(())
    /// ```
    pub fn direct_gain<R: Rng + ?Sized>(
        &self,
        uav: Point3,
        device: Point3,
        rng: &mut R,
    ) -> Result<f64, ChannelError> {
        let g = self.direct_geometry(uav, device)?;
        Ok(self.direct_gain_at(&g, rng))
    }

    pub(crate) fn direct_geometry_unchecked(&self, uav: Point3, device: Point3) -> DirectGeometry {
        let horizontal_m = horizontal_distance(uav, device);
        let vertical_m = match self.params().direct_height {
            DirectHeight::UavAltitude => uav.z,
            DirectHeight::HeightDifference => uav.z - device.z,
        };
        DirectGeometry {
            horizontal_m,
            vertical_m,
            distance_m: self
                .floor_distance((horizontal_m * horizontal_m + vertical_m * vertical_m).sqrt()),
            elevation_deg: elevation_angle_deg(vertical_m, horizontal_m),
        }
    }

    pub(crate) fn los_probability_at(&self, elevation_deg: f64) -> f64 {
        let p = self.params();
        los_probability_unchecked(elevation_deg, p.eta_1, p.eta_2)
    }

    pub(crate) fn expected_gain_at(&self, g: &DirectGeometry) -> f64 {
        let p = self.params();
        let p_los = self.los_probability_at(g.elevation_deg);
        expected_direct_gain_unchecked(g.distance_m, p_los, p.beta_1, p.beta_2)
    }

    fn sampled_gain_at<R: Rng + ?Sized>(
        &self,
        g: &DirectGeometry,
        rng: &mut R,
    ) -> (f64, LinkState) {
        let p = self.params();
        let p_los = self.los_probability_at(g.elevation_deg);
        let state = if rng.random::<f64>() < p_los {
            LinkState::Los
        } else {
            LinkState::Nlos
        };
        let los = g.distance_m.powf(-p.beta_1);
        let gain = match state {
            LinkState::Los => los,
            LinkState::Nlos => p.beta_2 * los,
        };
        (gain, state)
    }

    pub(crate) fn direct_gain_at<R: Rng + ?Sized>(&self, g: &DirectGeometry, rng: &mut R) -> f64 {
        match self.params().direct_gain {
            DirectGainModel::Expected => self.expected_gain_at(g),
            DirectGainModel::Sampled => self.sampled_gain_at(g, rng).0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ChannelParams;
    use approx::assert_relative_eq;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    const ETA_1: f64 = 11.95;
    const ETA_2: f64 = 0.136;

    #[test]
    fn los_probability_by_hand() {
        // θ = 90° (UAV overhead): exp(−0.136 · 78.05) = exp(−10.6148) = 2.45514e-5,
        // P = 1 / (1 + 11.95 · 2.45514e-5) = 1 / 1.000293389 = 0.99970671.
        let p90 = los_probability(90.0, ETA_1, ETA_2).unwrap();
        assert_relative_eq!(p90, 0.999_706_71, max_relative = 1e-8);
        // θ = 45°: exp(−0.136 · 33.05) = exp(−4.4948) = 0.0111669,
        // P = 1 / (1 + 11.95 · 0.0111669) = 1 / 1.133444 = 0.882266.
        let p45 = los_probability(45.0, ETA_1, ETA_2).unwrap();
        assert_relative_eq!(p45, 0.882_266, max_relative = 1e-6);
        // θ = 0°: exp(0.136 · 11.95) = exp(1.6252) = 5.07943,
        // P = 1 / (1 + 11.95 · 5.07943) = 1 / 61.6992 = 0.0162077.
        let p0 = los_probability(0.0, ETA_1, ETA_2).unwrap();
        assert_relative_eq!(p0, 0.016_207_7, max_relative = 1e-5);
        // θ = η1: P = 1 / (1 + η1) exactly.
        let pe = los_probability(ETA_1, ETA_1, ETA_2).unwrap();
        assert_eq!(pe, 1.0 / (1.0 + ETA_1));
    }

    #[test]
    fn bad_eta_is_rejected() {
        assert!(matches!(
            los_probability(30.0, -1.0, ETA_2),
            Err(ChannelError::InvalidInput { name: "eta_1", .. })
        ));
        assert!(matches!(
            los_probability(f64::NAN, ETA_1, ETA_2),
            Err(ChannelError::InvalidInput {
                name: "elevation_deg",
                ..
            })
        ));
    }

    #[test]
    fn direct_gain_by_hand() {
        // D = 100 m, β1 = 3: 100^-3 = 1e-6; NLoS with β2 = 0.1: 1e-7.
        let los = direct_gain_in_state(100.0, LinkState::Los, 3.0, 0.1).unwrap();
        let nlos = direct_gain_in_state(100.0, LinkState::Nlos, 3.0, 0.1).unwrap();
        assert_relative_eq!(los, 1e-6, max_relative = 1e-14);
        assert_relative_eq!(nlos, 1e-7, max_relative = 1e-14);
        // Expected with P_LoS = 0.25: 0.25e-6 + 0.75e-7 = 3.25e-7.
        let mean = expected_direct_gain(100.0, 0.25, 3.0, 0.1).unwrap();
        assert_relative_eq!(mean, 3.25e-7, max_relative = 1e-14);
    }

    #[test]
    fn channel_direct_gain_by_hand() {
        // Paper preset (literal z_U): UAV at (0,0,50), device at (50,0,1):
        // D̂ = 50, D = sqrt(2)·50 = 70.7107, θ = 45°, P_LoS = 0.882266 (above),
        // h = D^-3 (P + 0.1 (1 − P)) = 2.82843e-6 · 0.894040 = 2.52873e-6.
        let ch = Channel::paper();
        let uav = Point3::new(0.0, 0.0, 50.0);
        let dev = Point3::new(50.0, 0.0, 1.0);
        let d = 50.0 * 2f64.sqrt();
        let p = 0.882_266;
        let want = d.powi(-3) * (p + 0.1 * (1.0 - p));
        assert_relative_eq!(
            ch.expected_direct_gain(uav, dev).unwrap(),
            want,
            max_relative = 1e-6
        );
        assert_relative_eq!(want, 2.528_73e-6, max_relative = 1e-5);
    }

    #[test]
    fn height_convention_changes_geometry() {
        let uav = Point3::new(0.0, 0.0, 50.0);
        let dev = Point3::new(49.0, 0.0, 1.0);
        let literal = Channel::paper().direct_geometry(uav, dev).unwrap();
        assert_eq!(literal.vertical_m, 50.0);
        let geometric = Channel::new(ChannelParams {
            direct_height: DirectHeight::HeightDifference,
            ..ChannelParams::paper()
        })
        .unwrap()
        .direct_geometry(uav, dev)
        .unwrap();
        assert_eq!(geometric.vertical_m, 49.0);
        assert_relative_eq!(geometric.elevation_deg, 45.0, max_relative = 1e-14);
        assert_relative_eq!(
            geometric.distance_m,
            49.0 * 2f64.sqrt(),
            max_relative = 1e-15
        );
    }

    #[test]
    fn sampled_state_frequency_matches_eq1_and_is_seeded() {
        let ch = Channel::paper();
        let uav = Point3::new(0.0, 0.0, 50.0);
        let dev = Point3::new(100.0, 0.0, 1.0);
        let p = ch.los_probability(uav, dev).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let n = 20_000;
        let los = (0..n)
            .filter(|_| ch.sampled_direct_gain(uav, dev, &mut rng).unwrap().1 == LinkState::Los)
            .count();
        let freq = los as f64 / n as f64;
        // 4.5 standard deviations of a binomial proportion.
        let sd = (p * (1.0 - p) / n as f64).sqrt();
        assert!((freq - p).abs() < 4.5 * sd, "freq {freq} vs p {p}");

        let draw = |seed| {
            let mut r = ChaCha8Rng::seed_from_u64(seed);
            (0..10)
                .map(|_| ch.sampled_direct_gain(uav, dev, &mut r).unwrap().0)
                .collect::<Vec<_>>()
        };
        assert_eq!(draw(3), draw(3));
        // Mean of the sampled gain is the expected gain (eq. 3 = E[eq. 2]).
        let mean: f64 = (0..n)
            .map(|_| ch.sampled_direct_gain(uav, dev, &mut rng).unwrap().0)
            .sum::<f64>()
            / n as f64;
        let want = ch.expected_direct_gain(uav, dev).unwrap();
        assert_relative_eq!(mean, want, max_relative = 0.03);
    }

    #[test]
    fn bad_distances_are_rejected() {
        for d in [-1.0, 0.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                direct_gain_in_state(d, LinkState::Los, 3.0, 0.1),
                Err(ChannelError::InvalidInput {
                    name: "distance_m",
                    ..
                })
            ));
        }
        assert!(matches!(
            expected_direct_gain(10.0, 1.5, 3.0, 0.1),
            Err(ChannelError::InvalidInput { name: "p_los", .. })
        ));
        let bad = Point3::new(0.0, f64::INFINITY, 0.0);
        assert!(
            Channel::paper()
                .expected_direct_gain(bad, Point3::default())
                .is_err()
        );
    }
}
