//! The channel crate's coefficients through the phase crate's solvers: independent
//! implementations must agree on real geometry.

use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use ris_uav_channel::{Channel, ChannelBatch, Complex64, DeviceRisChannels, Point3};
use ris_uav_phase::{Bcd, Codebook, ExactSingleUser, Exhaustive, ProblemRef, Solver};

/// Direct gains and cascaded coefficients of `devices` seen from `uav`.
fn coefficients(uav: Point3, devices: &[Point3], m: usize) -> (Vec<Complex64>, Vec<Complex64>) {
    let channel = Channel::paper();
    let ris = Point3::new(150.0, 0.0, 1.0);
    let cache = DeviceRisChannels::new(&channel, ris, devices, m).unwrap();
    let mut batch = ChannelBatch::new(m).unwrap();
    let k = devices.len();
    let (mut direct, mut cascaded) = (
        vec![Complex64::default(); k],
        vec![Complex64::default(); k * m],
    );
    let all: Vec<usize> = (0..k).collect();
    batch
        .fill(
            &cache,
            uav,
            &all,
            &mut ChaCha8Rng::seed_from_u64(0),
            &mut direct,
            &mut cascaded,
        )
        .unwrap();
    (direct, cascaded)
}

fn point(x: f64, y: f64, z: f64) -> Point3 {
    Point3::new(x, y, z)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// The phase objective of BCD's answer equals eq. 8's SNR computed by the
    /// channel crate at the same phases, and for one device the exact optimum
    /// equals exhaustive search and bounds BCD.
    #[test]
    fn solvers_agree_with_eq_8_on_real_geometry(
        ux in 0.0..300.0f64, uy in 0.0..300.0f64,
        dx in 0.0..300.0f64, dy in 0.0..300.0f64,
        ex in 0.0..300.0f64, ey in 0.0..300.0f64,
        b in 1u32..=3,
    ) {
        let m = 8;
        let uav = point(ux, uy, 50.0);
        let devices = [point(dx, dy, 1.0), point(ex, ey, 1.0)];
        let (direct, cascaded) = coefficients(uav, &devices, m);
        let channel = Channel::paper();
        let scale = [channel.snr_scale(); 2];
        let codebook = Codebook::new(b).unwrap();
        let problem = ProblemRef::new(&direct, &cascaded, &scale).unwrap();
        let bcd = Bcd::default().solve(&problem, &codebook).unwrap();
        let q = f64::from(1u32 << b);
        let theta: Vec<f64> = bcd.indices.iter().map(|&i| 2.0 * std::f64::consts::PI * i as f64 / q).collect();
        let by_eq8: f64 = (0..2)
            .map(|k| (1.0 + channel.snr(direct[k].re, &cascaded[k * m..(k + 1) * m], &theta).unwrap()).log2())
            .sum();
        prop_assert!((bcd.stats.objective - by_eq8).abs() <= 1e-9 * by_eq8.max(1e-12));

        let one = ProblemRef::new(&direct[..1], &cascaded[..m], &scale[..1]).unwrap();
        let exact = ExactSingleUser::new().solve(&one, &codebook).unwrap();
        let brute = Exhaustive::default().solve(&one, &codebook).unwrap();
        let bcd_one = Bcd::default().solve(&one, &codebook).unwrap();
        let tol = 1e-9 * brute.stats.objective.max(1e-12);
        prop_assert!((exact.stats.objective - brute.stats.objective).abs() <= tol);
        prop_assert!(bcd_one.stats.objective <= exact.stats.objective + tol);
    }
}

/// More RIS elements never reduce the best a single device can get at a fixed
/// position: the optimum over M + 1 elements contains the M-element optimum
/// (the codebook holds both `w` and `-w`, and `|S + a w|² + |S - a w|² = 2|S|² + 2|a|²`,
/// so one of them keeps `|S + a w| >= |S|`).
#[test]
fn more_elements_never_hurt_the_exact_optimum() {
    let uav = point(150.0, 20.0, 50.0);
    let device = [point(120.0, 60.0, 1.0)];
    let codebook = Codebook::new(2).unwrap();
    let scale = [Channel::paper().snr_scale()];
    let mut last = 0.0;
    for m in [0, 1, 2, 4, 8, 16, 32, 64, 100] {
        let (direct, cascaded) = coefficients(uav, &device, m);
        let problem = ProblemRef::new(&direct, &cascaded, &scale).unwrap();
        let best = ExactSingleUser::new()
            .solve(&problem, &codebook)
            .unwrap()
            .stats
            .objective;
        assert!(best >= last - 1e-12, "M = {m}: {best} < {last}");
        last = best;
    }
}
