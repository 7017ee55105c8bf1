//! Uniformly random phases: the paper's "Random Theta" baseline.

use rand::Rng;

use crate::solver::check_len;
use crate::{Codebook, PhaseError, ProblemRef, SolveStats, Solver};

/// Draws every index uniformly from `0..Q` with the caller's RNG. Pass an
/// owned RNG or `&mut rng` (which is itself an `Rng`); the same seed gives
/// the same phases.
#[derive(Debug, Clone)]
pub struct RandomPhases<R> {
    rng: R,
}

impl<R: Rng> RandomPhases<R> {
    /// Random phases drawn from `rng`.
    pub fn new(rng: R) -> Self {
        Self { rng }
    }

    /// The RNG, e.g. to copy its state.
    pub fn rng(&self) -> &R {
        &self.rng
    }

    /// The RNG, e.g. to reseed it.
    pub fn rng_mut(&mut self) -> &mut R {
        &mut self.rng
    }

    /// Gives the RNG back.
    pub fn into_inner(self) -> R {
        self.rng
    }
}

impl<R: Rng> Solver for RandomPhases<R> {
    fn name(&self) -> &'static str {
        "random"
    }

    fn solve_into(
        &mut self,
        problem: &ProblemRef<'_>,
        codebook: &Codebook,
        indices: &mut [usize],
    ) -> Result<SolveStats, PhaseError> {
        check_len(problem, indices)?;
        let levels = codebook.levels();
        for q in indices.iter_mut() {
            *q = self.rng.random_range(0..levels);
        }
        Ok(SolveStats {
            objective: problem.objective_unchecked(codebook, indices),
            sweeps: 0,
            evaluations: 1,
            converged: true,
        })
    }
}
