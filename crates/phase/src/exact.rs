//! The exact single-device optimum, after Ren, Shen, Li, Chen, Luo, "A Linear
//! Time Algorithm for the Optimal Discrete IRS Beamforming" (arXiv
//! 2211.04704).
//!
//! For `K = 1`, maximising `log2(1 + s |h_0 + sum_m a_m w_{q_m}|^2)` is
//! maximising `|S(q)|`, `S(q) = h_0 + sum_m a_m w_{q_m}`.
//!
//! *Why the optimum is on one of `M Q` arcs.* For a direction `psi`, let
//! `q(psi)` pick for every element the level maximising
//! `Re(a_m w_q e^{-j psi})`. For any configuration `q` with `psi = arg S(q)`,
//! `|S(q(psi))| >= Re(S(q(psi)) e^{-j psi}) >= Re(S(q) e^{-j psi}) = |S(q)|`,
//! so the best of the configurations `q(psi)`, `psi` in `[0, 2 pi)`, is
//! optimal (with or without `h_0`). Element `m`'s choice moves up one level
//! each time `psi` crosses `arg(a_m) + (2 l + 1) pi / Q`, `l = 0..Q-1`: `Q`
//! equally spaced breakpoints, so `q(psi)` is constant on at most `M Q` arcs.
//!
//! *Algorithm.* In units of `2 pi / Q` the breakpoints of element `m` are
//! `u_m + l` with `u_m = frac(arg(a_m) Q / (2 pi) + 1/2)`; sorting the `M`
//! offsets `u_m` once orders all `M Q` breakpoints (`Q` rounds of the same
//! order), in `O(M log M + M Q)`. Starting from `q(0)`, each breakpoint
//! steps one element up a level and `S` by `a_m (w_{q+1} - w_q)`: `O(1)`.
//! Every configuration passed is scored by `|S|^2` and the best is rebuilt
//! from its position in the sweep. Coincident breakpoints are harmless: the
//! configurations between them are also scored, and each arc's own
//! configuration is reached after its last breakpoint.

use crate::solver::check_len;
use crate::{Codebook, PhaseError, ProblemRef, SolveStats, Solver};

/// The global optimum for one device, in `O(M log M + M Q)`. Ties keep the
/// configuration met first in the sweep. Owns its scratch (the sorted
/// breakpoint offsets and two index buffers of length `M`).
#[derive(Debug, Clone, Default)]
pub struct ExactSingleUser {
    breakpoints: Vec<(f64, usize)>,
    start: Vec<usize>,
    current: Vec<usize>,
}

impl ExactSingleUser {
    /// A solver with empty scratch.
    pub fn new() -> Self {
        Self::default()
    }
}

impl Solver for ExactSingleUser {
    fn name(&self) -> &'static str {
        "exact-single-user"
    }

    fn solve_into(
        &mut self,
        problem: &ProblemRef<'_>,
        codebook: &Codebook,
        indices: &mut [usize],
    ) -> Result<SolveStats, PhaseError> {
        check_len(problem, indices)?;
        if problem.devices() != 1 {
            return Err(PhaseError::SingleUserOnly {
                solver: self.name(),
                devices: problem.devices(),
            });
        }
        let terms = problem.cascaded();
        let levels = codebook.levels();
        let w = codebook.weights();
        let steps = codebook.steps();
        let per_radian = levels as f64 / std::f64::consts::TAU;

        self.breakpoints.clear();
        self.start.clear();
        let mut sum = problem.direct()[0];
        for (m, a) in terms.iter().enumerate() {
            let x = a.im.atan2(a.re) * per_radian + 0.5;
            let mut whole = x.floor();
            let mut offset = x - whole;
            if offset >= 1.0 {
                offset -= 1.0;
                whole += 1.0;
            }
            // q(0) = -floor(x) mod Q; |whole| <= Q / 2 + 1, so the cast is exact.
            let q0 = (-(whole as i64)).rem_euclid(levels as i64) as usize;
            self.start.push(q0);
            self.breakpoints.push((offset, m));
            sum += a * w[q0];
        }
        self.breakpoints
            .sort_unstable_by(|x, y| x.0.total_cmp(&y.0));
        self.current.clear();
        self.current.extend_from_slice(&self.start);

        let mut best = sum.norm_sqr();
        let mut best_at = None;
        for round in 0..levels {
            for (position, &(_, m)) in self.breakpoints.iter().enumerate() {
                let q = self.current[m];
                sum += terms[m] * steps[q];
                self.current[m] = if q + 1 == levels { 0 } else { q + 1 };
                let value = sum.norm_sqr();
                if value > best {
                    best = value;
                    best_at = Some((round, position));
                }
            }
        }

        match best_at {
            None => indices.copy_from_slice(&self.start),
            Some((round, last)) => {
                for (position, &(_, m)) in self.breakpoints.iter().enumerate() {
                    let passed = round + usize::from(position <= last);
                    indices[m] = (self.start[m] + passed) % levels;
                }
            }
        }
        Ok(SolveStats {
            objective: problem.objective_unchecked(codebook, indices),
            sweeps: 0,
            evaluations: (terms.len() * levels) as u64 + 1,
            converged: true,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_complex::Complex64;

    #[test]
    fn refuses_several_devices() {
        let direct = [Complex64::new(1.0, 0.0); 2];
        let cascaded = [Complex64::new(1.0, 0.0); 4];
        let p = ProblemRef::new(&direct, &cascaded, &[1.0, 1.0]).unwrap();
        let cb = Codebook::new(2).unwrap();
        assert_eq!(
            ExactSingleUser::new().solve(&p, &cb).unwrap_err(),
            PhaseError::SingleUserOnly {
                solver: "exact-single-user",
                devices: 2
            }
        );
    }

    #[test]
    fn hand_example_aligns_with_direct_term() {
        // h_0 = 1; a = (j, -1): best is q = (3, 2) giving 1 + 1 + 1 = 3.
        let direct = [Complex64::new(1.0, 0.0)];
        let cascaded = [Complex64::new(0.0, 1.0), Complex64::new(-1.0, 0.0)];
        let p = ProblemRef::new(&direct, &cascaded, &[1.0]).unwrap();
        let cb = Codebook::new(2).unwrap();
        let sol = ExactSingleUser::new().solve(&p, &cb).unwrap();
        assert_eq!(sol.indices, vec![3, 2]);
        assert!((sol.stats.objective - 10f64.log2()).abs() < 1e-12);
    }
}
