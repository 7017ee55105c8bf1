//! The ULA array response of eqs. 5 and 7, by a two-level phase recurrence.
//!
//! `w[m] = exp(−j m ψ)` for `m = 0..M` (the paper's `m − 1` for `m = 1..M`),
//! with `ψ = (2π/λ) ζ φ`. Instead of `M` complex exponentials, the first
//! [`BLOCK`] entries are built by repeated multiplication with the exact unit
//! step `exp(−jψ)`, and every later entry as `exp(−j b B ψ) · w[r]`, where the
//! block bases come from repeated multiplication with the exact `exp(−j B ψ)`.
//! Each entry is thus at most `B − 1 + M/B` rounding steps from exact: drift is
//! bounded by about `(B + M/B) · 2⁻⁵²`, below `1e-13` for every
//! `M ≤ MAX_ELEMENTS` (tested against one exponential per entry), and a vector
//! costs two `sin_cos` and one complex product per entry.

use num_complex::Complex64;

use crate::ChannelError;

/// Largest number of RIS elements `M` the crate accepts. The recurrence error
/// bound above is tested up to this size.
pub const MAX_ELEMENTS: usize = 4096;

/// Block length of the two-level recurrence.
pub const BLOCK: usize = 16;

/// Fills `out` with the array response `exp(−j m ψ)`, `m = 0..out.len()`
/// (eqs. 5, 7), where `phase_step = ψ = (2π/λ) ζ φ` in radians.
///
/// Errors if `phase_step` is not finite or `out.len() > MAX_ELEMENTS`.
///
/// ```
/// use ris_uav_channel::array_response;
/// use num_complex::Complex64;
/// let mut w = [Complex64::default(); 3];
/// array_response(std::f64::consts::FRAC_PI_2, &mut w).unwrap();
/// assert!((w[2] - Complex64::new(-1.0, 0.0)).norm() < 1e-15);
/// ```
pub fn array_response(phase_step: f64, out: &mut [Complex64]) -> Result<(), ChannelError> {
    check_elements(out.len())?;
    if !phase_step.is_finite() {
        return Err(ChannelError::InvalidInput {
            name: "phase_step",
            value: phase_step,
            reason: "must be finite",
        });
    }
    array_response_unchecked(phase_step, out);
    Ok(())
}

/// Errors with [`ChannelError::TooManyElements`] if `elements > MAX_ELEMENTS`.
///
/// ```
/// use ris_uav_channel::{ChannelError, MAX_ELEMENTS, array::check_elements};
/// check_elements(MAX_ELEMENTS)?;
/// assert_eq!(
///     check_elements(MAX_ELEMENTS + 1),
///     Err(ChannelError::TooManyElements { elements: MAX_ELEMENTS + 1, limit: MAX_ELEMENTS })
/// );
/// # Ok::<(), ChannelError>(())
/// ```
pub fn check_elements(elements: usize) -> Result<(), ChannelError> {
    if elements > MAX_ELEMENTS {
        Err(ChannelError::TooManyElements {
            elements,
            limit: MAX_ELEMENTS,
        })
    } else {
        Ok(())
    }
}

pub(crate) fn array_response_unchecked(phase_step: f64, out: &mut [Complex64]) {
    scaled_array_response(1.0, phase_step, out);
}

/// `out[m] = amplitude · exp(−j m ψ)`: the recurrence started at `amplitude`,
/// so a channel vector (eqs. 4, 6) costs one complex product per entry.
pub(crate) fn scaled_array_response(amplitude: f64, phase_step: f64, out: &mut [Complex64]) {
    let Some((first, rest)) = out.split_first_mut() else {
        return;
    };
    *first = Complex64::new(amplitude, 0.0);
    let step = Complex64::cis(-phase_step);
    let head_len = (rest.len() + 1).min(BLOCK);
    let mut previous = *first;
    for w in &mut rest[..head_len - 1] {
        previous *= step;
        *w = previous;
    }
    if out.len() <= BLOCK {
        return;
    }
    let (head, tail) = out.split_at_mut(BLOCK);
    let block_step = Complex64::cis(-phase_step * BLOCK as f64);
    let mut base = block_step;
    for chunk in tail.chunks_mut(BLOCK) {
        for (w, h) in chunk.iter_mut().zip(head.iter()) {
            *w = base * h;
        }
        base *= block_step;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn max_error(psi: f64, m: usize) -> (f64, f64) {
        let mut w = vec![Complex64::default(); m];
        array_response(psi, &mut w).unwrap();
        let mut err: f64 = 0.0;
        let mut modulus: f64 = 0.0;
        for (k, wk) in w.iter().enumerate() {
            // Reference: one complex exponential per entry.
            let exact = Complex64::cis(-(psi * k as f64));
            err = err.max((wk - exact).norm());
            modulus = modulus.max((wk.norm() - 1.0).abs());
        }
        (err, modulus)
    }

    #[test]
    fn small_cases_by_hand() {
        let mut w = [Complex64::default(); 4];
        array_response(std::f64::consts::PI, &mut w).unwrap();
        for (k, wk) in w.iter().enumerate() {
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            assert!((wk - Complex64::new(sign, 0.0)).norm() < 1e-15);
        }
        let mut empty: [Complex64; 0] = [];
        array_response(1.0, &mut empty).unwrap();
    }

    #[test]
    fn accurate_at_the_element_limit() {
        // Dyadic steps (k / 1024) make the reference angle m·ψ exact in f64 for
        // m ≤ 4096, so `cis(−mψ)` is correct to libm accuracy and the difference
        // is the recurrence's own error.
        for k in [3217.0, -1536.0, 717.0, 1.0, -3001.0] {
            let psi = k / 1024.0;
            let (err, modulus) = max_error(psi, MAX_ELEMENTS);
            assert!(err < 1e-13, "psi {psi}: err {err}");
            assert!(modulus < 1e-13, "psi {psi}: modulus drift {modulus}");
        }
    }

    #[test]
    fn too_many_elements_is_an_error() {
        let mut w = vec![Complex64::default(); MAX_ELEMENTS + 1];
        assert_eq!(
            array_response(0.1, &mut w),
            Err(ChannelError::TooManyElements {
                elements: MAX_ELEMENTS + 1,
                limit: MAX_ELEMENTS
            })
        );
        assert!(array_response(f64::NAN, &mut w[..2]).is_err());
    }

    proptest! {
        #[test]
        fn unit_modulus_and_accurate(psi in -std::f64::consts::PI..std::f64::consts::PI, m in 0usize..300) {
            let (err, modulus) = max_error(psi, m);
            prop_assert!(err < 1e-13, "err {}", err);
            prop_assert!(modulus < 1e-14, "modulus {}", modulus);
        }
    }
}
