//! `ris-uav optimise`: solve a discrete RIS phase problem given as JSON.

use std::path::PathBuf;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use ris_uav::phase::{
    AlignTo, Bcd, Codebook, ExactSingleUser, Exhaustive, Problem, QuantisedAlignment, RandomPhases,
    Solver,
};
use serde::{Deserialize, Serialize};

use crate::args::{Error, read_file};
use crate::output::emit_json;

/// Arguments of `optimise`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The problem as JSON (`-` for standard input):
    /// `{"problem": {"direct": [[re, im], ..], "cascaded": [[re, im], ..] (K x M
    /// row-major), "snr_scale": [P/sigma^2, ..]}, "bits": b, "method": "bcd" |
    /// "exhaustive" | "exact" | "random" | "quantised", "seed": 0}`.
    #[arg(long, value_name = "FILE")]
    input: PathBuf,
}

/// A solver by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// BCD, the paper's Algorithm 2.
    Bcd,
    /// Every configuration (small M only).
    Exhaustive,
    /// The exact optimum for one device.
    Exact,
    /// Uniform random phases (seeded).
    Random,
    /// Continuous alignment to the strongest device, rounded.
    Quantised,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Input {
    problem: Problem,
    bits: u32,
    method: Method,
    #[serde(default)]
    seed: u64,
}

#[derive(Serialize)]
struct Output {
    method: Method,
    /// Phase index `q_m` of each element; the phase is `2 pi q_m / 2^bits`.
    indices: Vec<usize>,
    /// `sum_k log2(1 + SNR_k)` at those phases.
    objective: f64,
    sweeps: usize,
    evaluations: u64,
    converged: bool,
}

/// Reads, solves and prints JSON.
pub fn run(args: &Args) -> Result<(), Error> {
    let text = if args.input.as_os_str() == "-" {
        std::io::read_to_string(std::io::stdin())?
    } else {
        read_file(&args.input)?
    };
    let input: Input =
        serde_json::from_str(&text).map_err(|e| format!("bad optimise input: {e}"))?;
    let codebook = Codebook::new(input.bits)?;
    let problem = input.problem.view()?;
    let mut solver: Box<dyn Solver> = match input.method {
        Method::Bcd => Box::new(Bcd::default()),
        Method::Exhaustive => Box::new(Exhaustive::default()),
        Method::Exact => Box::new(ExactSingleUser::new()),
        Method::Random => Box::new(RandomPhases::new(ChaCha8Rng::seed_from_u64(input.seed))),
        Method::Quantised => Box::new(QuantisedAlignment::new(AlignTo::Strongest)),
    };
    let solution = solver.solve(&problem, &codebook)?;
    let out = Output {
        method: input.method,
        indices: solution.indices,
        objective: solution.stats.objective,
        sweeps: solution.stats.sweeps,
        evaluations: solution.stats.evaluations,
        converged: solution.stats.converged,
    };
    emit_json(&out)
}
