//! Discrete RIS phase optimisation on plain complex coefficients.
//!
//! For `K` scheduled devices with direct terms `h_d[k]`, cascaded
//! coefficients `a[k][m]` (`K x M`, from any channel simulator) and SNR scales
//! `s_k = P / sigma^2`, choose one codebook level `q_m` per RIS element to
//! maximise the BCD objective of the paper (eq. 16, built on
//! the SNR of eq. 8):
//!
//! ```text
//! f(q) = sum_k log2(1 + s_k |h_d[k] + sum_m a[k][m] w_{q_m}|^2),
//! w_q = exp(j 2 pi q / Q), Q = 2^b.
//! ```
//!
//! ```
//! use num_complex::Complex64 as C;
//! use ris_uav_phase::{Bcd, Codebook, ExactSingleUser, ProblemRef, Solver};
//!
//! // One device, direct term 1, three elements whose terms point along
//! // j, -1 and -j: the best 2-bit phases turn all of them onto +1.
//! let direct = [C::new(1.0, 0.0)];
//! let cascaded = [C::new(0.0, 1.0), C::new(-1.0, 0.0), C::new(0.0, -1.0)];
//! let snr = [1.0];
//! let problem = ProblemRef::new(&direct, &cascaded, &snr)?;
//! let codebook = Codebook::new(2)?; // w = 1, j, -1, -j
//!
//! let mut bcd = Bcd::default();
//! let mut indices = [0; 3];
//! let stats = bcd.solve_into(&problem, &codebook, &mut indices)?;
//! assert_eq!(indices, [3, 2, 1]);
//! assert!((stats.objective - 17f64.log2()).abs() < 1e-12); // |1 + 3|^2 = 16
//! assert!(stats.converged);
//!
//! // The exact single-device optimum agrees.
//! let exact = ExactSingleUser::new().solve(&problem, &codebook)?;
//! assert_eq!(exact.indices, vec![3, 2, 1]);
//! # Ok::<(), ris_uav_phase::PhaseError>(())
//! ```
//!
//! # Solvers
//!
//! All implement [`Solver`]; each owns reusable scratch, so
//! [`Solver::solve_into`] allocates nothing once warm.
//!
//! | solver | optimum | cost per solve |
//! |---|---|---|
//! | [`Bcd`] (Algorithm 2 of the paper) | 1-flip local | `O(V M Q K)`, `V` sweeps |
//! | [`Exhaustive`] (Gray-code order) | global | `O(Q^M K)` |
//! | [`ExactSingleUser`] (Ren et al. 2022) | global, `K = 1` | `O(M log M + M Q)` |
//! | [`QuantisedAlignment`] | within `cos^2(pi/Q)` of the continuous SNR, one device | `O(M Q)` |
//! | [`RandomPhases`] (the paper's "Random Theta") | none | `O(M + K M)` |
//!
//! [docs/phase-optimisation.md](https://github.com/ris-uav/ris-uav/blob/main/docs/phase-optimisation.md) reports how
//! far BCD is from the optimum.

mod alignment;
mod bcd;
mod codebook;
mod error;
mod exact;
mod exhaustive;
mod problem;
mod random;
mod scoring;
mod solver;

pub use alignment::{AlignTo, QuantisedAlignment};
pub use bcd::{Bcd, BcdConfig, BcdInit, simd_kernel};
pub use codebook::{Codebook, MAX_BITS};
pub use error::PhaseError;
pub use exact::ExactSingleUser;
pub use exhaustive::{Exhaustive, ExhaustiveConfig};
pub use problem::{Problem, ProblemRef};
pub use random::RandomPhases;
pub use solver::{Solution, SolveStats, Solver};

/// The crate README's example, compiled and run as a doctest so it stays true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
