//! Quantised continuous alignment for one device: the continuous optimum of
//! `|h_d + sum_m a_m e^{j theta_m}|` puts every term in phase with `h_d`;
//! rounding each phase to the codebook gives a cheap baseline and a BCD start.

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::solver::check_len;
use crate::{Codebook, PhaseError, ProblemRef, SolveStats, Solver};

/// Which device the alignment serves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
#[non_exhaustive]
pub enum AlignTo {
    /// The device with the largest aligned SNR `s_k (|h_d[k]| + sum_m |a[k][m]|)^2`
    /// (ties: lowest index). For `K = 1` this is device 0.
    #[default]
    Strongest,
    /// A given device index.
    Device(usize),
}

impl AlignTo {
    /// The device index this target picks in `problem`.
    ///
    /// ```
    /// use num_complex::Complex64 as C;
    /// use ris_uav_phase::{AlignTo, PhaseError, ProblemRef};
    /// // One element; aligned SNRs (1 + 0.5)^2 = 2.25 and (0.1 + 2)^2 = 4.41.
    /// let direct = [C::new(1.0, 0.0), C::new(0.1, 0.0)];
    /// let cascaded = [C::new(0.5, 0.0), C::new(0.0, 2.0)];
    /// let problem = ProblemRef::new(&direct, &cascaded, &[1.0, 1.0])?;
    /// assert_eq!(AlignTo::Strongest.resolve(&problem)?, 1);
    /// assert_eq!(AlignTo::Device(0).resolve(&problem)?, 0);
    /// let missing = AlignTo::Device(2).resolve(&problem);
    /// assert_eq!(missing, Err(PhaseError::DeviceOutOfRange { device: 2, devices: 2 }));
    /// # Ok::<(), PhaseError>(())
    /// ```
    ///
    /// # Errors
    /// [`PhaseError::DeviceOutOfRange`] for `Device(k)` with `k >= K`.
    pub fn resolve(self, problem: &ProblemRef<'_>) -> Result<usize, PhaseError> {
        match self {
            Self::Device(device) if device < problem.devices() => Ok(device),
            Self::Device(device) => Err(PhaseError::DeviceOutOfRange {
                device,
                devices: problem.devices(),
            }),
            Self::Strongest => Ok(strongest_device(problem)),
        }
    }
}

fn strongest_device(problem: &ProblemRef<'_>) -> usize {
    let m = problem.elements();
    let mut best = 0;
    let mut best_gain = f64::NEG_INFINITY;
    for (k, (h, s)) in problem.direct().iter().zip(problem.snr_scale()).enumerate() {
        let row = &problem.cascaded()[k * m..(k + 1) * m];
        let amplitude = row.chunks(8).fold(abs(*h), |acc, chunk| {
            // Moduli first, then the in-order sum: the square roots of a
            // chunk are independent, so they can be computed side by side.
            let mut moduli = [0.0; 8];
            for (modulus, a) in moduli.iter_mut().zip(chunk) {
                *modulus = abs(*a);
            }
            moduli[..chunk.len()].iter().fold(acc, |acc, r| acc + r)
        });
        let gain = s * amplitude * amplitude;
        if gain > best_gain {
            best = k;
            best_gain = gain;
        }
    }
    best
}

/// `|z|` without `hypot` (coefficients are validated finite; speed matters).
#[inline]
fn abs(z: Complex64) -> f64 {
    z.norm_sqr().sqrt()
}

/// Writes the quantised alignment for `device` into `indices`: each term
/// `a_m w_q` is rotated to the codebook level nearest the direction of
/// `h_d[device]`; if `h_d[device] = 0` the direction is that of the strongest
/// term (any common direction is continuously optimal then, and that choice
/// puts the largest term exactly on it).
pub(crate) fn align_into(
    problem: &ProblemRef<'_>,
    codebook: &Codebook,
    device: usize,
    indices: &mut [usize],
) {
    let m = problem.elements();
    let row = &problem.cascaded()[device * m..(device + 1) * m];
    let direct = problem.direct()[device];
    let reference = if direct.norm_sqr() > 0.0 {
        direct
    } else {
        row.iter()
            .copied()
            .fold(Complex64::new(0.0, 0.0), |best, a| {
                if a.norm_sqr() > best.norm_sqr() {
                    a
                } else {
                    best
                }
            })
    };
    let reference = reference.conj();
    for (q, a) in indices.iter_mut().zip(row) {
        *q = codebook.best_rotation(a * reference);
    }
}

/// The quantised continuous optimum for one device (see [`AlignTo`]).
///
/// Bound: each term's phase error is at most `pi / Q`, so the chosen device
/// gets `|h_d + sum_m a_m w_{q_m}| >= cos(pi / Q) (|h_d| + sum_m |a_m|)`,
/// i.e. within `cos^2(pi / Q)` of the continuous optimum's SNR.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuantisedAlignment {
    /// Device whose link is aligned.
    pub target: AlignTo,
}

impl QuantisedAlignment {
    /// Aligns for `target`.
    ///
    /// ```
    /// use num_complex::Complex64 as C;
    /// use ris_uav_phase::{AlignTo, Codebook, ProblemRef, QuantisedAlignment, Solver};
    /// let direct = [C::new(1.0, 0.0)];
    /// let cascaded = [C::from_polar(1.0, 0.3), C::from_polar(2.0, -2.0), C::from_polar(0.5, 1.0)];
    /// let problem = ProblemRef::new(&direct, &cascaded, &[1.0])?;
    /// let mut align = QuantisedAlignment::new(AlignTo::Device(0));
    /// let solution = align.solve(&problem, &Codebook::new(2)?)?;
    /// // Within cos^2(pi/Q) of the continuous optimum |h_d| + sum |a_m| = 4.5 (eq. 8).
    /// let bound = (std::f64::consts::PI / 4.0).cos().powi(2) * 4.5f64.powi(2);
    /// assert!(solution.stats.objective >= (1.0 + bound).log2());
    /// # Ok::<(), ris_uav_phase::PhaseError>(())
    /// ```
    pub fn new(target: AlignTo) -> Self {
        Self { target }
    }
}

impl Solver for QuantisedAlignment {
    fn name(&self) -> &'static str {
        "quantised-alignment"
    }

    fn solve_into(
        &mut self,
        problem: &ProblemRef<'_>,
        codebook: &Codebook,
        indices: &mut [usize],
    ) -> Result<SolveStats, PhaseError> {
        check_len(problem, indices)?;
        let device = self.target.resolve(problem)?;
        align_into(problem, codebook, device, indices);
        Ok(SolveStats {
            objective: problem.objective_unchecked(codebook, indices),
            sweeps: 0,
            evaluations: 1,
            converged: true,
        })
    }
}
