//! Exhaustive search over all `Q^M` configurations in reflected Gray-code
//! order, so consecutive configurations differ in one element by one level
//! and each step updates the `K` running sums in `O(K)`.

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::scoring::{LogSum, Product, Score, products_are_safe};
use crate::solver::check_len;
use crate::{Codebook, PhaseError, ProblemRef, SolveStats, Solver};

/// Steps between recomputing the running sums from scratch, so rounding
/// drift cannot build up over millions of updates.
const REFRESH_PERIOD: u64 = 1 << 12;

/// Configuration of [`Exhaustive`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExhaustiveConfig {
    /// Largest `Q^M` accepted; bigger problems are refused with
    /// [`PhaseError::TooManyConfigurations`].
    pub max_configurations: u64,
}

impl ExhaustiveConfig {
    /// Default limit: `2^24` configurations (about 1.7e7: `M = 12` at `b = 2`,
    /// `M = 8` at `b = 3`, `M = 24` at `b = 1`), a few hundred milliseconds
    /// per solve for small `K`.
    pub const DEFAULT_MAX_CONFIGURATIONS: u64 = 1 << 24;

    /// Largest `max_configurations` a config may ask for: `2^40` (about
    /// 1.1e12 configurations, `M = 20` at `b = 2`). The search allocates only
    /// `O(K + M)`, so the cap bounds time, not memory: at a few nanoseconds a
    /// configuration it is hours of one core, the most a research run would
    /// wait for a certified optimum. Past it the budget is surely a typo.
    pub const MAX_CONFIGURATIONS: u64 = 1 << 40;

    /// Checks `1 <= max_configurations <= MAX_CONFIGURATIONS`.
    ///
    /// ```
    /// use ris_uav_phase::{ExhaustiveConfig, PhaseError};
    /// ExhaustiveConfig::default().validate()?;
    /// let limit = ExhaustiveConfig::MAX_CONFIGURATIONS;
    /// let huge = ExhaustiveConfig { max_configurations: limit + 1 };
    /// assert!(huge.validate().is_err());
    /// assert!(ExhaustiveConfig { max_configurations: 0 }.validate().is_err());
    /// # Ok::<(), PhaseError>(())
    /// ```
    ///
    /// # Errors
    /// [`PhaseError::InvalidConfig`].
    pub fn validate(&self) -> Result<(), PhaseError> {
        if self.max_configurations == 0 {
            return Err(PhaseError::InvalidConfig {
                field: "max_configurations",
                value: "0".into(),
                expected: "at least 1",
            });
        }
        if self.max_configurations > Self::MAX_CONFIGURATIONS {
            return Err(PhaseError::InvalidConfig {
                field: "max_configurations",
                value: self.max_configurations.to_string(),
                expected: "at most ExhaustiveConfig::MAX_CONFIGURATIONS = 2^40 = 1099511627776",
            });
        }
        Ok(())
    }
}

impl Default for ExhaustiveConfig {
    /// [`ExhaustiveConfig::DEFAULT_MAX_CONFIGURATIONS`].
    fn default() -> Self {
        Self {
            max_configurations: Self::DEFAULT_MAX_CONFIGURATIONS,
        }
    }
}

/// The global optimum of eq. 16 for any `K`, by enumeration. Ties
/// keep the configuration met first. Owns its scratch.
#[derive(Debug, Clone, Default)]
pub struct Exhaustive {
    config: ExhaustiveConfig,
    gray: GrayCounter,
    sums: Vec<Complex64>,
}

impl Exhaustive {
    /// An exhaustive solver with a validated configuration.
    ///
    /// ```
    /// use num_complex::Complex64 as C;
    /// use ris_uav_phase::{Bcd, Codebook, Exhaustive, ExhaustiveConfig, ProblemRef, Solver};
    /// let direct = [C::new(0.2, 0.1), C::new(-0.3, 0.0)]; // two devices, three elements
    /// let cascaded = [C::new(0.5, 0.2), C::new(-0.1, 0.4), C::new(0.3, -0.3),
    ///                 C::new(0.2, 0.2), C::new(0.4, -0.1), C::new(-0.2, 0.1)];
    /// let problem = ProblemRef::new(&direct, &cascaded, &[10.0, 10.0])?;
    /// let codebook = Codebook::new(2)?;
    /// let mut exhaustive = Exhaustive::new(ExhaustiveConfig { max_configurations: 64 })?;
    /// let best = exhaustive.solve(&problem, &codebook)?;
    /// assert_eq!(best.stats.evaluations, 64); // Q^M = 4^3
    /// // The global optimum of eq. 16 is at least BCD's 1-flip local one.
    /// let local = Bcd::default().solve(&problem, &codebook)?;
    /// assert!(best.stats.objective >= local.stats.objective - 1e-12);
    /// # Ok::<(), ris_uav_phase::PhaseError>(())
    /// ```
    ///
    /// # Errors
    /// As [`ExhaustiveConfig::validate`].
    pub fn new(config: ExhaustiveConfig) -> Result<Self, PhaseError> {
        config.validate()?;
        Ok(Self {
            config,
            ..Self::default()
        })
    }

    /// The configuration.
    ///
    /// ```
    /// use ris_uav_phase::{Exhaustive, ExhaustiveConfig};
    /// let config = ExhaustiveConfig { max_configurations: 1 << 10 };
    /// assert_eq!(Exhaustive::new(config)?.config(), &config);
    /// # Ok::<(), ris_uav_phase::PhaseError>(())
    /// ```
    pub fn config(&self) -> &ExhaustiveConfig {
        &self.config
    }

    fn score<S: Score>(&self, snr: &[f64]) -> f64 {
        self.sums.iter().zip(snr).fold(S::NEUTRAL, |acc, (sum, s)| {
            S::fold(acc, 1.0 + s * sum.norm_sqr())
        })
    }

    fn refresh(&mut self, problem: &ProblemRef<'_>, codebook: &Codebook) {
        for (k, sum) in self.sums.iter_mut().enumerate() {
            *sum = problem.combined(k, codebook, &self.gray.digits);
        }
    }

    fn run<S: Score>(&mut self, problem: &ProblemRef<'_>, codebook: &Codebook, best: &mut [usize]) {
        let elements = problem.elements();
        let steps = codebook.steps();
        self.refresh(problem, codebook);
        let mut best_score = self.score::<S>(problem.snr_scale());
        best.copy_from_slice(&self.gray.digits);
        let mut count: u64 = 0;
        while let Some((element, old, new)) = self.gray.advance() {
            count += 1;
            if count.is_multiple_of(REFRESH_PERIOD) {
                self.refresh(problem, codebook);
            } else {
                let delta = if new > old { steps[old] } else { -steps[new] };
                for (k, sum) in self.sums.iter_mut().enumerate() {
                    *sum += problem.cascaded()[k * elements + element] * delta;
                }
            }
            let score = self.score::<S>(problem.snr_scale());
            if score > best_score {
                best_score = score;
                best.copy_from_slice(&self.gray.digits);
            }
        }
    }
}

impl Solver for Exhaustive {
    fn name(&self) -> &'static str {
        "exhaustive"
    }

    fn solve_into(
        &mut self,
        problem: &ProblemRef<'_>,
        codebook: &Codebook,
        indices: &mut [usize],
    ) -> Result<SolveStats, PhaseError> {
        check_len(problem, indices)?;
        let levels = codebook.levels();
        let elements = problem.elements();
        let too_many = PhaseError::TooManyConfigurations {
            levels,
            elements,
            limit: self.config.max_configurations,
        };
        let total = u32::try_from(elements)
            .ok()
            .and_then(|m| (levels as u64).checked_pow(m))
            .ok_or_else(|| too_many.clone())?;
        if total > self.config.max_configurations {
            return Err(too_many);
        }
        self.gray.reset(elements, levels);
        self.sums
            .resize(problem.devices(), Complex64::new(0.0, 0.0));
        if products_are_safe(problem) {
            self.run::<Product>(problem, codebook, indices);
        } else {
            self.run::<LogSum>(problem, codebook, indices);
        }
        Ok(SolveStats {
            objective: problem.objective_unchecked(codebook, indices),
            sweeps: 0,
            evaluations: total,
            converged: true,
        })
    }
}

/// The `Q`-ary reflected Gray code over `M` digits: starting from all zeros,
/// each step moves one digit by +1 or -1, and the `Q^M - 1` steps visit every
/// configuration once. A digit runs 0, 1, .., Q-1 and back; when it would
/// leave the range it reverses and the next digit moves instead.
#[derive(Debug, Clone, Default)]
struct GrayCounter {
    digits: Vec<usize>,
    rising: Vec<bool>,
    levels: usize,
}

impl GrayCounter {
    fn reset(&mut self, elements: usize, levels: usize) {
        self.digits.clear();
        self.digits.resize(elements, 0);
        self.rising.clear();
        self.rising.resize(elements, true);
        self.levels = levels;
    }

    /// Moves to the next configuration; returns `(digit, old, new)`, or
    /// `None` once all configurations have been visited.
    fn advance(&mut self) -> Option<(usize, usize, usize)> {
        for (j, (digit, rising)) in self
            .digits
            .iter_mut()
            .zip(self.rising.iter_mut())
            .enumerate()
        {
            let old = *digit;
            if *rising && old + 1 < self.levels {
                *digit = old + 1;
                return Some((j, old, old + 1));
            }
            if !*rising && old > 0 {
                *digit = old - 1;
                return Some((j, old, old - 1));
            }
            *rising = !*rising;
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    #[test]
    fn gray_code_visits_every_configuration_once_with_unit_steps() {
        for (elements, levels) in [(1, 2), (3, 2), (2, 4), (3, 4), (4, 3), (2, 8), (0, 4)] {
            let mut gray = GrayCounter::default();
            gray.reset(elements, levels);
            let mut seen = HashSet::new();
            seen.insert(gray.digits.clone());
            let mut previous = gray.digits.clone();
            while let Some((j, old, new)) = gray.advance() {
                assert_eq!(previous[j], old);
                assert_eq!(old.abs_diff(new), 1);
                assert!(new < levels);
                let changed: Vec<_> = (0..elements)
                    .filter(|&i| previous[i] != gray.digits[i])
                    .collect();
                assert_eq!(changed, vec![j]);
                assert!(
                    seen.insert(gray.digits.clone()),
                    "repeated {:?}",
                    gray.digits
                );
                previous.clone_from(&gray.digits);
            }
            assert_eq!(seen.len(), levels.pow(elements as u32));
        }
    }

    #[test]
    fn config_validation() {
        assert!(
            Exhaustive::new(ExhaustiveConfig {
                max_configurations: 0
            })
            .is_err()
        );
        assert!(Exhaustive::new(ExhaustiveConfig::default()).is_ok());
    }
}
