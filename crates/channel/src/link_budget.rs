//! The link budget: SNR and bits per slot against the horizontal UAV-device
//! distance, for the direct link alone, the RIS link alone with ideally aligned
//! phases, and both together. It shows which regime a parameter set puts the
//! system in (see [docs/parameters.md](https://github.com/ris-uav/ris-uav/blob/main/docs/parameters.md)).

use serde::{Deserialize, Serialize};

use crate::array::check_elements;
use crate::geometry::distance;
use crate::snr::aligned_amplitude;
use crate::units::linear_to_db;
use crate::{Channel, ChannelError, Point3};

/// Where the link budget places UAV, RIS and device.
///
/// The device sits at horizontal distance `d` from the UAV along the bearing
/// `bearing_rad` (from the +x axis), at height `device_height_m`, for each `d`
/// in `distances_m`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkBudgetSetup {
    /// UAV position, metres.
    pub uav: Point3,
    /// RIS position, metres.
    pub ris: Point3,
    /// Device height `z_i`, metres.
    pub device_height_m: f64,
    /// Direction from the UAV to the device, radians from the +x axis.
    pub bearing_rad: f64,
    /// Number of RIS elements `M`.
    pub elements: usize,
    /// Horizontal UAV-device distances to tabulate, metres.
    pub distances_m: Vec<f64>,
}

impl LinkBudgetSetup {
    /// The table of [docs/parameters.md](https://github.com/ris-uav/ris-uav/blob/main/docs/parameters.md): RIS at (150, 0, 1) (middle of the
    /// southern edge of the 300 m × 300 m area), UAV hovering right above it at
    /// 50 m, devices at 1 m height moving into the area (+y), `M = 100`,
    /// `d = 0, 10, ..., 300` m. With the UAV above the RIS this is the best case
    /// for the RIS link.
    ///
    /// ```
    /// use ris_uav_channel::LinkBudgetSetup;
    /// let setup = LinkBudgetSetup::paper_uav_above_ris();
    /// setup.validate()?;
    /// assert_eq!((setup.elements, setup.distances_m.len()), (100, 31));
    /// assert_eq!(setup.distances_m.last(), Some(&300.0));
    /// assert_eq!((setup.uav.x, setup.uav.y), (setup.ris.x, setup.ris.y)); // right above the RIS
    /// # Ok::<(), ris_uav_channel::ChannelError>(())
    /// ```
    #[must_use]
    pub fn paper_uav_above_ris() -> Self {
        Self {
            uav: Point3::new(150.0, 0.0, 50.0),
            ris: Point3::new(150.0, 0.0, 1.0),
            device_height_m: 1.0,
            bearing_rad: std::f64::consts::FRAC_PI_2,
            elements: 100,
            distances_m: (0..=30).map(|k| f64::from(k) * 10.0).collect(),
        }
    }

    /// Checks positions, height, bearing, distances (finite, ≥ 0) and `M`.
    ///
    /// ```
    /// use ris_uav_channel::{ChannelError, LinkBudgetSetup};
    /// let mut setup = LinkBudgetSetup::paper_uav_above_ris();
    /// setup.distances_m.push(-10.0);
    /// assert!(matches!(
    ///     setup.validate(),
    ///     Err(ChannelError::InvalidInput { name: "distances_m", .. })
    /// ));
    /// ```
    pub fn validate(&self) -> Result<(), ChannelError> {
        self.uav.checked("uav")?;
        self.ris.checked("ris")?;
        check_elements(self.elements)?;
        for (name, value) in [
            ("device_height_m", self.device_height_m),
            ("bearing_rad", self.bearing_rad),
        ] {
            if !value.is_finite() {
                return Err(ChannelError::InvalidInput {
                    name,
                    value,
                    reason: "must be finite",
                });
            }
        }
        if let Some(&d) = self
            .distances_m
            .iter()
            .find(|d| !(d.is_finite() && **d >= 0.0))
        {
            return Err(ChannelError::InvalidInput {
                name: "distances_m",
                value: d,
                reason: "must be finite and >= 0",
            });
        }
        Ok(())
    }
}

/// One row of the link budget. SNRs are linear and in dB (`-inf` dB when a
/// part contributes nothing, e.g. the RIS link with `M = 0`); bits per slot
/// are eq. 10.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LinkBudgetRow {
    /// Horizontal UAV-device distance `D̂`, metres.
    pub horizontal_distance_m: f64,
    /// RIS-device distance `D_Ri`, metres.
    pub ris_device_distance_m: f64,
    /// Direct link alone (expected gain, eq. 3), linear SNR.
    pub direct_snr: f64,
    /// Direct link alone, dB.
    pub direct_snr_db: f64,
    /// Direct link alone, bits per slot.
    pub direct_bits: f64,
    /// RIS link alone with ideally aligned phases, linear SNR.
    pub ris_snr: f64,
    /// RIS link alone, dB.
    pub ris_snr_db: f64,
    /// RIS link alone, bits per slot.
    pub ris_bits: f64,
    /// Direct and RIS links with ideally aligned phases, linear SNR.
    pub total_snr: f64,
    /// Both links, dB.
    pub total_snr_db: f64,
    /// Both links, bits per slot.
    pub total_bits: f64,
    /// Both links with independent uniformly random phases: the mean SNR
    /// `P (h_d² + Σ|a_m|²) / σ²`, linear.
    pub random_phase_snr: f64,
    /// Mean SNR with random phases, dB.
    pub random_phase_snr_db: f64,
    /// Bits per slot at the mean random-phase SNR (by Jensen's inequality an
    /// upper bound on the mean bits).
    pub random_phase_bits: f64,
}

/// Tabulates the link budget of `channel` for `setup` (one row per distance).
///
/// The direct gain is always the expected one (eq. 3), so the table is
/// deterministic; the RIS part uses the aligned continuous phases (the
/// single-device optimum of eq. 8).
///
/// ```
/// use ris_uav_channel::{link_budget, Channel, LinkBudgetSetup};
/// let setup = LinkBudgetSetup {
///     distances_m: vec![0.0, 100.0, 300.0],
///     ..LinkBudgetSetup::paper_uav_above_ris()
/// };
/// let rows = link_budget(&Channel::paper(), &setup)?;
/// for row in &rows {
///     // Aligned phases add the amplitudes: sqrt(Γ) = sqrt(Γ_direct) + sqrt(Γ_RIS).
///     let amplitude = row.direct_snr.sqrt() + row.ris_snr.sqrt();
///     assert!((row.total_snr - amplitude * amplitude).abs() <= 1e-12 * row.total_snr);
///     assert!(row.random_phase_snr <= row.total_snr);
///     assert!((row.total_bits - (1.0 + row.total_snr).log2()).abs() < 1e-12); // eq. 10, B τ = 1
/// }
/// assert!(rows[0].total_bits > rows[1].total_bits && rows[1].total_bits > rows[2].total_bits);
/// # Ok::<(), ris_uav_channel::ChannelError>(())
/// ```
pub fn link_budget(
    channel: &Channel,
    setup: &LinkBudgetSetup,
) -> Result<Vec<LinkBudgetRow>, ChannelError> {
    setup.validate()?;
    let (sin, cos) = setup.bearing_rad.sin_cos();
    setup
        .distances_m
        .iter()
        .map(|&d| {
            let device = Point3::new(
                setup.uav.x + d * cos,
                setup.uav.y + d * sin,
                setup.device_height_m,
            );
            let direct = channel.expected_direct_gain(setup.uav, device)?;
            let a = channel.cascaded_coefficients(setup.ris, setup.uav, device, setup.elements)?;
            let ris_amplitude = aligned_amplitude(0.0, &a);
            let direct_snr = channel.snr_scale() * (direct * direct);
            let ris_snr = channel.snr_scale() * (ris_amplitude * ris_amplitude);
            let total_snr = channel.aligned_snr(direct, &a);
            // E|h_d + Σ a_m e^{jθ_m}|² = h_d² + Σ|a_m|² for independent uniform θ_m.
            let random_phase_snr = channel.snr_scale()
                * (direct * direct + a.iter().map(|x| x.norm_sqr()).sum::<f64>());
            Ok(LinkBudgetRow {
                horizontal_distance_m: d,
                ris_device_distance_m: distance(setup.ris, device),
                direct_snr,
                direct_snr_db: linear_to_db(direct_snr),
                direct_bits: channel.bits_per_slot(direct_snr)?,
                ris_snr,
                ris_snr_db: linear_to_db(ris_snr),
                ris_bits: channel.bits_per_slot(ris_snr)?,
                total_snr,
                total_snr_db: linear_to_db(total_snr),
                total_bits: channel.bits_per_slot(total_snr)?,
                random_phase_snr,
                random_phase_snr_db: linear_to_db(random_phase_snr),
                random_phase_bits: channel.bits_per_slot(random_phase_snr)?,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_table_shape_and_regime() {
        let ch = Channel::paper();
        let rows = link_budget(&ch, &LinkBudgetSetup::paper_uav_above_ris()).unwrap();
        assert_eq!(rows.len(), 31);
        for r in &rows {
            assert!(r.total_snr >= r.direct_snr && r.total_snr >= r.ris_snr);
            assert!(r.random_phase_snr >= r.direct_snr && r.random_phase_snr <= r.total_snr);
            // Coherent sum: sqrt(total) = sqrt(direct) + sqrt(ris).
            let sum = r.direct_snr.sqrt() + r.ris_snr.sqrt();
            assert!((r.total_snr.sqrt() - sum).abs() <= 1e-12 * sum);
        }
        for w in rows.windows(2) {
            assert!(w[1].direct_snr < w[0].direct_snr);
            assert!(w[1].ris_snr <= w[0].ris_snr);
        }
        // The intended regime: a few bits within ~50-100 m, far less beyond.
        let at = |d: f64| rows.iter().find(|r| r.horizontal_distance_m == d).unwrap();
        assert!(at(50.0).direct_bits > 3.0);
        assert!(at(150.0).direct_bits < 0.5);
        assert!(at(50.0).total_bits > at(50.0).direct_bits + 1.0);
        // Random phases add little: M times less RIS power than aligned ones.
        assert!(at(50.0).random_phase_bits < at(50.0).direct_bits + 0.2);
    }

    #[test]
    fn no_elements_means_direct_only() {
        let ch = Channel::paper();
        let setup = LinkBudgetSetup {
            elements: 0,
            ..LinkBudgetSetup::paper_uav_above_ris()
        };
        for r in link_budget(&ch, &setup).unwrap() {
            assert_eq!(r.ris_snr, 0.0);
            assert_eq!(r.ris_snr_db, f64::NEG_INFINITY);
            assert_eq!(r.total_snr, r.direct_snr);
            assert_eq!(r.random_phase_snr, r.direct_snr);
        }
    }

    #[test]
    fn bad_setup_is_rejected() {
        let ch = Channel::paper();
        let mut setup = LinkBudgetSetup::paper_uav_above_ris();
        setup.distances_m.push(-5.0);
        assert!(matches!(
            link_budget(&ch, &setup),
            Err(ChannelError::InvalidInput {
                name: "distances_m",
                ..
            })
        ));
        let setup = LinkBudgetSetup {
            elements: crate::MAX_ELEMENTS + 1,
            ..LinkBudgetSetup::paper_uav_above_ris()
        };
        assert!(matches!(
            link_budget(&ch, &setup),
            Err(ChannelError::TooManyElements { .. })
        ));
    }
}
