//! Solve times of the phase optimisers on random complex-Gaussian instances
//! (the paper-scale sizes: BCD M = 100, b = 2, K = 3; exact single-user
//! M = 100, b = 2; exhaustive M = 10, b = 2, K = 3).

use criterion::{Criterion, black_box, criterion_main};
use num_complex::Complex64;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use ris_uav_phase::{Bcd, Codebook, ExactSingleUser, Exhaustive, ProblemRef, Solver};

/// `K` devices, `M` elements, CN(0, 1) cascaded terms, direct terms
/// CN(0, M) (comparable to a random-phase RIS sum), SNR scale 10 / M.
fn instance(
    rng: &mut ChaCha8Rng,
    devices: usize,
    elements: usize,
) -> (Vec<Complex64>, Vec<Complex64>, Vec<f64>) {
    let mut cn = |variance: f64| {
        let sd = (variance / 2.0).sqrt();
        Complex64::new(
            sd * rng.sample::<f64, _>(StandardNormal),
            sd * rng.sample::<f64, _>(StandardNormal),
        )
    };
    let direct = (0..devices).map(|_| cn(elements as f64)).collect();
    let cascaded = (0..devices * elements).map(|_| cn(1.0)).collect();
    (direct, cascaded, vec![10.0 / elements as f64; devices])
}

fn solvers(c: &mut Criterion) {
    eprintln!("BCD kernel: {}", ris_uav_phase::simd_kernel());
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    let codebook = Codebook::new(2).expect("2 bits is valid");

    // A pool of instances, cycled, so the median is not one lucky instance.
    let pool: Vec<_> = (0..64).map(|_| instance(&mut rng, 3, 100)).collect();
    let mut bcd = Bcd::default();
    let mut indices = vec![0; 100];
    let mut i = 0;
    c.bench_function("bcd_m100_b2_k3", |b| {
        b.iter(|| {
            let (d, a, s) = &pool[i % pool.len()];
            i += 1;
            let problem = ProblemRef::new(d, a, s).expect("valid instance");
            black_box(
                bcd.solve_into(&problem, &codebook, &mut indices)
                    .expect("solves"),
            )
        })
    });

    let pool: Vec<_> = (0..64).map(|_| instance(&mut rng, 1, 100)).collect();
    let mut exact = ExactSingleUser::new();
    let mut i = 0;
    c.bench_function("exact_single_user_m100_b2", |b| {
        b.iter(|| {
            let (d, a, s) = &pool[i % pool.len()];
            i += 1;
            let problem = ProblemRef::new(d, a, s).expect("valid instance");
            black_box(
                exact
                    .solve_into(&problem, &codebook, &mut indices)
                    .expect("solves"),
            )
        })
    });

    let (d, a, s) = instance(&mut rng, 3, 10);
    let problem = ProblemRef::new(&d, &a, &s).expect("valid instance");
    let mut exhaustive = Exhaustive::default();
    let mut indices = vec![0; 10];
    let mut group = c.benchmark_group("exhaustive");
    group.sample_size(10);
    group.bench_function("exhaustive_m10_b2_k3", |b| {
        b.iter(|| {
            black_box(
                exhaustive
                    .solve_into(&problem, &codebook, &mut indices)
                    .expect("solves"),
            )
        })
    });
    group.finish();
}

/// `criterion_group!` expands to an undocumented function.
#[allow(missing_docs)]
mod group {
    criterion::criterion_group!(benches, super::solvers);
}
criterion_main!(group::benches);
