//! `ris-uav optimise`: solve a discrete RIS phase problem given as JSON.

use std::path::PathBuf;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use ris_uav_phase::{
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
    #[arg(long, value_name = "FILE", required_unless_present = "jsonl")]
    input: Option<PathBuf>,
    /// Serve a stream instead: one problem per line of standard input (the
    /// `--input` JSON on one line), one compact JSON answer per line of
    /// standard output, in order; a bad line gets `{"line": N, "error": ..}`
    /// and the stream goes on (exit code 1 at the end if any line failed).
    #[arg(long, conflicts_with = "input")]
    jsonl: bool,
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

/// The deterministic solvers, built once and reused for every problem.
#[derive(Default)]
struct Solvers {
    bcd: Bcd,
    exhaustive: Exhaustive,
    exact: ExactSingleUser,
}

impl Solvers {
    /// Solves one request.
    fn solve(&mut self, input: Input) -> Result<Output, Error> {
        let codebook = Codebook::new(input.bits)?;
        let problem = input.problem.view()?;
        let solution = match input.method {
            Method::Bcd => self.bcd.solve(&problem, &codebook)?,
            Method::Exhaustive => self.exhaustive.solve(&problem, &codebook)?,
            Method::Exact => self.exact.solve(&problem, &codebook)?,
            Method::Random => RandomPhases::new(ChaCha8Rng::seed_from_u64(input.seed))
                .solve(&problem, &codebook)?,
            Method::Quantised => {
                QuantisedAlignment::new(AlignTo::Strongest).solve(&problem, &codebook)?
            }
        };
        Ok(Output {
            method: input.method,
            indices: solution.indices,
            objective: solution.stats.objective,
            sweeps: solution.stats.sweeps,
            evaluations: solution.stats.evaluations,
            converged: solution.stats.converged,
        })
    }
}

/// One request's text parsed.
fn parse(text: &str) -> Result<Input, Error> {
    Ok(serde_json::from_str(text).map_err(|e| format!("bad optimise input: {e}"))?)
}

/// Reads, solves and prints JSON (one problem, or a stream with `--jsonl`).
pub fn run(args: &Args) -> Result<(), Error> {
    if args.jsonl {
        return crate::jsonl::serve_stdio(|| {
            let mut solvers = Solvers::default();
            move |line: &str| {
                let out = parse(line).and_then(|input| solvers.solve(input));
                out.and_then(|o| Ok(serde_json::to_string(&o)?))
                    .map_err(|e| e.to_string())
            }
        });
    }
    let mut solvers = Solvers::default();
    let text = match &args.input {
        Some(path) if path.as_os_str() != "-" => read_file(path)?,
        _ => std::io::read_to_string(std::io::stdin())?,
    };
    emit_json(&solvers.solve(parse(&text)?)?)
}
