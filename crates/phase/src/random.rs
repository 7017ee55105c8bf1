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
    ///
    /// ```
    /// use num_complex::Complex64 as C;
    /// use rand::SeedableRng;
    /// use rand_chacha::ChaCha8Rng;
    /// use ris_uav_phase::{Codebook, ProblemRef, RandomPhases, Solver};
    /// let cascaded = [C::new(0.3, 0.4); 16];
    /// let direct = [C::new(1.0, 0.0)];
    /// let problem = ProblemRef::new(&direct, &cascaded, &[1.0])?;
    /// let codebook = Codebook::new(3)?;
    /// let a = RandomPhases::new(ChaCha8Rng::seed_from_u64(5)).solve(&problem, &codebook)?;
    /// let b = RandomPhases::new(ChaCha8Rng::seed_from_u64(5)).solve(&problem, &codebook)?;
    /// assert_eq!(a, b); // same seed, same phases
    /// assert!(a.indices.iter().all(|&q| codebook.contains(q)));
    /// assert_eq!(a.stats.objective, problem.objective(&codebook, &a.indices)?);
    /// # Ok::<(), ris_uav_phase::PhaseError>(())
    /// ```
    pub fn new(rng: R) -> Self {
        Self { rng }
    }

    /// The RNG, e.g. to copy its state.
    ///
    /// ```
    /// use num_complex::Complex64 as C;
    /// use rand::SeedableRng;
    /// use ris_uav_phase::{Codebook, ProblemRef, RandomPhases, Solver};
    /// let cascaded = [C::new(0.3, 0.4); 16];
    /// let direct = [C::new(1.0, 0.0)];
    /// let problem = ProblemRef::new(&direct, &cascaded, &[1.0])?;
    /// let codebook = Codebook::new(2)?;
    /// let mut random = RandomPhases::new(rand_chacha::ChaCha8Rng::seed_from_u64(1));
    /// random.solve(&problem, &codebook)?;
    /// let saved = random.rng().clone(); // the state before the second draw
    /// let second = random.solve(&problem, &codebook)?;
    /// assert_eq!(RandomPhases::new(saved).solve(&problem, &codebook)?, second);
    /// # Ok::<(), ris_uav_phase::PhaseError>(())
    /// ```
    pub fn rng(&self) -> &R {
        &self.rng
    }

    /// The RNG, e.g. to reseed it.
    ///
    /// ```
    /// use num_complex::Complex64 as C;
    /// use rand::SeedableRng;
    /// use rand_chacha::ChaCha8Rng;
    /// use ris_uav_phase::{Codebook, ProblemRef, RandomPhases, Solver};
    /// let cascaded = [C::new(0.3, 0.4); 16];
    /// let direct = [C::new(1.0, 0.0)];
    /// let problem = ProblemRef::new(&direct, &cascaded, &[1.0])?;
    /// let codebook = Codebook::new(2)?;
    /// let mut random = RandomPhases::new(ChaCha8Rng::seed_from_u64(1));
    /// let first = random.solve(&problem, &codebook)?;
    /// *random.rng_mut() = ChaCha8Rng::seed_from_u64(1); // reseed: the draws repeat
    /// assert_eq!(random.solve(&problem, &codebook)?, first);
    /// # Ok::<(), ris_uav_phase::PhaseError>(())
    /// ```
    pub fn rng_mut(&mut self) -> &mut R {
        &mut self.rng
    }

    /// Gives the RNG back.
    ///
    /// ```
    /// use num_complex::Complex64 as C;
    /// use rand::SeedableRng;
    /// use rand_chacha::ChaCha8Rng;
    /// use ris_uav_phase::{Codebook, ProblemRef, RandomPhases, Solver};
    /// let cascaded = [C::new(0.3, 0.4); 4];
    /// let direct = [C::new(1.0, 0.0)];
    /// let problem = ProblemRef::new(&direct, &cascaded, &[1.0])?;
    /// let mut random = RandomPhases::new(ChaCha8Rng::seed_from_u64(1));
    /// assert_eq!(random.rng(), &ChaCha8Rng::seed_from_u64(1));
    /// random.solve(&problem, &Codebook::new(2)?)?;
    /// // The phases were drawn from this RNG, so it has moved on.
    /// assert_ne!(random.into_inner(), ChaCha8Rng::seed_from_u64(1));
    /// # Ok::<(), ris_uav_phase::PhaseError>(())
    /// ```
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
