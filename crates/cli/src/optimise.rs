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

#[derive(Debug, PartialEq, Deserialize)]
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
    // The plain form reads its arrays fast; anything else (and every error)
    // goes through serde_json, exactly as before.
    if let Some((problem, skeleton)) = crate::request_reader::split(text)
        && let Ok(mut input) = serde_json::from_str::<Input>(&skeleton)
    {
        input.problem = problem;
        return Ok(input);
    }
    Ok(serde_json::from_str(text).map_err(|e| format!("bad optimise input: {e}"))?)
}

/// Answers optimise requests as `ris-uav optimise --jsonl` answers its lines:
/// the same parsing, the same solvers (built once, their scratch reused from
/// one request to the next) and the same compact JSON answer.
///
/// ```
/// use ris_uav_cli::optimise::Optimiser;
///
/// let mut optimiser = Optimiser::default();
/// let answer = optimiser
///     .answer(r#"{"problem": {"direct": [[1, 0]], "cascaded": [[0, 1]], "snr_scale": [1]},
///                 "bits": 2, "method": "exact"}"#)
///     .unwrap();
/// assert!(answer.starts_with(r#"{"method":"exact","indices":[3]"#), "{answer}");
/// // A bad request is an error naming the problem, never a panic.
/// let err = optimiser.answer(r#"{"problem": 1}"#).unwrap_err();
/// assert!(err.to_string().starts_with("bad optimise input"), "{err}");
/// ```
#[derive(Default)]
pub struct Optimiser {
    solvers: Solvers,
}

impl Optimiser {
    /// The compact JSON answer to one request (the `--input` JSON), or the
    /// error the line of a `--jsonl` stream would get.
    pub fn answer(&mut self, request: &str) -> Result<String, Error> {
        let output = self.solvers.solve(parse(request)?)?;
        Ok(serde_json::to_string(&output)?)
    }
}

/// Reads, solves and prints JSON (one problem, or a stream with `--jsonl`).
pub fn run(args: &Args) -> Result<(), Error> {
    if args.jsonl {
        return crate::jsonl::serve_stdio(|| {
            let mut optimiser = Optimiser::default();
            move |line: &str| optimiser.answer(line).map_err(|e| e.to_string())
        });
    }
    let mut solvers = Solvers::default();
    let text = match &args.input {
        Some(path) if path.as_os_str() != "-" => read_file(path)?,
        _ => std::io::read_to_string(std::io::stdin())?,
    };
    emit_json(&solvers.solve(parse(&text)?)?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The fast reader and serde_json agree on every request: the same
    /// input bit for bit when both accept it, and serde_json's error when
    /// it does not. Numbers come from random bit patterns in every notation
    /// (shortest, fixed, scientific, signed exponents, integers, zeros of
    /// both signs, overflow), requests in any member order and spacing.
    #[test]
    fn the_fast_reader_parses_exactly_as_serde_json() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut number = |rng: &mut ChaCha8Rng| -> String {
            let x = match rng.random_range(0..6) {
                0 => f64::from_bits(rng.random::<u64>()),
                1 => rng.random_range(-10.0..10.0),
                2 => 0.0,
                3 => -0.0,
                4 => rng.random_range(-1e6..1e6f64).round(),
                _ => rng.random_range(-1.0..1.0) * 10f64.powi(rng.random_range(-330..330)),
            };
            let x = if x.is_finite() { x } else { 1.5 };
            match rng.random_range(0..6) {
                0 => format!("{x:?}"),
                1 => format!("{x:e}"),
                2 => format!("{x:.17e}"),
                3 => format!("{x:.3}"),
                4 => format!("{x:E}").replace('E', "E+"),
                _ => format!("{}", x as i64),
            }
        };
        let (mut fast, mut declined) = (0, 0);
        for case in 0..3000 {
            let (k, m) = (rng.random_range(1..4), rng.random_range(0..5));
            let pair = |rng: &mut ChaCha8Rng, n: &mut dyn FnMut(&mut ChaCha8Rng) -> String| {
                format!("[{}, {}]", n(rng), n(rng))
            };
            let list =
                |rng: &mut ChaCha8Rng, n: usize, f: &mut dyn FnMut(&mut ChaCha8Rng) -> String| {
                    (0..n).map(|_| f(rng)).collect::<Vec<_>>().join(",")
                };
            let direct = list(&mut rng, k, &mut |r| pair(r, &mut number));
            let cascaded = list(&mut rng, k * m, &mut |r| pair(r, &mut number));
            let snr = list(&mut rng, k, &mut number);
            let mut members = vec![
                format!(
                    r#""problem" : {{"snr_scale": [{snr}], "direct":[{direct}] , "cascaded": [{cascaded}]}}"#
                ),
                r#""bits": 2"#.to_string(),
                r#""method":"bcd""#.to_string(),
            ];
            if case % 3 == 0 {
                members.push(format!(r#""seed": {case}"#));
            }
            if case % 17 == 0 {
                members.push(r#""extra": [1, {"a": "]"}]"#.to_string());
            }
            let rotation = case % members.len();
            members.rotate_left(rotation);
            let text = format!(
                "{{ {} }}\n",
                members.join(if case % 2 == 0 { "," } else { " ,\n " })
            );
            let reference = serde_json::from_str::<Input>(&text)
                .map_err(|e| format!("bad optimise input: {e}"));
            let ours = parse(&text).map_err(|e| e.to_string());
            match (&ours, &reference) {
                (Ok(a), Ok(b)) => {
                    let bits = |p: &Problem| {
                        let c = p.direct.iter().chain(&p.cascaded);
                        c.flat_map(|z| [z.re.to_bits(), z.im.to_bits()])
                            .chain(p.snr_scale.iter().map(|s| s.to_bits()))
                            .collect::<Vec<_>>()
                    };
                    assert_eq!(bits(&a.problem), bits(&b.problem), "{text}");
                    assert_eq!(a, b, "{text}");
                }
                (Err(a), Err(b)) => assert_eq!(a, b, "{text}"),
                _ => panic!("{text}: ours {ours:?}, serde_json {reference:?}"),
            }
            if crate::request_reader::split(&text).is_some() {
                fast += 1;
            } else {
                declined += 1;
            }
        }
        // Both paths were exercised.
        assert!(
            fast > 300 && declined > 300,
            "fast {fast}, declined {declined}"
        );
    }
}
