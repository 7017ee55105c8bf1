//! Cross-checks between independent solvers, and the invariants every
//! solver must keep.

use approx::assert_relative_eq;
use num_complex::Complex64;
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use ris_uav_phase::{
    AlignTo, Bcd, BcdConfig, BcdInit, Codebook, ExactSingleUser, Exhaustive, ExhaustiveConfig,
    PhaseError, ProblemRef, QuantisedAlignment, RandomPhases, SolveStats, Solver,
};

/// A random instance: CN(0, 1) cascaded terms, direct terms CN(0, M) or zero,
/// SNR scales log-uniform over two decades around 10 / M.
struct Instance {
    direct: Vec<Complex64>,
    cascaded: Vec<Complex64>,
    snr: Vec<f64>,
}

impl Instance {
    fn random(seed: u64, devices: usize, elements: usize, with_direct: bool) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let cn = |rng: &mut ChaCha8Rng, variance: f64| {
            let sd = (variance / 2.0).sqrt();
            Complex64::new(
                sd * rng.sample::<f64, _>(StandardNormal),
                sd * rng.sample::<f64, _>(StandardNormal),
            )
        };
        let direct = (0..devices)
            .map(|_| {
                let h = cn(&mut rng, elements.max(1) as f64);
                if with_direct {
                    h
                } else {
                    Complex64::new(0.0, 0.0)
                }
            })
            .collect();
        let cascaded = (0..devices * elements).map(|_| cn(&mut rng, 1.0)).collect();
        let snr = (0..devices)
            .map(|_| 10.0 / elements.max(1) as f64 * 10f64.powf(rng.random_range(-1.0..1.0)))
            .collect();
        Self {
            direct,
            cascaded,
            snr,
        }
    }

    fn view(&self) -> ProblemRef<'_> {
        ProblemRef::new(&self.direct, &self.cascaded, &self.snr).unwrap()
    }
}

/// Checks what every solve must satisfy: indices in the codebook and the
/// reported objective equal to the from-scratch one.
fn check_solution(
    problem: &ProblemRef<'_>,
    codebook: &Codebook,
    indices: &[usize],
    stats: &SolveStats,
) {
    assert!(indices.iter().all(|&q| codebook.contains(q)), "{indices:?}");
    let fresh = problem.objective(codebook, indices).unwrap();
    assert_relative_eq!(stats.objective, fresh, max_relative = 1e-9);
}

fn solve(
    solver: &mut impl Solver,
    problem: &ProblemRef<'_>,
    codebook: &Codebook,
) -> (Vec<usize>, SolveStats) {
    let sol = solver.solve(problem, codebook).unwrap();
    check_solution(problem, codebook, &sol.indices, &sol.stats);
    (sol.indices, sol.stats)
}

/// Brute force by from-scratch objective: an implementation independent of
/// the Gray-code search.
fn brute_force(problem: &ProblemRef<'_>, codebook: &Codebook) -> f64 {
    let m = problem.elements();
    let q = codebook.levels();
    let mut indices = vec![0; m];
    let mut best = f64::NEG_INFINITY;
    for code in 0..q.pow(m as u32) {
        let mut rest = code;
        for idx in indices.iter_mut() {
            *idx = rest % q;
            rest /= q;
        }
        best = best.max(problem.objective(codebook, &indices).unwrap());
    }
    best
}

fn bcd(init: BcdInit) -> Bcd {
    Bcd::new(BcdConfig {
        init,
        ..BcdConfig::default()
    })
    .unwrap()
}

const INITS: [BcdInit; 3] = [
    BcdInit::Zeros,
    BcdInit::Align(AlignTo::Strongest),
    BcdInit::Align(AlignTo::Device(0)),
];

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn exhaustive_equals_exact_single_user(seed in any::<u64>(), bits in 1u32..=3, m in 0usize..=8, with_direct in any::<bool>()) {
        let m = m.min(16 / bits as usize);
        let inst = Instance::random(seed, 1, m, with_direct);
        let p = inst.view();
        let cb = Codebook::new(bits).unwrap();
        let (_, exhaustive) = solve(&mut Exhaustive::default(), &p, &cb);
        let (_, exact) = solve(&mut ExactSingleUser::new(), &p, &cb);
        prop_assert!((exhaustive.objective - exact.objective).abs() <= 1e-9 * exhaustive.objective.max(1e-300),
            "exhaustive {} exact {}", exhaustive.objective, exact.objective);
        prop_assert_eq!(exhaustive.evaluations, (cb.levels() as u64).pow(m as u32));
    }

    #[test]
    fn exhaustive_is_an_upper_bound_on_every_solver(seed in any::<u64>(), devices in 1usize..=4, m in 1usize..=6, bits in 1u32..=2, with_direct in any::<bool>()) {
        let inst = Instance::random(seed, devices, m, with_direct);
        let p = inst.view();
        let cb = Codebook::new(bits).unwrap();
        let (_, best) = solve(&mut Exhaustive::default(), &p, &cb);
        let slack = 1e-9 * best.objective;
        for init in INITS {
            let (_, s) = solve(&mut bcd(init), &p, &cb);
            prop_assert!(s.objective <= best.objective + slack);
            prop_assert!(s.converged);
        }
        let (_, s) = solve(&mut QuantisedAlignment::default(), &p, &cb);
        prop_assert!(s.objective <= best.objective + slack);
        let (_, s) = solve(&mut RandomPhases::new(ChaCha8Rng::seed_from_u64(seed)), &p, &cb);
        prop_assert!(s.objective <= best.objective + slack);
    }

    #[test]
    fn bcd_is_monotone_and_ends_at_a_one_flip_optimum(seed in any::<u64>(), devices in 1usize..=4, m in 1usize..=40, bits in 1u32..=4, with_direct in any::<bool>(), init in 0usize..3) {
        let inst = Instance::random(seed, devices, m, with_direct);
        let p = inst.view();
        let cb = Codebook::new(bits).unwrap();
        let init = INITS[init];
        let (indices, full) = solve(&mut bcd(init), &p, &cb);
        prop_assert!(full.converged);
        // The state after s sweeps is what a run capped at s sweeps returns;
        // sweep 0 is the starting point.
        let start_obj = match init {
            BcdInit::Align(target) => QuantisedAlignment::new(target).solve(&p, &cb).unwrap().stats.objective,
            _ => p.objective(&cb, &vec![0; m]).unwrap(),
        };
        let mut previous = start_obj;
        for cap in 1..=full.sweeps {
            let mut capped = Bcd::new(BcdConfig { init, max_sweeps: cap, ..BcdConfig::default() }).unwrap();
            let (_, s) = solve(&mut capped, &p, &cb);
            prop_assert!(s.objective >= previous - 1e-12, "sweep {} fell from {} to {}", cap, previous, s.objective);
            prop_assert_eq!(s.converged, cap == full.sweeps);
            previous = s.objective;
        }
        prop_assert_eq!(previous, full.objective);
        // No single-element change improves the objective.
        let mut probe = indices.clone();
        for e in 0..m {
            for q in 0..cb.levels() {
                probe[e] = q;
                let f = p.objective(&cb, &probe).unwrap();
                prop_assert!(f <= full.objective + 1e-9, "element {} level {}: {} > {}", e, q, f, full.objective);
            }
            probe[e] = indices[e];
        }
    }

    #[test]
    fn quantised_alignment_is_within_the_quantisation_bound(seed in any::<u64>(), m in 0usize..=200, bits in 1u32..=8, with_direct in any::<bool>()) {
        let inst = Instance::random(seed, 1, m, with_direct);
        let p = inst.view();
        let cb = Codebook::new(bits).unwrap();
        let (indices, _) = solve(&mut QuantisedAlignment::default(), &p, &cb);
        let achieved = p.direct()[0] + inst.cascaded.iter().zip(&indices).map(|(a, &q)| a * cb.weights()[q]).sum::<Complex64>();
        let continuous = p.direct()[0].norm() + inst.cascaded.iter().map(|a| a.norm()).sum::<f64>();
        let bound = (std::f64::consts::PI / cb.levels() as f64).cos() * continuous;
        prop_assert!(achieved.norm() >= bound * (1.0 - 1e-12), "{} < {}", achieved.norm(), bound);
        prop_assert!(achieved.norm() <= continuous * (1.0 + 1e-12));
    }

    #[test]
    fn exhaustive_matches_independent_brute_force(seed in any::<u64>(), devices in 1usize..=3, m in 0usize..=4, bits in 1u32..=2, huge_snr in any::<bool>()) {
        let mut inst = Instance::random(seed, devices, m, true);
        if huge_snr {
            // Products of gains overflow: the log-sum comparison path runs.
            inst.snr.iter_mut().for_each(|s| *s = 1e250);
        }
        let p = inst.view();
        let cb = Codebook::new(bits).unwrap();
        let (_, s) = solve(&mut Exhaustive::default(), &p, &cb);
        let truth = brute_force(&p, &cb);
        prop_assert!((s.objective - truth).abs() <= 1e-9 * truth.abs());
        let (_, b) = solve(&mut bcd(BcdInit::default()), &p, &cb);
        prop_assert!(b.objective <= truth * (1.0 + 1e-9));
    }
}

#[test]
fn exact_dominates_bcd_at_m100() {
    for bits in 1..=3 {
        let cb = Codebook::new(bits).unwrap();
        for seed in 0..30 {
            for with_direct in [false, true] {
                let inst = Instance::random(seed, 1, 100, with_direct);
                let p = inst.view();
                let (_, exact) = solve(&mut ExactSingleUser::new(), &p, &cb);
                for init in INITS {
                    let (_, b) = solve(&mut bcd(init), &p, &cb);
                    assert!(
                        b.objective <= exact.objective * (1.0 + 1e-12),
                        "b {bits} seed {seed}: bcd {} > exact {}",
                        b.objective,
                        exact.objective
                    );
                }
                let (_, a) = solve(&mut QuantisedAlignment::default(), &p, &cb);
                assert!(a.objective <= exact.objective * (1.0 + 1e-12));
            }
        }
    }
}

#[test]
fn warm_start_from_the_optimum_stays_there() {
    let cb = Codebook::new(2).unwrap();
    let inst = Instance::random(7, 1, 60, true);
    let p = inst.view();
    let (optimum, exact) = solve(&mut ExactSingleUser::new(), &p, &cb);
    let mut warm = bcd(BcdInit::Given);
    let mut indices = optimum.clone();
    let s = warm.solve_into(&p, &cb, &mut indices).unwrap();
    assert_eq!(indices, optimum);
    assert_eq!(s.sweeps, 1);
    assert!(s.converged);
    assert_relative_eq!(s.objective, exact.objective, max_relative = 1e-12);
}

#[test]
fn reused_solvers_match_fresh_ones_across_sizes() {
    let mut reused_bcd = Bcd::default();
    let mut reused_exact = ExactSingleUser::new();
    let mut reused_exhaustive = Exhaustive::default();
    for (seed, devices, m, bits) in [
        (1, 3, 50, 2),
        (2, 1, 8, 3),
        (3, 5, 6, 1),
        (4, 1, 120, 4),
        (5, 2, 7, 2),
    ] {
        let inst = Instance::random(seed, devices, m, true);
        let p = inst.view();
        let cb = Codebook::new(bits).unwrap();
        assert_eq!(
            reused_bcd.solve(&p, &cb).unwrap(),
            Bcd::default().solve(&p, &cb).unwrap()
        );
        if devices == 1 {
            assert_eq!(
                reused_exact.solve(&p, &cb).unwrap(),
                ExactSingleUser::new().solve(&p, &cb).unwrap()
            );
        }
        if m <= 8 {
            assert_eq!(
                reused_exhaustive.solve(&p, &cb).unwrap(),
                Exhaustive::default().solve(&p, &cb).unwrap()
            );
        }
    }
}

#[test]
fn random_phases_follow_the_seed() {
    let cb = Codebook::new(3).unwrap();
    let inst = Instance::random(11, 2, 64, true);
    let p = inst.view();
    let a = RandomPhases::new(ChaCha8Rng::seed_from_u64(5))
        .solve(&p, &cb)
        .unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let b = RandomPhases::new(&mut rng).solve(&p, &cb).unwrap();
    assert_eq!(a, b);
    let c = RandomPhases::new(ChaCha8Rng::seed_from_u64(6))
        .solve(&p, &cb)
        .unwrap();
    assert_ne!(a.indices, c.indices);
    // Uniform over the 8 levels: every level appears among 64 draws.
    assert!((0..8).all(|q| a.indices.contains(&q)));
}

#[test]
fn no_ris_elements_is_solved_by_everyone() {
    let direct = [Complex64::new(1.0, 1.0)];
    let p = ProblemRef::new(&direct, &[], &[2.0]).unwrap();
    let cb = Codebook::new(2).unwrap();
    let expected = 5f64.log2();
    for stats in [
        Bcd::default().solve(&p, &cb).unwrap().stats,
        Exhaustive::default().solve(&p, &cb).unwrap().stats,
        ExactSingleUser::new().solve(&p, &cb).unwrap().stats,
        QuantisedAlignment::default().solve(&p, &cb).unwrap().stats,
    ] {
        assert_relative_eq!(stats.objective, expected, max_relative = 1e-15);
        assert!(stats.converged);
    }
}

#[test]
fn errors_name_the_bad_input() {
    let inst = Instance::random(3, 2, 20, true);
    let p = inst.view();
    let cb = Codebook::new(2).unwrap();
    let mut short = [0; 19];
    assert_eq!(
        Bcd::default().solve_into(&p, &cb, &mut short).unwrap_err(),
        PhaseError::IndicesLength {
            expected: 20,
            got: 19
        }
    );
    let mut given = [0; 20];
    given[4] = 4;
    assert_eq!(
        bcd(BcdInit::Given)
            .solve_into(&p, &cb, &mut given)
            .unwrap_err(),
        PhaseError::IndexOutOfRange {
            element: 4,
            index: 4,
            levels: 4
        }
    );
    assert_eq!(
        bcd(BcdInit::Align(AlignTo::Device(2)))
            .solve(&p, &cb)
            .unwrap_err(),
        PhaseError::DeviceOutOfRange {
            device: 2,
            devices: 2
        }
    );
    assert_eq!(
        Exhaustive::default().solve(&p, &cb).unwrap_err(),
        PhaseError::TooManyConfigurations {
            levels: 4,
            elements: 20,
            limit: ExhaustiveConfig::DEFAULT_MAX_CONFIGURATIONS
        }
    );
    let small = Exhaustive::new(ExhaustiveConfig {
        max_configurations: 1000,
    })
    .unwrap();
    let inst5 = Instance::random(3, 1, 5, true);
    assert!(matches!(
        small.clone().solve(&inst5.view(), &cb),
        Err(PhaseError::TooManyConfigurations { .. })
    ));
    assert!(matches!(
        Bcd::new(BcdConfig {
            max_sweeps: 0,
            ..BcdConfig::default()
        }),
        Err(PhaseError::InvalidConfig {
            field: "max_sweeps",
            ..
        })
    ));
    assert!(matches!(
        Bcd::new(BcdConfig {
            min_relative_gain: f64::NAN,
            ..BcdConfig::default()
        }),
        Err(PhaseError::InvalidConfig {
            field: "min_relative_gain",
            ..
        })
    ));
}

#[test]
fn exact_ties_do_not_make_bcd_cycle() {
    // Identical terms and no direct link: many exactly tied levels.
    let cascaded = vec![Complex64::new(1.0, 0.0); 3 * 16];
    let direct = vec![Complex64::new(0.0, 0.0); 3];
    let snr = [1.0, 1.0, 1.0];
    let p = ProblemRef::new(&direct, &cascaded, &snr).unwrap();
    for bits in 1..=4 {
        let cb = Codebook::new(bits).unwrap();
        for init in INITS {
            let (indices, s) = solve(&mut bcd(init), &p, &cb);
            assert!(s.converged);
            // All terms equal: the optimum puts them all on one level.
            assert!(indices.iter().all(|&q| q == indices[0]), "{indices:?}");
            assert_relative_eq!(s.objective, 3.0 * 257f64.log2(), max_relative = 1e-12);
        }
    }
}

#[test]
fn solve_with_rates_gives_the_rates_of_the_chosen_phases() {
    let solvers: Vec<Box<dyn Fn() -> Box<dyn Solver>>> = vec![
        Box::new(|| Box::new(Bcd::default())),
        Box::new(|| Box::new(bcd(BcdInit::Zeros))),
        Box::new(|| Box::new(QuantisedAlignment::default())),
        Box::new(|| Box::new(RandomPhases::new(ChaCha8Rng::seed_from_u64(7)))),
    ];
    let mut seed = 0;
    for devices in 1..=6 {
        for m in [0, 1, 30, 100] {
            for bits in 1..=3 {
                seed += 1;
                let inst = Instance::random(seed, devices, m, seed % 3 != 0);
                let p = inst.view();
                let cb = Codebook::new(bits).unwrap();
                for make in &solvers {
                    let (mut a, mut b) = (make(), make());
                    let mut indices = vec![0; m];
                    let mut rates = vec![f64::NAN; devices];
                    let stats = a
                        .solve_with_rates(&p, &cb, &mut indices, &mut rates)
                        .unwrap();
                    let mut expected_indices = vec![0; m];
                    let expected_stats = b.solve_into(&p, &cb, &mut expected_indices).unwrap();
                    let mut expected = vec![0.0; devices];
                    p.rates_into(&cb, &expected_indices, &mut expected).unwrap();
                    let name = a.name();
                    assert_eq!(indices, expected_indices, "{name}, seed {seed}");
                    assert_eq!(stats, expected_stats, "{name}, seed {seed}");
                    let bits_of = |r: &[f64]| r.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                    assert_eq!(bits_of(&rates), bits_of(&expected), "{name}, seed {seed}");
                }
            }
        }
    }
    // A rates buffer of the wrong length is refused before solving.
    let inst = Instance::random(1, 3, 10, true);
    let mut indices = vec![5; 10];
    let err = Bcd::default()
        .solve_with_rates(
            &inst.view(),
            &Codebook::new(2).unwrap(),
            &mut indices,
            &mut [0.0; 2],
        )
        .unwrap_err();
    assert_eq!(
        err,
        PhaseError::RatesLength {
            expected: 3,
            got: 2
        }
    );
    assert_eq!(indices, vec![5; 10]);
}
