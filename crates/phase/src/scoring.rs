//! How the incremental solvers compare configurations without logarithms.
//!
//! `f(q) = log2 prod_k (1 + s_k |.|^2)`, so comparing the products orders
//! configurations exactly as `f` does and costs a multiplication instead of a
//! logarithm per device. The product overflows only when the bound
//! `prod_k (1 + s_k (M + 1) (|h_d|^2 + sum |a|^2))` does; such problems fall
//! back to summing natural logs.

use pulp::{Simd, bytemuck};

use crate::ProblemRef;

/// `ln` of the largest product still compared as a product (well below
/// `ln(f64::MAX) ~ 709`).
const MAX_LN_PRODUCT: f64 = 600.0;

/// A way to fold per-device gains `g_k = 1 + s_k |.|^2` into a score that is
/// increasing in `f`.
pub(crate) trait Score {
    /// Score of an empty fold.
    const NEUTRAL: f64;
    /// Folds one device's gain (`gain >= 1`) into `acc`.
    fn fold(acc: f64, gain: f64) -> f64;
    /// `fold(NEUTRAL, gain)` in every lane, bit for bit.
    fn first_lanes<S: Simd>(simd: S, gain: S::f64s) -> S::f64s;
    /// [`Score::fold`] in every lane, bit for bit.
    fn fold_lanes<S: Simd>(simd: S, acc: S::f64s, gain: S::f64s) -> S::f64s;
    /// In every lane, the smallest score a candidate must exceed to beat
    /// `current` by the relative margin `min_relative_gain` on the product.
    fn threshold_lanes<S: Simd>(simd: S, current: S::f64s, min_relative_gain: f64) -> S::f64s;
}

/// Scores are products of gains.
pub(crate) struct Product;

impl Score for Product {
    const NEUTRAL: f64 = 1.0;
    #[inline(always)]
    fn fold(acc: f64, gain: f64) -> f64 {
        acc * gain
    }
    #[inline(always)]
    fn first_lanes<S: Simd>(_: S, gain: S::f64s) -> S::f64s {
        // `1 x gain == gain` exactly.
        gain
    }
    #[inline(always)]
    fn fold_lanes<S: Simd>(simd: S, acc: S::f64s, gain: S::f64s) -> S::f64s {
        simd.mul_f64s(acc, gain)
    }
    #[inline(always)]
    fn threshold_lanes<S: Simd>(simd: S, current: S::f64s, min_relative_gain: f64) -> S::f64s {
        simd.mul_f64s(current, simd.splat_f64s(1.0 + min_relative_gain))
    }
}

/// Scores are sums of natural logs of gains (for huge dynamic ranges).
pub(crate) struct LogSum;

impl Score for LogSum {
    const NEUTRAL: f64 = 0.0;
    #[inline(always)]
    fn fold(acc: f64, gain: f64) -> f64 {
        acc + gain.ln()
    }
    #[inline(always)]
    fn first_lanes<S: Simd>(simd: S, gain: S::f64s) -> S::f64s {
        // The logarithms are the cost here; the fold into 0 is kept as is.
        Self::fold_lanes(simd, simd.splat_f64s(Self::NEUTRAL), gain)
    }
    #[inline(always)]
    fn fold_lanes<S: Simd>(simd: S, acc: S::f64s, mut gain: S::f64s) -> S::f64s {
        // No vector logarithm is bit-identical to `f64::ln`: one lane at a
        // time (these problems are rare).
        let lanes: &mut [f64] = bytemuck::cast_slice_mut(std::slice::from_mut(&mut gain));
        for gain in lanes {
            *gain = gain.ln();
        }
        simd.add_f64s(acc, gain)
    }
    #[inline(always)]
    fn threshold_lanes<S: Simd>(simd: S, current: S::f64s, min_relative_gain: f64) -> S::f64s {
        simd.add_f64s(current, simd.splat_f64s(min_relative_gain.ln_1p()))
    }
}

/// `ln(1 + s (M + 1) E)`, `E = |h_d|^2 + sum_m |a_m|^2`: by Cauchy-Schwarz an
/// upper bound on `ln(1 + s |h_d + sum_m a_m w_m|^2)` for any unit `w_m`.
pub(crate) fn ln_gain_bound(snr: f64, elements: usize, energy: f64) -> f64 {
    (snr * (elements + 1) as f64 * energy).ln_1p()
}

/// Whether products of gains bounded by `exp(ln_bound)` cannot overflow.
pub(crate) fn products_fit(ln_bound: f64) -> bool {
    ln_bound < MAX_LN_PRODUCT
}

/// Whether products of gains cannot overflow for this problem.
pub(crate) fn products_are_safe(problem: &ProblemRef<'_>) -> bool {
    products_fit(problem.ln_product_bound())
}
