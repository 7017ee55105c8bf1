//! The coefficients of one phase-optimisation problem and its objective, the
//! BCD objective of the paper (eq. 16, built on the SNR of
//! eq. 8 and the per-slot bits of eq. 10):
//!
//! ```text
//! f(q) = sum_k log2(1 + s_k |h_d[k] + sum_m a[k][m] w_{q_m}|^2)
//! ```

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::{Codebook, PhaseError};

/// A borrowed, validated problem: `K` devices, `M` RIS elements.
///
/// * `direct[k]`: the direct UAV-device coefficient `h_d[k]` (eq. 3 in the
///   paper; any complex value here).
/// * `cascaded[k * M + m]`: the cascaded coefficient `a[k][m]`, row-major
///   `K x M` (in the paper `conj(h_RU[m]) h_Ri[m]`, eq. 8).
/// * `snr_scale[k]`: `s_k = P / sigma^2` for device `k` (linear, >= 0).
///
/// It borrows the caller's buffers, so a simulator that refills them every
/// slot builds a view without copying. Construction checks lengths and
/// finiteness in `O(K M)`.
///
/// ```
/// use num_complex::Complex64 as C;
/// use ris_uav_phase::ProblemRef;
/// let direct = [C::new(1.0, 0.0), C::new(0.0, 2.0)];
/// let cascaded = [C::new(0.1, 0.0), C::new(0.2, 0.0), C::new(0.3, 0.0),
///                 C::new(0.0, 0.4), C::new(0.0, 0.5), C::new(0.0, 0.6)];
/// let snr = [100.0, 50.0];
/// let problem = ProblemRef::new(&direct, &cascaded, &snr)?;
/// assert_eq!((problem.devices(), problem.elements()), (2, 3)); // M = 6 / K
/// assert_eq!((problem.direct(), problem.snr_scale()), (&direct[..], &snr[..]));
/// assert_eq!(problem.cascaded(), &cascaded[..]);
/// assert_eq!(problem.cascaded_row(1), Some(&cascaded[3..]));
/// assert_eq!(problem.cascaded_row(2), None);
/// # Ok::<(), ris_uav_phase::PhaseError>(())
/// ```
#[derive(Debug, Clone, Copy)]
pub struct ProblemRef<'a> {
    direct: &'a [Complex64],
    cascaded: &'a [Complex64],
    snr_scale: &'a [f64],
    elements: usize,
}

impl<'a> ProblemRef<'a> {
    /// Validates and wraps the three slices. `M` is `cascaded.len() / K`;
    /// `M = 0` (no RIS) is allowed.
    ///
    /// # Errors
    /// [`PhaseError::NoDevices`], [`PhaseError::CascadedLength`],
    /// [`PhaseError::SnrScaleLength`], [`PhaseError::NonFiniteCoefficient`],
    /// [`PhaseError::SnrScale`].
    pub fn new(
        direct: &'a [Complex64],
        cascaded: &'a [Complex64],
        snr_scale: &'a [f64],
    ) -> Result<Self, PhaseError> {
        let devices = direct.len();
        if devices == 0 {
            return Err(PhaseError::NoDevices);
        }
        if !cascaded.len().is_multiple_of(devices) {
            return Err(PhaseError::CascadedLength {
                len: cascaded.len(),
                devices,
            });
        }
        if snr_scale.len() != devices {
            return Err(PhaseError::SnrScaleLength {
                expected: devices,
                got: snr_scale.len(),
            });
        }
        check_finite("direct", direct)?;
        check_finite("cascaded", cascaded)?;
        if let Some((index, &value)) = snr_scale
            .iter()
            .enumerate()
            .find(|(_, s)| !(s.is_finite() && **s >= 0.0))
        {
            return Err(PhaseError::SnrScale { index, value });
        }
        Ok(Self {
            direct,
            cascaded,
            snr_scale,
            elements: cascaded.len() / devices,
        })
    }

    /// Number of devices `K`.
    pub fn devices(&self) -> usize {
        self.direct.len()
    }

    /// Number of RIS elements `M`.
    pub fn elements(&self) -> usize {
        self.elements
    }

    /// The direct terms `h_d[k]`.
    pub fn direct(&self) -> &'a [Complex64] {
        self.direct
    }

    /// The cascaded coefficients, row-major `K x M`.
    pub fn cascaded(&self) -> &'a [Complex64] {
        self.cascaded
    }

    /// Row `k` of the cascaded matrix, `a[k][0..M]`, or `None` if `k >= K`.
    pub fn cascaded_row(&self, k: usize) -> Option<&'a [Complex64]> {
        (k < self.devices()).then(|| &self.cascaded[k * self.elements..(k + 1) * self.elements])
    }

    /// The SNR scales `s_k = P / sigma^2`.
    pub fn snr_scale(&self) -> &'a [f64] {
        self.snr_scale
    }

    /// Checks that `indices` is a configuration of this problem under
    /// `codebook`: one index per element, each below `Q`.
    ///
    /// ```
    /// use num_complex::Complex64 as C;
    /// use ris_uav_phase::{Codebook, PhaseError, ProblemRef};
    /// let cascaded = [C::new(0.0, 1.0); 3];
    /// let direct = [C::new(1.0, 0.0)];
    /// let problem = ProblemRef::new(&direct, &cascaded, &[1.0])?;
    /// let codebook = Codebook::new(1)?; // Q = 2
    /// problem.check_indices(&codebook, &[0, 1, 1])?;
    /// let wrong = problem.check_indices(&codebook, &[0, 2, 1]);
    /// assert_eq!(wrong, Err(PhaseError::IndexOutOfRange { element: 1, index: 2, levels: 2 }));
    /// assert!(problem.check_indices(&codebook, &[0, 1]).is_err()); // one index per element
    /// # Ok::<(), PhaseError>(())
    /// ```
    ///
    /// # Errors
    /// [`PhaseError::IndicesLength`], [`PhaseError::IndexOutOfRange`].
    pub fn check_indices(&self, codebook: &Codebook, indices: &[usize]) -> Result<(), PhaseError> {
        if indices.len() != self.elements {
            return Err(PhaseError::IndicesLength {
                expected: self.elements,
                got: indices.len(),
            });
        }
        match indices
            .iter()
            .enumerate()
            .find(|(_, q)| !codebook.contains(**q))
        {
            Some((element, &index)) => Err(PhaseError::IndexOutOfRange {
                element,
                index,
                levels: codebook.levels(),
            }),
            None => Ok(()),
        }
    }

    /// The objective `f(q)` of eq. 16 in bit/s/Hz, computed from
    /// scratch.
    ///
    /// ```
    /// use num_complex::Complex64 as C;
    /// use ris_uav_phase::{Codebook, ProblemRef};
    /// // h_d = 1 and terms j, -1, -j; w = 1, j, -1, -j.
    /// let cascaded = [C::new(0.0, 1.0), C::new(-1.0, 0.0), C::new(0.0, -1.0)];
    /// let direct = [C::new(1.0, 0.0)];
    /// let problem = ProblemRef::new(&direct, &cascaded, &[1.0])?;
    /// let codebook = Codebook::new(2)?;
    /// assert_eq!(problem.objective(&codebook, &[0, 0, 0])?, 0.0); // 1 + j - 1 - j = 0
    /// let aligned = problem.objective(&codebook, &[3, 2, 1])?; // |1 + 1 + 1 + 1|^2 = 16
    /// assert!((aligned - 17f64.log2()).abs() < 1e-12);
    /// # Ok::<(), ris_uav_phase::PhaseError>(())
    /// ```
    ///
    /// # Errors
    /// As [`ProblemRef::check_indices`].
    pub fn objective(&self, codebook: &Codebook, indices: &[usize]) -> Result<f64, PhaseError> {
        self.check_indices(codebook, indices)?;
        Ok(self.objective_unchecked(codebook, indices))
    }

    /// Per-device rates `log2(1 + Gamma_k)` (eq. 10 with `B tau = 1`; `Gamma_k`
    /// of eq. 8) of configuration `indices`, written into `rates` (length `K`).
    ///
    /// ```
    /// use num_complex::Complex64 as C;
    /// use ris_uav_phase::{Codebook, ProblemRef};
    /// // Two devices, one element: sums 1 + 1 = 2 and 0 + 1 = 1 at w_0 = 1.
    /// let direct = [C::new(1.0, 0.0), C::new(0.0, 0.0)];
    /// let cascaded = [C::new(1.0, 0.0), C::new(1.0, 0.0)];
    /// let problem = ProblemRef::new(&direct, &cascaded, &[1.0, 3.0])?;
    /// let codebook = Codebook::new(1)?;
    /// let mut rates = [0.0; 2];
    /// problem.rates_into(&codebook, &[0], &mut rates)?;
    /// assert!((rates[0] - 5f64.log2()).abs() < 1e-12 && (rates[1] - 2.0).abs() < 1e-12);
    /// assert!((rates[0] + rates[1] - problem.objective(&codebook, &[0])?).abs() < 1e-12);
    /// # Ok::<(), ris_uav_phase::PhaseError>(())
    /// ```
    ///
    /// # Errors
    /// As [`ProblemRef::check_indices`], and [`PhaseError::RatesLength`] if
    /// `rates.len() != K`.
    pub fn rates_into(
        &self,
        codebook: &Codebook,
        indices: &[usize],
        rates: &mut [f64],
    ) -> Result<(), PhaseError> {
        self.check_indices(codebook, indices)?;
        crate::solver::check_rates_len(self, rates)?;
        for (k, rate) in rates.iter_mut().enumerate() {
            *rate = self.device_rate(k, codebook, indices);
        }
        Ok(())
    }

    /// The combined coefficient `h_d[k] + sum_m a[k][m] w_{q_m}` of device `k`
    /// (indices already checked).
    pub(crate) fn combined(&self, k: usize, codebook: &Codebook, indices: &[usize]) -> Complex64 {
        let mut sum = [Complex64::new(0.0, 0.0)];
        self.combined_block(k, codebook, indices, &mut sum);
        sum[0]
    }

    /// The combined coefficients of devices `first..first + sums.len()`.
    /// Each device's sum runs over `m` in order, exactly as a loop over one
    /// device would; the devices advance together so that their addition
    /// chains overlap.
    fn combined_block(
        &self,
        first: usize,
        codebook: &Codebook,
        indices: &[usize],
        sums: &mut [Complex64],
    ) {
        let (m, w) = (self.elements, codebook.weights());
        let rows = &self.cascaded[first * m..(first + sums.len()) * m];
        sums.copy_from_slice(&self.direct[first..first + sums.len()]);
        for (e, &q) in indices.iter().enumerate() {
            let weight = w[q];
            for (k, sum) in sums.iter_mut().enumerate() {
                *sum += rows[k * m + e] * weight;
            }
        }
    }

    fn device_rate(&self, k: usize, codebook: &Codebook, indices: &[usize]) -> f64 {
        rate(self.snr_scale[k], self.combined(k, codebook, indices))
    }

    /// `f(q)` for indices already checked against this problem and codebook.
    pub(crate) fn objective_unchecked(&self, codebook: &Codebook, indices: &[usize]) -> f64 {
        let mut buffer = [Complex64::new(0.0, 0.0); COMBINED_BLOCK];
        let mut total = 0.0;
        for (block, snr) in self.snr_scale.chunks(COMBINED_BLOCK).enumerate() {
            let sums = &mut buffer[..snr.len()];
            self.combined_block(block * COMBINED_BLOCK, codebook, indices, sums);
            total = add_rates(total, snr, sums);
        }
        total
    }

    /// An upper bound on `ln prod_k (1 + s_k |.|^2)` over all configurations
    /// (`scoring::ln_gain_bound` per device).
    pub(crate) fn ln_product_bound(&self) -> f64 {
        (0..self.devices())
            .map(|k| {
                let row = &self.cascaded[k * self.elements..(k + 1) * self.elements];
                let energy = row
                    .iter()
                    .fold(self.direct[k].norm_sqr(), |acc, a| acc + a.norm_sqr());
                crate::scoring::ln_gain_bound(self.snr_scale[k], self.elements, energy)
            })
            .sum()
    }
}

/// Devices whose combined sums are accumulated together.
const COMBINED_BLOCK: usize = 4;

/// `log2(1 + s |sum|^2)`: one device's term of eq. 16.
pub(crate) fn rate(snr: f64, sum: Complex64) -> f64 {
    (snr * sum.norm_sqr()).ln_1p() / std::f64::consts::LN_2
}

/// `sum_k log2(1 + s_k |sums[k]|^2)`: eq. 16 from the combined
/// coefficients.
pub(crate) fn objective_of_sums(snr: &[f64], sums: &[Complex64]) -> f64 {
    add_rates(0.0, snr, sums)
}

/// `total` plus the devices' terms, added one by one in device order.
fn add_rates(mut total: f64, snr: &[f64], sums: &[Complex64]) -> f64 {
    for (s, sum) in snr.iter().zip(sums) {
        total += rate(*s, *sum);
    }
    total
}

fn check_finite(field: &'static str, values: &[Complex64]) -> Result<(), PhaseError> {
    // Fast path: `0 x` is 0 for finite `x` and NaN otherwise, so the sums
    // stay 0 exactly when every value is finite. Independent lanes and no
    // early exit let this vectorise; the scan below names the culprit.
    // Sixteen lanes keep the addition chains short (an M = 100, K = 3
    // problem is 38 additions deep instead of 150).
    let mut lanes = [0.0f64; 16];
    for chunk in values.chunks(8) {
        for (lane, v) in lanes.chunks_mut(2).zip(chunk) {
            lane[0] += 0.0 * v.re;
            lane[1] += 0.0 * v.im;
        }
    }
    if lanes.iter().all(|&x| x == 0.0) {
        return Ok(());
    }
    match values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        Some((index, &value)) => Err(PhaseError::NonFiniteCoefficient {
            field,
            index,
            value,
        }),
        None => Ok(()),
    }
}

/// An owned problem, for configuration files and the command line (serde;
/// complex numbers are `[re, im]` pairs). Same fields and meaning as
/// [`ProblemRef`]; `cascaded` is row-major `K x M`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Problem {
    /// Direct terms `h_d[k]`, one per device.
    pub direct: Vec<Complex64>,
    /// Cascaded coefficients `a[k][m]`, row-major `K x M`.
    pub cascaded: Vec<Complex64>,
    /// SNR scales `s_k = P / sigma^2` (linear), one per device.
    pub snr_scale: Vec<f64>,
}

impl Problem {
    /// Builds and validates an owned problem.
    ///
    /// ```
    /// use num_complex::Complex64 as C;
    /// use ris_uav_phase::{PhaseError, Problem};
    /// let problem = Problem::new(vec![C::new(1.0, 0.0)], vec![C::new(0.0, 1.0); 4], vec![1e3])?;
    /// assert_eq!(problem.cascaded.len(), 4);
    /// assert_eq!(Problem::new(vec![], vec![], vec![]), Err(PhaseError::NoDevices));
    /// # Ok::<(), PhaseError>(())
    /// ```
    ///
    /// # Errors
    /// As [`ProblemRef::new`].
    pub fn new(
        direct: Vec<Complex64>,
        cascaded: Vec<Complex64>,
        snr_scale: Vec<f64>,
    ) -> Result<Self, PhaseError> {
        let problem = Self {
            direct,
            cascaded,
            snr_scale,
        };
        problem.validate()?;
        Ok(problem)
    }

    /// Checks lengths and values (the rules of [`ProblemRef::new`]).
    ///
    /// ```
    /// use num_complex::Complex64 as C;
    /// use ris_uav_phase::{PhaseError, Problem};
    /// let mut problem = Problem::new(vec![C::new(1.0, 0.0)], vec![C::new(0.0, 1.0)], vec![1.0])?;
    /// problem.validate()?;
    /// problem.snr_scale[0] = -1.0; // the fields are public: re-check after editing
    /// assert_eq!(problem.validate(), Err(PhaseError::SnrScale { index: 0, value: -1.0 }));
    /// # Ok::<(), PhaseError>(())
    /// ```
    ///
    /// # Errors
    /// As [`ProblemRef::new`].
    pub fn validate(&self) -> Result<(), PhaseError> {
        self.view().map(|_| ())
    }

    /// A validated borrowed view, for the solvers.
    ///
    /// ```
    /// use num_complex::Complex64 as C;
    /// use ris_uav_phase::{Codebook, ExactSingleUser, Problem, Solver};
    /// let problem = Problem::new(vec![C::new(1.0, 0.0)], vec![C::new(-1.0, 0.0); 2], vec![1.0])?;
    /// let view = problem.view()?;
    /// assert_eq!((view.devices(), view.elements()), (1, 2));
    /// let best = ExactSingleUser::new().solve(&view, &Codebook::new(1)?)?;
    /// assert_eq!(best.indices, vec![1, 1]); // w = -1 turns both terms onto h_d: |3|^2 = 9
    /// assert!((best.stats.objective - 10f64.log2()).abs() < 1e-12);
    /// # Ok::<(), ris_uav_phase::PhaseError>(())
    /// ```
    ///
    /// # Errors
    /// As [`ProblemRef::new`].
    pub fn view(&self) -> Result<ProblemRef<'_>, PhaseError> {
        ProblemRef::new(&self.direct, &self.cascaded, &self.snr_scale)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn c(re: f64, im: f64) -> Complex64 {
        Complex64::new(re, im)
    }

    #[test]
    fn hand_computed_objective() {
        // K = 2, M = 2, b = 2 (w = 1, j, -1, -j).
        let direct = [c(1.0, 0.0), c(0.0, 0.0)];
        let cascaded = [c(1.0, 0.0), c(0.0, 1.0), c(2.0, 0.0), c(0.0, 0.0)];
        let snr = [1.0, 0.5];
        let p = ProblemRef::new(&direct, &cascaded, &snr).unwrap();
        let cb = Codebook::new(2).unwrap();
        // q = [0, 3]: device 0: 1 + 1 + j(-j) = 3 -> log2(10); device 1: 2 -> log2(1 + 0.5*4) = log2 3.
        let f = p.objective(&cb, &[0, 3]).unwrap();
        assert_relative_eq!(f, 10f64.log2() + 3f64.log2(), max_relative = 1e-15);
        let mut rates = [0.0; 2];
        p.rates_into(&cb, &[0, 3], &mut rates).unwrap();
        assert_relative_eq!(rates[0], 10f64.log2(), max_relative = 1e-15);
        assert_relative_eq!(rates[1], 3f64.log2(), max_relative = 1e-15);
        // q = [2, 1]: device 0: 1 - 1 + j*j = -1 -> log2 2 = 1; device 1: -2 -> log2 3.
        assert_relative_eq!(
            p.objective(&cb, &[2, 1]).unwrap(),
            1.0 + 3f64.log2(),
            max_relative = 1e-15
        );
    }

    #[test]
    fn validation_names_field_and_value() {
        let one = [c(1.0, 0.0)];
        assert_eq!(
            ProblemRef::new(&[], &[], &[]).unwrap_err(),
            PhaseError::NoDevices
        );
        let two = [c(1.0, 0.0), c(1.0, 0.0)];
        assert_eq!(
            ProblemRef::new(&two, &[c(1.0, 0.0); 3], &[1.0, 1.0]).unwrap_err(),
            PhaseError::CascadedLength { len: 3, devices: 2 }
        );
        assert_eq!(
            ProblemRef::new(&one, &one, &[1.0, 2.0]).unwrap_err(),
            PhaseError::SnrScaleLength {
                expected: 1,
                got: 2
            }
        );
        let bad = [c(0.0, f64::NAN)];
        assert!(matches!(
            ProblemRef::new(&one, &bad, &[1.0]).unwrap_err(),
            PhaseError::NonFiniteCoefficient {
                field: "cascaded",
                index: 0,
                ..
            }
        ));
        let inf = [c(f64::INFINITY, 0.0)];
        assert!(matches!(
            ProblemRef::new(&inf, &one, &[1.0]).unwrap_err(),
            PhaseError::NonFiniteCoefficient {
                field: "direct",
                index: 0,
                ..
            }
        ));
        assert_eq!(
            ProblemRef::new(&one, &one, &[-1.0]).unwrap_err(),
            PhaseError::SnrScale {
                index: 0,
                value: -1.0
            }
        );
        let cb = Codebook::new(1).unwrap();
        let p = ProblemRef::new(&one, &one, &[1.0]).unwrap();
        assert_eq!(
            p.objective(&cb, &[]).unwrap_err(),
            PhaseError::IndicesLength {
                expected: 1,
                got: 0
            }
        );
        assert_eq!(
            p.objective(&cb, &[2]).unwrap_err(),
            PhaseError::IndexOutOfRange {
                element: 0,
                index: 2,
                levels: 2
            }
        );
    }

    #[test]
    fn no_ris_is_a_valid_problem() {
        let direct = [c(3.0, 4.0)];
        let p = ProblemRef::new(&direct, &[], &[1.0]).unwrap();
        assert_eq!(p.elements(), 0);
        let cb = Codebook::new(2).unwrap();
        assert_relative_eq!(
            p.objective(&cb, &[]).unwrap(),
            26f64.log2(),
            max_relative = 1e-15
        );
    }

    #[test]
    fn owned_problem_validates_and_views() {
        let p = Problem::new(vec![c(1.0, 0.0)], vec![c(0.5, 0.5); 3], vec![2.0]).unwrap();
        let view = p.view().unwrap();
        assert_eq!((view.devices(), view.elements()), (1, 3));
        assert_eq!(view.cascaded_row(0).unwrap().len(), 3);
        assert!(view.cascaded_row(1).is_none());
        assert!(Problem::new(vec![c(1.0, 0.0)], vec![], vec![f64::NAN]).is_err());
    }
}
