//! Study behind `docs/phase-optimisation.md`'s table of BCD's optimality gap.
//!
//! Compares BCD from several starts against the global optimum: Exhaustive
//! on `M = 8`, `b = 2`, `K` in {1, 3}, and ExactSingleUser for `K = 1` at
//! `M = 100`, on seeded random instances. Run with
//!
//! ```text
//! cargo run --release -p ris-uav-phase --example study_bcd_gap [instances]
//! ```
//!
//! Instances: cascaded terms `a[k][m] ~ CN(0, 1)` (Rayleigh RIS links);
//! direct terms either absent or `h_d[k] ~ CN(0, M)`, whose power equals the
//! mean power of the cascaded sum at random phases ("comparable"), or
//! `CN(0, M^2)` ("strong", comparable to the aligned sum); SNR scales
//! `s_k = (10 / M) 10^u`, `u ~ U(-1, 1)` (random-phase SNR 0..20 dB).

use num_complex::Complex64;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use ris_uav_phase::{
    AlignTo, Bcd, BcdConfig, BcdInit, Codebook, ExactSingleUser, Exhaustive, PhaseError,
    ProblemRef, QuantisedAlignment, RandomPhases, Solver,
};

#[derive(Clone, Copy)]
enum Direct {
    None,
    Comparable,
    Strong,
}

impl Direct {
    fn label(self) -> &'static str {
        match self {
            Self::None => "none",
            Self::Comparable => "CN(0,M)",
            Self::Strong => "CN(0,M^2)",
        }
    }

    fn variance(self, elements: usize) -> f64 {
        let m = elements as f64;
        match self {
            Self::None => 0.0,
            Self::Comparable => m,
            Self::Strong => m * m,
        }
    }
}

struct Instance {
    direct: Vec<Complex64>,
    cascaded: Vec<Complex64>,
    snr: Vec<f64>,
}

fn cn(rng: &mut ChaCha8Rng, variance: f64) -> Complex64 {
    let sd = (variance / 2.0).sqrt();
    Complex64::new(
        sd * rng.sample::<f64, _>(StandardNormal),
        sd * rng.sample::<f64, _>(StandardNormal),
    )
}

fn instance(rng: &mut ChaCha8Rng, devices: usize, elements: usize, direct: Direct) -> Instance {
    let variance = direct.variance(elements);
    Instance {
        direct: (0..devices).map(|_| cn(rng, variance)).collect(),
        cascaded: (0..devices * elements).map(|_| cn(rng, 1.0)).collect(),
        snr: (0..devices)
            .map(|_| 10.0 / elements as f64 * 10f64.powf(rng.random_range(-1.0..1.0)))
            .collect(),
    }
}

/// Ratio statistics of one method against the optimum.
#[derive(Default)]
struct Tally {
    ratio_sum: f64,
    worst: f64,
    optimal: usize,
    sweeps_sum: usize,
    sweeps_max: usize,
    count: usize,
}

impl Tally {
    fn add(&mut self, objective: f64, optimum: f64, sweeps: usize) {
        let ratio = objective / optimum;
        if self.count == 0 || ratio < self.worst {
            self.worst = ratio;
        }
        self.ratio_sum += ratio;
        self.optimal += usize::from(ratio >= 1.0 - 1e-9);
        self.sweeps_sum += sweeps;
        self.sweeps_max = self.sweeps_max.max(sweeps);
        self.count += 1;
    }

    fn row(&self, scenario: &str, method: &str) -> String {
        let n = self.count as f64;
        format!(
            "| {scenario} | {method} | {:.5} | {:.5} | {:.1} % | {:.2} | {} |",
            self.ratio_sum / n,
            self.worst,
            100.0 * self.optimal as f64 / n,
            self.sweeps_sum as f64 / n,
            self.sweeps_max
        )
    }
}

const METHODS: [&str; 6] = [
    "BCD, zeros start",
    "BCD, aligned start (default)",
    "BCD, random start",
    "BCD, best of the 3 starts",
    "quantised alignment alone",
    "random phases",
];

/// One family of random instances.
struct Scenario {
    devices: usize,
    elements: usize,
    bits: u32,
    direct: Direct,
}

/// Runs every method on `instances` draws of `scenario` against `optimum`
/// (`exact`: whether it is a true optimum, so nothing may beat it).
fn run_scenario(
    rng: &mut ChaCha8Rng,
    instances: usize,
    scenario: Scenario,
    optimum: &mut dyn Solver,
    exact: bool,
) -> Result<Vec<String>, PhaseError> {
    let Scenario {
        devices,
        elements,
        bits,
        direct,
    } = scenario;
    let codebook = Codebook::new(bits)?;
    let config = |init| BcdConfig {
        init,
        ..BcdConfig::default()
    };
    let mut zeros = Bcd::new(config(BcdInit::Zeros))?;
    let mut aligned = Bcd::new(config(BcdInit::Align(AlignTo::Strongest)))?;
    let mut given = Bcd::new(config(BcdInit::Given))?;
    let mut alignment = QuantisedAlignment::default();
    let mut random = RandomPhases::new(ChaCha8Rng::seed_from_u64(rng.random()));
    let mut tallies: Vec<Tally> = (0..METHODS.len()).map(|_| Tally::default()).collect();
    let mut indices = vec![0; elements];
    for _ in 0..instances {
        let inst = instance(rng, devices, elements, direct);
        let problem = ProblemRef::new(&inst.direct, &inst.cascaded, &inst.snr)?;
        let best = optimum
            .solve_into(&problem, &codebook, &mut indices)?
            .objective;
        let z = zeros.solve_into(&problem, &codebook, &mut indices)?;
        let a = aligned.solve_into(&problem, &codebook, &mut indices)?;
        let baseline = random.solve_into(&problem, &codebook, &mut indices)?;
        // `indices` now holds the random phases: BCD's random start.
        let r = given.solve_into(&problem, &codebook, &mut indices)?;
        let q = alignment.solve_into(&problem, &codebook, &mut indices)?;
        for s in [&z, &a, &r] {
            assert!(s.converged, "BCD hit its sweep cap");
            assert!(
                !exact || s.objective <= best * (1.0 + 1e-9),
                "BCD above the optimum"
            );
        }
        tallies[0].add(z.objective, best, z.sweeps);
        tallies[1].add(a.objective, best, a.sweeps);
        tallies[2].add(r.objective, best, r.sweeps);
        let best_start = z.objective.max(a.objective).max(r.objective);
        tallies[3].add(best_start, best, z.sweeps + a.sweeps + r.sweeps);
        tallies[4].add(q.objective, best, 0);
        tallies[5].add(baseline.objective, best, 0);
    }
    let scenario = format!("M={elements} b={bits} K={devices} h_d {}", direct.label());
    Ok(METHODS
        .iter()
        .zip(&tallies)
        .map(|(method, tally)| tally.row(&scenario, method))
        .collect())
}

fn main() -> Result<(), PhaseError> {
    let instances: usize = std::env::args()
        .nth(1)
        .and_then(|n| n.parse().ok())
        .unwrap_or(1000);
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    println!("{instances} instances per scenario, seed 4; ratio = objective / optimum (bit/s/Hz).");
    println!("For \"best of the 3 starts\" the sweeps column is the total of the three runs.\n");
    println!(
        "| scenario | method | mean ratio | worst ratio | optimal | mean sweeps | max sweeps |"
    );
    println!("|---|---|---|---|---|---|---|");
    let mut exhaustive = Exhaustive::default();
    for devices in [1, 3] {
        for direct in [Direct::None, Direct::Comparable] {
            for row in run_scenario(
                &mut rng,
                instances,
                Scenario {
                    devices,
                    elements: 8,
                    bits: 2,
                    direct,
                },
                &mut exhaustive,
                true,
            )? {
                println!("{row}");
            }
        }
    }
    let mut exact = ExactSingleUser::new();
    for bits in [2, 1, 3] {
        for direct in [Direct::None, Direct::Comparable, Direct::Strong] {
            for row in run_scenario(
                &mut rng,
                instances,
                Scenario {
                    devices: 1,
                    elements: 100,
                    bits,
                    direct,
                },
                &mut exact,
                true,
            )? {
                println!("{row}");
            }
        }
    }
    // The benchmark's size, where no optimum is known: the reference is
    // the best of BCD from 16 random starts.
    println!(
        "\nM=100 b=2 K=3 (the benchmark's size): no optimum is known; ratio to the best of 16 random-start BCD runs.\n"
    );
    println!(
        "| scenario | method | mean ratio | worst ratio | optimal | mean sweeps | max sweeps |"
    );
    println!("|---|---|---|---|---|---|---|");
    let mut restarts = BestOfRandomStarts {
        bcd: Bcd::new(BcdConfig {
            init: BcdInit::Given,
            ..BcdConfig::default()
        })?,
        rng: ChaCha8Rng::seed_from_u64(16),
        starts: 16,
    };
    for direct in [Direct::None, Direct::Comparable] {
        for row in run_scenario(
            &mut rng,
            instances,
            Scenario {
                devices: 3,
                elements: 100,
                bits: 2,
                direct,
            },
            &mut restarts,
            false,
        )? {
            println!("{row}");
        }
    }
    Ok(())
}

/// BCD from several random starts, keeping the best (a reference where no
/// exact optimum is available).
struct BestOfRandomStarts {
    bcd: Bcd,
    rng: ChaCha8Rng,
    starts: usize,
}

impl Solver for BestOfRandomStarts {
    fn name(&self) -> &'static str {
        "bcd-best-of-random-starts"
    }

    fn solve_into(
        &mut self,
        problem: &ProblemRef<'_>,
        codebook: &Codebook,
        indices: &mut [usize],
    ) -> Result<ris_uav_phase::SolveStats, PhaseError> {
        let mut best: Option<(ris_uav_phase::SolveStats, Vec<usize>)> = None;
        let mut trial = vec![0; indices.len()];
        for _ in 0..self.starts {
            trial
                .iter_mut()
                .for_each(|q| *q = self.rng.random_range(0..codebook.levels()));
            let stats = self.bcd.solve_into(problem, codebook, &mut trial)?;
            if best
                .as_ref()
                .is_none_or(|(b, _)| stats.objective > b.objective)
            {
                best = Some((stats, trial.clone()));
            }
        }
        let (stats, found) = best.ok_or(PhaseError::InvalidConfig {
            field: "starts",
            value: "0".into(),
            expected: "at least 1",
        })?;
        indices.copy_from_slice(&found);
        Ok(stats)
    }
}
