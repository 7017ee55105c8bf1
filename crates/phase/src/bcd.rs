//! Block coordinate descent, Algorithm 2 of the paper ("Configure the RIS
//! elements"): element by element, try every codebook level with the others
//! fixed and keep the best for eq. 16; repeat sweeps until one
//! changes nothing.

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::alignment::align_into;
use crate::problem::objective_of_sums;
use crate::scoring::{LogSum, Product, Score, ln_gain_bound, products_fit};
use crate::solver::check_len;
use crate::{AlignTo, Codebook, PhaseError, ProblemRef, SolveStats, Solver};

/// Where BCD starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum BcdInit {
    /// Every index 0 (all phases 0).
    Zeros,
    /// The quantised alignment of [`crate::QuantisedAlignment`] for a device.
    Align(AlignTo),
    /// The indices in the caller's buffer on entry to
    /// [`Solver::solve_into`] (a warm start, e.g. the previous slot's phases).
    /// They are validated against the codebook.
    Given,
}

impl Default for BcdInit {
    /// [`BcdInit::Align`] to the strongest device. It costs `O(K M + M Q)`
    /// (less than one sweep) and lands within `cos^2(pi/Q)` of the continuous
    /// optimum for the dominant link. In `docs/phase-optimisation.md` it takes
    /// the fewest sweeps in every scenario, and it has the best mean objective
    /// in all but two of them (where a random start is ahead by at most
    /// 0.05 %).
    fn default() -> Self {
        Self::Align(AlignTo::Strongest)
    }
}

/// Configuration of [`Bcd`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BcdConfig {
    /// Starting point.
    pub init: BcdInit,
    /// Cap on sweeps; reaching it is reported as `converged = false`.
    pub max_sweeps: usize,
    /// A level replaces the current one only if it raises
    /// `prod_k (1 + s_k |.|^2)` by more than this relative margin
    /// (`1e-12` = an objective gain of about `1.4e-12` bit/s/Hz). It keeps
    /// float rounding from flipping an element between two exactly tied
    /// levels, so every accepted change is a real improvement and the sweep
    /// loop terminates.
    pub min_relative_gain: f64,
}

impl Default for BcdConfig {
    /// Aligned start ([`BcdInit::default`]), at most 100 sweeps (random
    /// instances converge in well under 10), margin `1e-12`.
    fn default() -> Self {
        Self {
            init: BcdInit::default(),
            max_sweeps: 100,
            min_relative_gain: 1e-12,
        }
    }
}

impl BcdConfig {
    /// Checks the ranges: `max_sweeps >= 1`, `min_relative_gain` finite in
    /// `[0, 1)`.
    ///
    /// # Errors
    /// [`PhaseError::InvalidConfig`] naming the field.
    pub fn validate(&self) -> Result<(), PhaseError> {
        if self.max_sweeps == 0 {
            return Err(PhaseError::InvalidConfig {
                field: "max_sweeps",
                value: self.max_sweeps.to_string(),
                expected: "at least 1",
            });
        }
        if !(self.min_relative_gain.is_finite() && (0.0..1.0).contains(&self.min_relative_gain)) {
            return Err(PhaseError::InvalidConfig {
                field: "min_relative_gain",
                value: self.min_relative_gain.to_string(),
                expected: "a finite number in [0, 1)",
            });
        }
        Ok(())
    }
}

/// Block coordinate descent with `O(K)` incremental candidate scoring.
///
/// It keeps the running sums `s_k = h_d[k] + sum_m a[k][m] w_{q_m}`. For
/// element `m` with current level `c`, the sum without it is
/// `b_k = s_k - a[k][m] w_c`, and every candidate level `q` gives
///
/// ```text
/// 1 + s_k |b_k + a w_q|^2 = 1 + s_k (|b_k|^2 + |a|^2) + Re(2 s_k conj(b_k) a w_q),
/// ```
///
/// so all `Q` candidates of a device cost one complex product plus a real
/// multiply-add each, and the half-turn symmetry `w_{q+Q/2} = -w_q` halves
/// that. Candidates are compared by `prod_k` of those gains (see
/// `scoring`), the current level is kept unless a candidate beats it by
/// [`BcdConfig::min_relative_gain`], and ties among candidates go to the
/// lowest level. The loop stops once `M` consecutive element updates change
/// nothing: the same point and the same sweep count as "repeat full sweeps
/// until one changes nothing", without re-checking the elements already
/// known to be stable. The reported objective is recomputed from scratch
/// (the final terms `a w_q` re-summed, not the running sums).
///
/// Speed without changing a decision: each term keeps `a w_{q_m}` at its
/// current level, so `b_k` is one subtraction; for `Q = 4` the candidate
/// gains are `mean ± Re c`, `mean ∓ Im c` with no product by `w_q`; loops
/// over up to four devices are unrolled; and the margin test comes first,
/// so the argmax runs only for an element that changes. A unit test checks
/// indices, sweeps and objective bit for bit against the plain algorithm.
///
/// Owns its scratch (the coefficients re-laid element-major with their
/// SNR-scaled forms, and buffers of size `K`): no allocation once warm.
#[derive(Debug, Clone, Default)]
pub struct Bcd {
    config: BcdConfig,
    terms: Vec<Term>,
    sums: Vec<Complex64>,
}

/// One cascaded coefficient `a = a[k][m]` with what every candidate score
/// of it needs, stored element-major (`m * K + k`).
#[derive(Debug, Clone, Copy, Default)]
struct Term {
    /// `2 s_k a`.
    scaled: Complex64,
    /// `s_k |a|^2`.
    energy: f64,
    /// `a w_{q_m}`, the term at the element's current level.
    current: Complex64,
}

impl Bcd {
    /// A BCD solver with a validated configuration.
    ///
    /// # Errors
    /// As [`BcdConfig::validate`].
    pub fn new(config: BcdConfig) -> Result<Self, PhaseError> {
        config.validate()?;
        Ok(Self {
            config,
            ..Self::default()
        })
    }

    /// The configuration.
    pub fn config(&self) -> &BcdConfig {
        &self.config
    }

    /// Fills `terms` element-major for the levels `indices` and `sums` with
    /// the combined coefficients; returns whether products of gains are safe
    /// from overflow (`scoring`).
    fn lay_out(&mut self, problem: &ProblemRef<'_>, w: &[Complex64], indices: &[usize]) -> bool {
        let (devices, elements) = (problem.devices(), problem.elements());
        // Every entry is overwritten below; resizing only grows the scratch.
        self.terms.resize(devices * elements, Term::default());
        self.sums.resize(devices, Complex64::new(0.0, 0.0));
        let mut ln_bound = 0.0;
        for (k, ((h, &snr), sum)) in problem
            .direct()
            .iter()
            .zip(problem.snr_scale())
            .zip(self.sums.iter_mut())
            .enumerate()
        {
            let mut energy = h.norm_sqr();
            // Accumulated in element order: `ProblemRef::combined`, bit for bit.
            let mut combined = *h;
            let row = &problem.cascaded()[k * elements..(k + 1) * elements];
            for ((a, term), &q) in row
                .iter()
                .zip(self.terms.iter_mut().skip(k).step_by(devices))
                .zip(indices)
            {
                let power = a.norm_sqr();
                energy += power;
                let current = a * w[q];
                combined += current;
                *term = Term {
                    scaled: a * (2.0 * snr),
                    energy: snr * power,
                    current,
                };
            }
            *sum = combined;
            ln_bound += ln_gain_bound(snr, elements, energy);
        }
        products_fit(ln_bound)
    }

    /// The sweeps of Algorithm 2. `K` is the number of devices when it is
    /// a compile-time constant (so the device loops unroll), or 0.
    fn run<S: Score, const Q: usize, const K: usize>(
        &mut self,
        problem: &ProblemRef<'_>,
        w: &[Complex64; Q],
        indices: &mut [usize],
    ) -> (usize, u64, bool) {
        let elements = indices.len();
        let devices = self.sums.len();
        debug_assert!(K == 0 || K == devices);
        let devices = if K == 0 { devices } else { K };
        let snr = &problem.snr_scale()[..devices];
        let cascaded = problem.cascaded();
        if elements == 0 {
            return (0, 0, true);
        }
        let mut unchanged = 0;
        let mut evaluations = 0;
        for sweep in 1..=self.config.max_sweeps {
            for (m, (terms, q)) in self
                .terms
                .chunks_exact_mut(devices)
                .zip(indices.iter_mut())
                .enumerate()
            {
                evaluations += Q as u64;
                let element = Element {
                    terms,
                    snr,
                    cascaded,
                    elements,
                    m,
                };
                let sums = &mut self.sums[..devices];
                if update_element::<S, Q>(element, sums, w, q, self.config.min_relative_gain) {
                    unchanged = 0;
                } else {
                    unchanged += 1;
                    if unchanged == elements {
                        return (sweep, evaluations, true);
                    }
                }
            }
        }
        (self.config.max_sweeps, evaluations, false)
    }

    fn dispatch<S: Score>(
        &mut self,
        problem: &ProblemRef<'_>,
        w: &[Complex64],
        indices: &mut [usize],
    ) -> (usize, u64, bool) {
        // One- and two-bit codebooks with up to four devices get loops
        // unrolled over the devices; everything else runs the same code with
        // the device count read at run time.
        macro_rules! devices {
            ($q:literal) => {{
                let w = w.try_into().expect("length checked");
                match self.sums.len() {
                    1 => self.run::<S, $q, 1>(problem, w, indices),
                    2 => self.run::<S, $q, 2>(problem, w, indices),
                    3 => self.run::<S, $q, 3>(problem, w, indices),
                    4 => self.run::<S, $q, 4>(problem, w, indices),
                    _ => self.run::<S, $q, 0>(problem, w, indices),
                }
            }};
        }
        macro_rules! levels {
            ($($q:literal)*) => {
                match w.len() {
                    2 => devices!(2),
                    4 => devices!(4),
                    $($q => self.run::<S, $q, 0>(problem, w.try_into().expect("length checked"), indices),)*
                    _ => unreachable!("Codebook has 2..=256 levels, a power of two"),
                }
            };
        }
        levels!(8 16 32 64 128 256)
    }
}

/// What one element's update reads: its terms, the SNR scales and its
/// column `a[.][m]` of the cascaded matrix (needed only when it changes).
struct Element<'a> {
    terms: &'a mut [Term],
    snr: &'a [f64],
    cascaded: &'a [Complex64],
    elements: usize,
    m: usize,
}

/// Sets one element (current level `*q`) to its best level given the
/// others, updating the running `sums`; returns whether it changed.
#[inline(always)]
fn update_element<S: Score, const Q: usize>(
    element: Element<'_>,
    sums: &mut [Complex64],
    w: &[Complex64; Q],
    q: &mut usize,
    min_relative_gain: f64,
) -> bool {
    let current = *q;
    let mut scores = [S::NEUTRAL; Q];
    for ((term, sum), s) in element.terms.iter().zip(sums.iter()).zip(element.snr) {
        let b = sum - term.current;
        let mean = 1.0 + s * b.norm_sqr() + term.energy;
        let c = b.conj() * term.scaled;
        if Q == 4 {
            // w = {1, j, -1, -j}: exactly the general formula below.
            scores[0] = S::fold(scores[0], at_least_one(mean + c.re));
            scores[1] = S::fold(scores[1], at_least_one(mean - c.im));
            scores[2] = S::fold(scores[2], at_least_one(mean - c.re));
            scores[3] = S::fold(scores[3], at_least_one(mean + c.im));
        } else {
            for level in 0..Q / 2 {
                let x = c.re * w[level].re - c.im * w[level].im;
                scores[level] = S::fold(scores[level], at_least_one(mean + x));
                scores[level + Q / 2] = S::fold(scores[level + Q / 2], at_least_one(mean - x));
            }
        }
    }
    // The element changes only if the best score beats the current one by
    // the margin. (When the current level is best, `threshold >= score`
    // already says no.) Scores are never NaN: every gain is at least 1.
    let best_score = scores
        .iter()
        .fold(scores[0], |best, &score| larger(best, score));
    if best_score <= S::threshold(scores[current % Q], min_relative_gain) {
        return false;
    }
    // Ties go to the lowest level: the first one that reaches the maximum.
    let best = scores
        .iter()
        .position(|&score| score == best_score)
        .unwrap_or(current);
    *q = best;
    let w_best = w[best];
    let column = element
        .cascaded
        .iter()
        .skip(element.m)
        .step_by(element.elements);
    for ((term, sum), a) in element.terms.iter_mut().zip(sums.iter_mut()).zip(column) {
        // The same `b` as above, recomputed rather than stored: changes are rare.
        let b = *sum - term.current;
        term.current = a * w_best;
        *sum = b + term.current;
    }
    true
}

/// `a.max(b)` for numbers that are not NaN, as a single `maxsd`.
#[inline(always)]
fn larger(a: f64, b: f64) -> f64 {
    if b > a { b } else { a }
}

/// `gain.max(1.0)`: a gain `1 + s |z|^2` is at least 1, and rounding must
/// not push it below. Equal to `f64::max` for every input, NaN included
/// (both give 1), but a plain comparison compiles to a single `maxsd`
/// instead of `max` with NaN fix-ups.
#[inline(always)]
fn at_least_one(gain: f64) -> f64 {
    if gain > 1.0 { gain } else { 1.0 }
}

impl Solver for Bcd {
    fn name(&self) -> &'static str {
        "bcd"
    }

    fn solve_into(
        &mut self,
        problem: &ProblemRef<'_>,
        codebook: &Codebook,
        indices: &mut [usize],
    ) -> Result<SolveStats, PhaseError> {
        check_len(problem, indices)?;
        match self.config.init {
            BcdInit::Zeros => indices.fill(0),
            BcdInit::Align(target) => {
                let device = target.resolve(problem)?;
                align_into(problem, codebook, device, indices);
            }
            BcdInit::Given => problem.check_indices(codebook, indices)?,
        }
        let w = codebook.weights();
        let products = self.lay_out(problem, w, indices);
        let (sweeps, evaluations, converged) = if products {
            self.dispatch::<Product>(problem, w, indices)
        } else {
            self.dispatch::<LogSum>(problem, w, indices)
        };
        // From scratch: re-sum the final terms `a w_q` (exactly what
        // `ProblemRef::combined` adds), not the running sums.
        let sums = &mut self.sums;
        sums.copy_from_slice(problem.direct());
        for element in self.terms.chunks_exact(sums.len()) {
            for (sum, term) in sums.iter_mut().zip(element) {
                *sum += term.current;
            }
        }
        Ok(SolveStats {
            objective: objective_of_sums(problem.snr_scale(), sums),
            sweeps,
            evaluations,
            converged,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Algorithm 2 written plainly: every gain from the codebook weight by a
    /// full complex product, every device in a run-time loop, a sequential
    /// argmax, and the margin rule of [`BcdConfig::min_relative_gain`].
    /// Returns the indices and the sweep count.
    #[allow(clippy::needless_range_loop)] // indices as in the paper's loops
    fn reference(
        problem: &ProblemRef<'_>,
        codebook: &Codebook,
        config: &BcdConfig,
        indices: &mut [usize],
    ) -> usize {
        let (devices, elements) = (problem.devices(), problem.elements());
        let w = codebook.weights();
        let a = |k: usize, m: usize| problem.cascaded()[k * elements + m];
        let snr = problem.snr_scale();
        let products = crate::scoring::products_are_safe(problem);
        let mut sums: Vec<_> = (0..devices)
            .map(|k| problem.combined(k, codebook, indices))
            .collect();
        let mut scores = vec![0.0; w.len()];
        let mut unchanged = 0;
        for sweep in 1..=config.max_sweeps {
            for m in 0..elements {
                let current = indices[m];
                let bases: Vec<_> = (0..devices)
                    .map(|k| sums[k] - a(k, m) * w[current])
                    .collect();
                for (level, score) in scores.iter_mut().enumerate() {
                    *score = if products { 1.0 } else { 0.0 };
                    for k in 0..devices {
                        let b = bases[k];
                        let mean = 1.0 + snr[k] * b.norm_sqr() + snr[k] * a(k, m).norm_sqr();
                        let c = b.conj() * (a(k, m) * (2.0 * snr[k]));
                        let x = c.re * w[level].re - c.im * w[level].im;
                        let gain = (mean + x).max(1.0);
                        *score = if products {
                            *score * gain
                        } else {
                            *score + gain.ln()
                        };
                    }
                }
                let mut best = 0;
                for level in 1..w.len() {
                    if scores[level] > scores[best] {
                        best = level;
                    }
                }
                let threshold = if products {
                    scores[current] * (1.0 + config.min_relative_gain)
                } else {
                    scores[current] + config.min_relative_gain.ln_1p()
                };
                if best != current && scores[best] > threshold {
                    indices[m] = best;
                    for k in 0..devices {
                        sums[k] = bases[k] + a(k, m) * w[best];
                    }
                    unchanged = 0;
                } else {
                    unchanged += 1;
                    if unchanged == elements {
                        return sweep;
                    }
                }
            }
        }
        config.max_sweeps
    }

    fn cn(rng: &mut ChaCha8Rng, sd: f64) -> Complex64 {
        Complex64::new(rng.random_range(-sd..sd), rng.random_range(-sd..sd))
    }

    /// The specialised paths (quarter-turn levels without products, loops
    /// unrolled for K <= 4, the margin test before the argmax, the stored
    /// current terms) make exactly the decisions of the plain algorithm:
    /// same indices and sweeps on random instances, every codebook up to
    /// 4 bits, 1 to 6 devices, products and log sums.
    #[test]
    fn specialised_paths_match_the_plain_algorithm() {
        let mut rng = ChaCha8Rng::seed_from_u64(41);
        for case in 0..600 {
            let devices = 1 + case % 6;
            let elements = [1, 2, 7, 30, 64][case / 6 % 5];
            let bits = 1 + (case / 30 % 4) as u32;
            let huge = case % 11 == 0;
            let direct: Vec<_> = (0..devices).map(|_| cn(&mut rng, 3.0)).collect();
            let cascaded: Vec<_> = (0..devices * elements).map(|_| cn(&mut rng, 1.0)).collect();
            let snr: Vec<f64> = (0..devices)
                .map(|_| {
                    if huge {
                        1e250
                    } else {
                        rng.random_range(0.01..2.0)
                    }
                })
                .collect();
            let problem = ProblemRef::new(&direct, &cascaded, &snr).unwrap();
            let codebook = Codebook::new(bits).unwrap();
            for max_sweeps in [1, 2, 100] {
                let config = BcdConfig {
                    init: BcdInit::Zeros,
                    max_sweeps,
                    ..BcdConfig::default()
                };
                let mut fast = vec![0; elements];
                let stats = Bcd::new(config)
                    .unwrap()
                    .solve_into(&problem, &codebook, &mut fast)
                    .unwrap();
                let mut plain = vec![0; elements];
                let sweeps = reference(&problem, &codebook, &config, &mut plain);
                assert_eq!(fast, plain, "case {case}, {max_sweeps} sweeps");
                assert_eq!(stats.sweeps, sweeps, "case {case}");
                let objective = problem.objective(&codebook, &plain).unwrap();
                assert_eq!(
                    stats.objective.to_bits(),
                    objective.to_bits(),
                    "case {case}"
                );
            }
        }
    }
}
