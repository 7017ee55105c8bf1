//! Model-level tests: a full SNR by hand, eq. 8 against eq. 9, physics invariants.

use std::f64::consts::{PI, TAU};

use approx::assert_relative_eq;
use num_complex::Complex64;
use proptest::prelude::*;
use ris_uav_channel::{
    Channel, ChannelParams, DirectHeight, LinkState, Point3, aligned_amplitude, aligned_phases,
    direct_gain_in_state,
};

/// One full SNR for M = 2 from first principles (paper preset), written out
/// without calling the crate's model functions.
#[test]
fn snr_by_hand_for_two_elements() {
    let ris = Point3::new(100.0, 0.0, 1.0);
    let uav = Point3::new(70.0, 40.0, 50.0);
    let dev = Point3::new(130.0, 0.0, 1.0);
    let theta = [0.3, 2.0];

    // Direct link, literal z_U: D̂ = sqrt(60² + 40²) = 72.111, D = sqrt(D̂² + 50²).
    let horizontal = (60.0f64 * 60.0 + 40.0 * 40.0).sqrt();
    let d = (horizontal * horizontal + 2500.0).sqrt();
    let elevation = (50.0 / horizontal).atan() * 180.0 / PI; // 34.736°
    let p_los = 1.0 / (1.0 + 11.95 * (-0.136 * (elevation - 11.95)).exp()); // 0.64982
    let h_d = p_los * d.powf(-3.0) + (1.0 - p_los) * 0.1 * d.powf(-3.0);

    // RIS links: ρ = 0.1 (−10 dB), K = 10, α = 4, 2π ζ/λ = π.
    let d_ru = (30.0f64 * 30.0 + 40.0 * 40.0 + 49.0 * 49.0).sqrt();
    let d_ri: f64 = 30.0;
    let phi_ru = 30.0 / d_ru;
    let phi_ri = -30.0 / d_ri;
    let k_frac = 10.0 / 11.0;
    let a_ru = (0.1 * d_ru.powi(-4) * k_frac).sqrt();
    let a_ri = (0.1 * d_ri.powi(-4) * k_frac).sqrt();
    let h_ru = [
        Complex64::new(a_ru, 0.0),
        Complex64::from_polar(a_ru, -PI * phi_ru),
    ];
    let h_ri = [
        Complex64::new(a_ri, 0.0),
        Complex64::from_polar(a_ri, -PI * phi_ri),
    ];
    // h_RU^H Θ h_Ri.
    let ris_part: Complex64 = (0..2)
        .map(|m| h_ru[m].conj() * Complex64::cis(theta[m]) * h_ri[m])
        .sum();
    // P = 20 dBm = 0.1 W, σ² = −110 dBm = 1e-14 W.
    let want = 0.1 * (h_d + ris_part).norm_sqr() / 1e-14;
    // The same value computed independently in Python (double precision).
    assert_relative_eq!(want, 11.098_192_926_570_324, max_relative = 1e-12);

    let ch = Channel::paper();
    let direct = ch.expected_direct_gain(uav, dev).unwrap();
    let a = ch.cascaded_coefficients(ris, uav, dev, 2).unwrap();
    assert_relative_eq!(direct, h_d, max_relative = 1e-14);
    assert_relative_eq!(
        ch.snr(direct, &a, &theta).unwrap(),
        want,
        max_relative = 1e-12
    );
    assert_relative_eq!(
        ch.snr_expanded(ris, uav, dev, &theta).unwrap(),
        want,
        max_relative = 1e-12
    );
}

fn point(max_z: f64) -> impl Strategy<Value = Point3> {
    (0.0..300.0, 0.0..300.0, 0.0..max_z).prop_map(|(x, y, z)| Point3::new(x, y, z))
}

fn channel(geometric: bool) -> Channel {
    Channel::new(ChannelParams {
        direct_height: if geometric {
            DirectHeight::HeightDifference
        } else {
            DirectHeight::UavAltitude
        },
        ..ChannelParams::paper()
    })
    .unwrap()
}

/// Eq. 9 with the sign the paper prints, `+(m−1)ζφ_Ri − (m−1)ζφ_RU`.
fn literal_eq9_snr(ch: &Channel, ris: Point3, uav: Point3, dev: Point3, theta: &[f64]) -> f64 {
    let p = ch.params();
    let direct = ch.expected_direct_gain(uav, dev).unwrap();
    let dist = |a: Point3, b: Point3| {
        ((a.x - b.x).powi(2) + (a.y - b.y).powi(2) + (a.z - b.z).powi(2))
            .sqrt()
            .max(1.0)
    };
    let (d_ri, d_ru) = (dist(ris, dev), dist(ris, uav));
    let (phi_ri, phi_ru) = ((ris.x - dev.x) / d_ri, (ris.x - uav.x) / d_ru);
    let coefficient = p.rho() * p.rician_los_fraction() / (d_ri * d_ri * d_ru * d_ru);
    let sum: Complex64 = theta
        .iter()
        .enumerate()
        .map(|(m, t)| Complex64::cis(t + PI * m as f64 * (phi_ri - phi_ru)))
        .sum();
    ch.snr_scale() * (direct + coefficient * sum).norm_sqr()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Eq. 8 (channel vectors, recurrence) equals eq. 9 (expanded, one
    /// exponential per element). The tolerance is relative to the largest SNR
    /// any phase vector can reach, `P(|h_d| + Σ|a_m|)²/σ²`: near-cancelling
    /// phase vectors make Γ itself tiny, and a relative error on Γ alone would
    /// then measure cancellation, not the model.
    #[test]
    fn eq8_equals_eq9(
        ris in point(5.0), uav in point(120.0), dev in point(5.0),
        geometric in any::<bool>(),
        theta in prop::collection::vec(0.0..TAU, 0..=200),
    ) {
        let ch = channel(geometric);
        let direct = ch.expected_direct_gain(uav, dev).unwrap();
        let a = ch.cascaded_coefficients(ris, uav, dev, theta.len()).unwrap();
        let eq8 = ch.snr(direct, &a, &theta).unwrap();
        let eq9 = ch.snr_expanded(ris, uav, dev, &theta).unwrap();
        let scale = ch.aligned_snr(direct, &a);
        prop_assert!((eq8 - eq9).abs() <= 1e-12 * scale, "eq8 {} eq9 {} scale {}", eq8, eq9, scale);

        // The printed sign is the mirror image: literal(θ) = eq. 8 at −θ.
        let minus: Vec<f64> = theta.iter().map(|t| -t).collect();
        let literal = literal_eq9_snr(&ch, ris, uav, dev, &theta);
        let mirrored = ch.snr(direct, &a, &minus).unwrap();
        prop_assert!((literal - mirrored).abs() <= 1e-12 * scale);
    }

    /// SNR ≥ 0; M = 0 leaves only the direct link; no phase vector (random
    /// continuous or 2-bit discrete) beats the aligned phases, which reach
    /// P(|h_d| + Σ|a_m|)²/σ².
    #[test]
    fn snr_invariants(
        ris in point(5.0), uav in point(120.0), dev in point(5.0),
        theta in prop::collection::vec(0.0..TAU, 1..=150),
        levels in prop::collection::vec(0u8..4, 150),
    ) {
        let ch = Channel::paper();
        let m = theta.len();
        let direct = ch.expected_direct_gain(uav, dev).unwrap();
        let a = ch.cascaded_coefficients(ris, uav, dev, m).unwrap();

        let random = ch.snr(direct, &a, &theta).unwrap();
        prop_assert!(random >= 0.0);

        let only_direct = ch.snr(direct, &[], &[]).unwrap();
        let by_hand_direct = ch.snr_scale() * direct * direct;
        prop_assert!((only_direct - by_hand_direct).abs() <= 1e-15 * by_hand_direct);
        let expanded_direct = ch.snr_expanded(ris, uav, dev, &[]).unwrap();
        prop_assert!((expanded_direct - only_direct).abs() <= 1e-13 * only_direct);

        let mut aligned = vec![0.0; m];
        aligned_phases(direct, &a, &mut aligned).unwrap();
        let best = ch.snr(direct, &a, &aligned).unwrap();
        let bound = ch.aligned_snr(direct, &a);
        let by_hand = ch.snr_scale() * (direct + a.iter().map(|x| x.norm()).sum::<f64>()).powi(2);
        prop_assert!((best - bound).abs() <= 1e-12 * bound);
        prop_assert!((bound - by_hand).abs() <= 1e-12 * bound);
        prop_assert!((aligned_amplitude(direct, &a) - by_hand.sqrt() / ch.snr_scale().sqrt()).abs() <= 1e-12 * aligned_amplitude(direct, &a));
        prop_assert!(random <= bound * (1.0 + 1e-12));
        let discrete: Vec<f64> = levels[..m].iter().map(|&q| f64::from(q) * TAU / 4.0).collect();
        prop_assert!(ch.snr(direct, &a, &discrete).unwrap() <= bound * (1.0 + 1e-12));
    }

    /// The channel vectors have the amplitude of eqs. 4, 6 on every entry
    /// (unit-modulus array response), so |a_m| is the same for all m.
    #[test]
    fn channel_vectors_have_constant_modulus(
        ris in point(5.0), end in point(120.0), m in 1usize..=400,
    ) {
        let ch = Channel::paper();
        let link = ch.ris_link(ris, end).unwrap();
        let mut h = vec![Complex64::default(); m];
        link.fill_channel(&mut h).unwrap();
        for x in &h {
            prop_assert!((x.norm() / link.amplitude - 1.0).abs() < 1e-13);
        }
        prop_assert!(link.direction_cosine.abs() <= 1.0);
    }

    /// Gains fall with distance: the expected direct gain (eq. 3), each state's
    /// gain (eq. 2), the LoS probability (eq. 1) and the RIS amplitude (eqs. 4, 6)
    /// strictly decrease as the device moves away along a ray.
    #[test]
    fn gains_fall_with_distance(
        uav in point(120.0), bearing in 0.0..TAU, d1 in 0.0..400.0, step in 0.5..200.0,
        geometric in any::<bool>(),
    ) {
        let ch = channel(geometric);
        let uav = Point3::new(uav.x, uav.y, uav.z + 10.0); // above the devices
        let at = |d: f64| Point3::new(uav.x + d * bearing.cos(), uav.y + d * bearing.sin(), 1.0);
        let (near, far) = (at(d1), at(d1 + step));
        prop_assert!(ch.expected_direct_gain(uav, far).unwrap() < ch.expected_direct_gain(uav, near).unwrap());
        prop_assert!(ch.los_probability(uav, far).unwrap() < ch.los_probability(uav, near).unwrap());
        let gn = ch.direct_geometry(uav, near).unwrap();
        let gf = ch.direct_geometry(uav, far).unwrap();
        for state in [LinkState::Los, LinkState::Nlos] {
            prop_assert!(
                direct_gain_in_state(gf.distance_m, state, 3.0, 0.1).unwrap()
                    < direct_gain_in_state(gn.distance_m, state, 3.0, 0.1).unwrap()
            );
        }
        let ris = Point3::new(uav.x, uav.y, 1.0);
        let ris_near = ch.ris_link(ris, Point3::new(near.x, near.y, 1.0 + 2.0)).unwrap();
        let ris_far = ch.ris_link(ris, Point3::new(far.x, far.y, 1.0 + 2.0)).unwrap();
        prop_assert!(ris_far.amplitude < ris_near.amplitude);
    }
}
