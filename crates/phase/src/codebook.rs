//! The discrete phase set `Omega = {0, 2 pi/Q, ..., 2 pi (Q-1)/Q}`, `Q = 2^b`
//! (the phase constraint of problem P1, eq. 11, and of eq. 16).

use num_complex::Complex64;

use crate::PhaseError;

/// Largest supported resolution in bits (`Q = 256` levels).
pub const MAX_BITS: u32 = 8;

/// A uniform `b`-bit phase codebook: level `q` is the reflection coefficient
/// `w_q = exp(j 2 pi q / Q)`, `Q = 2^b`.
///
/// The table is built from its first quadrant by exact rotations, so
/// `w_{q + Q/2} = -w_q` and `w_{q + Q/4} = j w_q` hold bit for bit and
/// `w_0 = 1`, `w_{Q/4} = j` are exact (for `b = 2` the codebook is exactly
/// `{1, j, -1, -j}`). The solvers rely on the half-turn symmetry.
#[derive(Debug, Clone, PartialEq)]
pub struct Codebook {
    bits: u32,
    weights: Vec<Complex64>,
    steps: Vec<Complex64>,
}

impl Codebook {
    /// The codebook for `bits` in `1..=8`.
    ///
    /// # Errors
    /// [`PhaseError::CodebookBits`] outside that range.
    pub fn new(bits: u32) -> Result<Self, PhaseError> {
        if !(1..=MAX_BITS).contains(&bits) {
            return Err(PhaseError::CodebookBits { bits });
        }
        let levels = 1usize << bits;
        let mut weights = vec![Complex64::new(0.0, 0.0); levels];
        if levels == 2 {
            weights[0] = Complex64::new(1.0, 0.0);
            weights[1] = Complex64::new(-1.0, 0.0);
        } else {
            let quarter = levels / 4;
            for q in 0..quarter {
                let phase = std::f64::consts::TAU * q as f64 / levels as f64;
                let w = if q == 0 {
                    Complex64::new(1.0, 0.0)
                } else {
                    Complex64::new(phase.cos(), phase.sin())
                };
                weights[q] = w;
                weights[q + quarter] = Complex64::new(-w.im, w.re);
                weights[q + 2 * quarter] = -w;
                weights[q + 3 * quarter] = Complex64::new(w.im, -w.re);
            }
        }
        let steps = (0..levels)
            .map(|q| weights[(q + 1) % levels] - weights[q])
            .collect();
        Ok(Self {
            bits,
            weights,
            steps,
        })
    }

    /// Resolution `b` in bits.
    ///
    /// ```
    /// use ris_uav_phase::Codebook;
    /// assert_eq!(Codebook::new(3)?.bits(), 3);
    /// assert!(Codebook::new(0).is_err() && Codebook::new(9).is_err());
    /// # Ok::<(), ris_uav_phase::PhaseError>(())
    /// ```
    pub fn bits(&self) -> u32 {
        self.bits
    }

    /// Number of levels `Q = 2^b`.
    ///
    /// ```
    /// use ris_uav_phase::Codebook;
    /// for b in 1..=8 {
    ///     assert_eq!(Codebook::new(b)?.levels(), 1 << b);
    /// }
    /// # Ok::<(), ris_uav_phase::PhaseError>(())
    /// ```
    pub fn levels(&self) -> usize {
        self.weights.len()
    }

    /// Whether `index` is a level of this codebook (`index < Q`).
    ///
    /// ```
    /// use ris_uav_phase::Codebook;
    /// let codebook = Codebook::new(3)?; // Q = 8
    /// assert!(codebook.contains(0) && codebook.contains(7));
    /// assert!(!codebook.contains(8));
    /// # Ok::<(), ris_uav_phase::PhaseError>(())
    /// ```
    pub fn contains(&self, index: usize) -> bool {
        index < self.levels()
    }

    /// Phase `theta_q = 2 pi q / Q` of level `q`, in radians, or `None` if
    /// `q >= Q`.
    ///
    /// ```
    /// use std::f64::consts::{FRAC_PI_2, PI};
    /// use ris_uav_phase::Codebook;
    /// let codebook = Codebook::new(3)?; // theta_q = 2 pi q / 8
    /// assert_eq!(codebook.phase(0), Some(0.0));
    /// assert_eq!(codebook.phase(2), Some(FRAC_PI_2));
    /// assert_eq!(codebook.phase(4), Some(PI));
    /// assert_eq!(codebook.phase(8), None);
    /// # Ok::<(), ris_uav_phase::PhaseError>(())
    /// ```
    pub fn phase(&self, q: usize) -> Option<f64> {
        self.contains(q)
            .then(|| std::f64::consts::TAU * q as f64 / self.levels() as f64)
    }

    /// Reflection coefficient `w_q = exp(j theta_q)`, or `None` if `q >= Q`.
    ///
    /// ```
    /// use num_complex::Complex64 as C;
    /// use ris_uav_phase::Codebook;
    /// let codebook = Codebook::new(3)?;
    /// let (w, theta) = (codebook.weight(3), codebook.phase(3));
    /// assert!(w.zip(theta).is_some_and(|(w, t)| (w - C::cis(t)).norm() < 1e-15));
    /// assert_eq!(Codebook::new(2)?.weight(1), Some(C::new(0.0, 1.0))); // exactly j
    /// assert_eq!(codebook.weight(8), None);
    /// # Ok::<(), ris_uav_phase::PhaseError>(())
    /// ```
    pub fn weight(&self, q: usize) -> Option<Complex64> {
        self.weights.get(q).copied()
    }

    /// All `Q` reflection coefficients, indexed by level.
    ///
    /// ```
    /// use ris_uav_phase::Codebook;
    /// let codebook = Codebook::new(4)?;
    /// let w = codebook.weights();
    /// assert_eq!(w.len(), 16);
    /// // Unit modulus, and the half-turn symmetry w_{q + Q/2} = -w_q bit for bit.
    /// assert!(w.iter().all(|w| (w.norm() - 1.0).abs() < 1e-15));
    /// assert!((0..8).all(|q| w[q + 8] == -w[q]));
    /// # Ok::<(), ris_uav_phase::PhaseError>(())
    /// ```
    pub fn weights(&self) -> &[Complex64] {
        &self.weights
    }

    /// `w_{(q+1) mod Q} - w_q` for every level: the change of a term when its
    /// index steps up by one (used by the incremental solvers).
    pub(crate) fn steps(&self) -> &[Complex64] {
        &self.steps
    }

    /// The level that rotates `c` closest to the positive real axis, i.e.
    /// `argmax_q Re(c w_q)`; ties go to the lowest level. For `c = a conj(r)`
    /// this is the level that best aligns the term `a w_q` with direction `r`:
    /// its phase error is at most `pi / Q`.
    ///
    /// ```
    /// use num_complex::Complex64 as C;
    /// use ris_uav_phase::Codebook;
    /// // 2 bits: j is turned onto +1 by w_3 = -j.
    /// assert_eq!(Codebook::new(2)?.best_rotation(C::new(0.0, 1.0)), 3);
    /// let codebook = Codebook::new(3)?;
    /// let c = C::from_polar(0.7, 2.0);
    /// let rotated = c * codebook.weights()[codebook.best_rotation(c)];
    /// assert!(rotated.arg().abs() <= std::f64::consts::PI / 8.0);
    /// # Ok::<(), ris_uav_phase::PhaseError>(())
    /// ```
    pub fn best_rotation(&self, c: Complex64) -> usize {
        match self.levels() {
            // w = {1, -1} and {1, j, -1, -j}: Re(c w_q) without multiplying.
            // For finite `c` these are the values the general loop computes,
            // so the chosen level is the same.
            2 => first_argmax([c.re, -c.re]),
            4 => first_argmax([c.re, -c.im, -c.re, c.im]),
            _ => first_argmax(self.weights.iter().map(|w| c.re * w.re - c.im * w.im)),
        }
    }
}

/// Position of the largest value; ties go to the lowest position (and a NaN
/// never wins).
#[inline]
fn first_argmax(values: impl IntoIterator<Item = f64>) -> usize {
    let mut best = 0;
    let mut best_value = f64::NEG_INFINITY;
    for (q, value) in values.into_iter().enumerate() {
        // Branch-free select: the winner is data-dependent.
        let better = value > best_value;
        best = if better { q } else { best };
        best_value = if better { value } else { best_value };
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn rejects_bits_outside_range() {
        assert_eq!(Codebook::new(0), Err(PhaseError::CodebookBits { bits: 0 }));
        assert_eq!(Codebook::new(9), Err(PhaseError::CodebookBits { bits: 9 }));
    }

    #[test]
    fn two_bits_is_exactly_the_quarter_turns() {
        let cb = Codebook::new(2).unwrap();
        let w = cb.weights();
        assert_eq!(w[0], Complex64::new(1.0, 0.0));
        assert_eq!(w[1], Complex64::new(0.0, 1.0));
        assert_eq!(w[2], Complex64::new(-1.0, -0.0));
        assert_eq!(w[3], Complex64::new(0.0, -1.0));
    }

    #[test]
    fn weights_are_unit_roots_with_exact_symmetry() {
        for bits in 1..=MAX_BITS {
            let cb = Codebook::new(bits).unwrap();
            let q_count = cb.levels();
            assert_eq!(q_count, 1 << bits);
            for q in 0..q_count {
                let expected = Complex64::from_polar(1.0, cb.phase(q).unwrap());
                assert_abs_diff_eq!(cb.weight(q).unwrap().re, expected.re, epsilon = 1e-15);
                assert_abs_diff_eq!(cb.weight(q).unwrap().im, expected.im, epsilon = 1e-15);
                assert_eq!(cb.weights()[(q + q_count / 2) % q_count], -cb.weights()[q]);
            }
            assert_eq!(cb.weight(q_count), None);
            assert_eq!(cb.phase(q_count), None);
        }
    }

    #[test]
    fn quarter_and_half_turn_rotations_match_the_general_formula() {
        let mut x = 0.37f64;
        let mut next = || {
            // A deterministic spread of signs and magnitudes, exact zeros included.
            x = (x * 7919.0 + 0.123).fract();
            if x < 0.05 {
                0.0
            } else {
                (x - 0.5) * 10f64.powi((x * 12.0) as i32 - 6)
            }
        };
        for bits in [1, 2] {
            let cb = Codebook::new(bits).unwrap();
            for _ in 0..2000 {
                let c = Complex64::new(next(), next());
                let general = first_argmax(cb.weights().iter().map(|w| c.re * w.re - c.im * w.im));
                assert_eq!(cb.best_rotation(c), general, "{c}");
            }
            // Exact ties go to the lowest level.
            assert_eq!(cb.best_rotation(Complex64::new(0.0, 0.0)), 0);
        }
        let cb = Codebook::new(2).unwrap();
        assert_eq!(cb.best_rotation(Complex64::new(1.0, -1.0)), 0);
        assert_eq!(cb.best_rotation(Complex64::new(-1.0, -1.0)), 1);
        assert_eq!(cb.best_rotation(Complex64::new(-1.0, 1.0)), 2);
    }

    #[test]
    fn best_rotation_aligns_within_half_a_step() {
        let cb = Codebook::new(3).unwrap();
        for i in 0..720 {
            let angle = i as f64 * std::f64::consts::PI / 360.0;
            let c = Complex64::from_polar(2.0, angle);
            let q = cb.best_rotation(c);
            let rotated = c * cb.weights()[q];
            // Phase error of the aligned term is at most pi / Q.
            let bound = (std::f64::consts::PI / cb.levels() as f64).cos() * 2.0;
            assert!(rotated.re >= bound - 1e-12, "angle {angle}: {rotated}");
        }
    }
}
