//! The solver interface shared by every algorithm.

use crate::{Codebook, PhaseError, ProblemRef};

/// What a solve reports besides the indices.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveStats {
    /// The objective `f(q)` of eq. 16 at the returned indices, in
    /// bit/s/Hz, recomputed from scratch (not the solver's running value).
    pub objective: f64,
    /// Full passes over the `M` elements (BCD: sweeps begun, the last being
    /// the one that changed nothing; `0` for the non-iterative solvers).
    pub sweeps: usize,
    /// Candidate configurations scored. BCD: `Q` per element update;
    /// exhaustive: `Q^M`; exact single-user: `M Q + 1` arcs; random and
    /// quantised alignment: 1.
    pub evaluations: u64,
    /// `true` when the solver finished by its own rule: BCD met its stopping
    /// rule (a sweep changed nothing) rather than its `max_sweeps` cap; the
    /// other solvers always finish.
    pub converged: bool,
}

/// Indices and statistics of one solve (the allocating form).
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// Phase index `q_m` in `0..Q` for each RIS element.
    pub indices: Vec<usize>,
    /// Objective and statistics.
    pub stats: SolveStats,
}

/// A discrete phase optimiser for eq. 16.
///
/// Design: a solver value owns its configuration *and* its scratch buffers.
/// Scratch grows to the largest problem seen and is then reused, so
/// [`Solver::solve_into`] allocates nothing once warm: keep one solver per
/// thread (or per environment) and call it every slot. The indices are
/// written into a caller buffer of length `M`; solvers that can start from a
/// given point (BCD with [`crate::BcdInit::Given`]) read it on entry.
/// [`Solver::solve`] is the convenient allocating wrapper (it starts from a
/// buffer of zeros).
pub trait Solver {
    /// A short name for reports ("bcd", "exhaustive", ...).
    fn name(&self) -> &'static str;

    /// Solves `problem` over `codebook`, writing the chosen index of every
    /// element into `indices` (length `M`).
    ///
    /// # Errors
    /// [`PhaseError::IndicesLength`] if `indices.len() != M`, and whatever the
    /// particular solver refuses (too many devices or configurations, an
    /// out-of-range start or device).
    fn solve_into(
        &mut self,
        problem: &ProblemRef<'_>,
        codebook: &Codebook,
        indices: &mut [usize],
    ) -> Result<SolveStats, PhaseError>;

    /// [`Solver::solve_into`], then every device's rate
    /// `log2(1 + s_k |h_d[k] + sum_m a[k][m] w_{q_m}|^2)` (eq. 8's SNR) at the
    /// chosen indices into `rates` (length `K`): bit for bit what
    /// [`ProblemRef::rates_into`] gives for them. [`crate::Bcd`] ends with
    /// the combined coefficients in hand and takes the rates from them
    /// instead of summing them again.
    ///
    /// # Errors
    /// [`PhaseError::RatesLength`] if `rates.len() != K` (checked before
    /// solving), and as [`Solver::solve_into`].
    ///
    /// ```
    /// use num_complex::Complex64 as C;
    /// use ris_uav_phase::{Bcd, Codebook, Exhaustive, ProblemRef, Solver};
    /// let direct = [C::new(0.2, 0.1), C::new(-0.3, 0.0)]; // two devices, three elements
    /// let cascaded = [C::new(0.5, 0.2), C::new(-0.1, 0.4), C::new(0.3, -0.3),
    ///                 C::new(0.2, 0.2), C::new(0.4, -0.1), C::new(-0.2, 0.1)];
    /// let problem = ProblemRef::new(&direct, &cascaded, &[10.0, 10.0])?;
    /// let codebook = Codebook::new(2)?;
    /// let bcd: Box<dyn Solver> = Box::new(Bcd::default());
    /// for mut solver in [bcd, Box::new(Exhaustive::default())] {
    ///     let (mut indices, mut rates, mut check) = ([0; 3], [0.0; 2], [0.0; 2]);
    ///     let stats = solver.solve_with_rates(&problem, &codebook, &mut indices, &mut rates)?;
    ///     problem.rates_into(&codebook, &indices, &mut check)?;
    ///     assert_eq!(rates, check, "{}", solver.name()); // bit for bit
    ///     assert!((rates[0] + rates[1] - stats.objective).abs() < 1e-12); // eq. 16 sums the rates
    /// }
    /// # Ok::<(), ris_uav_phase::PhaseError>(())
    /// ```
    fn solve_with_rates(
        &mut self,
        problem: &ProblemRef<'_>,
        codebook: &Codebook,
        indices: &mut [usize],
        rates: &mut [f64],
    ) -> Result<SolveStats, PhaseError> {
        check_rates_len(problem, rates)?;
        let stats = self.solve_into(problem, codebook, indices)?;
        problem.rates_into(codebook, indices, rates)?;
        Ok(stats)
    }

    /// Allocating form of [`Solver::solve_into`], starting from all-zero
    /// indices.
    ///
    /// # Errors
    /// As [`Solver::solve_into`].
    fn solve(
        &mut self,
        problem: &ProblemRef<'_>,
        codebook: &Codebook,
    ) -> Result<Solution, PhaseError> {
        let mut indices = vec![0; problem.elements()];
        let stats = self.solve_into(problem, codebook, &mut indices)?;
        Ok(Solution { indices, stats })
    }
}

/// Rejects a rates buffer whose length is not the device count.
pub(crate) fn check_rates_len(problem: &ProblemRef<'_>, rates: &[f64]) -> Result<(), PhaseError> {
    if rates.len() == problem.devices() {
        Ok(())
    } else {
        Err(PhaseError::RatesLength {
            expected: problem.devices(),
            got: rates.len(),
        })
    }
}

/// Rejects an output buffer of the wrong length.
pub(crate) fn check_len(problem: &ProblemRef<'_>, indices: &[usize]) -> Result<(), PhaseError> {
    if indices.len() == problem.elements() {
        Ok(())
    } else {
        Err(PhaseError::IndicesLength {
            expected: problem.elements(),
            got: indices.len(),
        })
    }
}
