//! Block coordinate descent, Algorithm 2 of the paper ("Configure the RIS
//! elements"): element by element, try every codebook level with the others
//! fixed and keep the best for eq. 16; repeat sweeps until one
//! changes nothing.

use num_complex::Complex64;
use pulp::{Arch, Simd, WithSimd, bytemuck};
use serde::{Deserialize, Serialize};

use crate::alignment::align_into;
use crate::problem::{objective_of_sums, rate};
use crate::scoring::{LogSum, Product, Score, ln_gain_bound, products_fit};
use crate::solver::{check_len, check_rates_len};
use crate::{AlignTo, Codebook, PhaseError, ProblemRef, SolveStats, Solver};

/// Where BCD starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
#[non_exhaustive]
pub enum BcdInit {
    /// Every index 0 (all phases 0).
    Zeros,
    /// The quantised alignment of [`crate::QuantisedAlignment`] for a device.
    Align(AlignTo),
    /// The indices in the caller's buffer on entry to
    /// [`Solver::solve_into`] (a warm start, e.g. the previous slot's phases).
    /// They are validated against the codebook.
    Given,
}

impl Default for BcdInit {
    /// [`BcdInit::Align`] to the strongest device. It costs `O(K M + M Q)`
    /// (less than one sweep) and lands within `cos^2(pi/Q)` of the continuous
    /// optimum for the dominant link. In [docs/phase-optimisation.md](https://github.com/ris-uav/ris-uav/blob/main/docs/phase-optimisation.md) it takes
    /// the fewest sweeps in every scenario, and it has the best mean objective
    /// in all but two of them (where a random start is ahead by at most
    /// 0.05 %).
    fn default() -> Self {
        Self::Align(AlignTo::Strongest)
    }
}

/// Configuration of [`Bcd`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BcdConfig {
    /// Starting point.
    pub init: BcdInit,
    /// Cap on sweeps; reaching it is reported as `converged = false`.
    pub max_sweeps: usize,
    /// A level replaces the current one only if it raises
    /// `prod_k (1 + s_k |.|^2)` by more than this relative margin
    /// (`1e-12` = an objective gain of about `1.4e-12` bit/s/Hz). It keeps
    /// float rounding from flipping an element between two exactly tied
    /// levels, so every accepted change is a real improvement and the sweep
    /// loop terminates.
    pub min_relative_gain: f64,
}

impl Default for BcdConfig {
    /// Aligned start ([`BcdInit::default`]), at most 100 sweeps (random
    /// instances converge in well under 10), margin `1e-12`.
    fn default() -> Self {
        Self {
            init: BcdInit::default(),
            max_sweeps: 100,
            min_relative_gain: 1e-12,
        }
    }
}

impl BcdConfig {
    /// Checks the ranges: `max_sweeps >= 1`, `min_relative_gain` finite in
    /// `[0, 1)`.
    ///
    /// ```
    /// use ris_uav_phase::{BcdConfig, PhaseError};
    /// BcdConfig::default().validate()?;
    /// let no_sweeps = BcdConfig { max_sweeps: 0, ..BcdConfig::default() };
    /// assert!(matches!(
    ///     no_sweeps.validate(),
    ///     Err(PhaseError::InvalidConfig { field: "max_sweeps", .. })
    /// ));
    /// # Ok::<(), PhaseError>(())
    /// ```
    ///
    /// # Errors
    /// [`PhaseError::InvalidConfig`] naming the field.
    pub fn validate(&self) -> Result<(), PhaseError> {
        if self.max_sweeps == 0 {
            return Err(PhaseError::InvalidConfig {
                field: "max_sweeps",
                value: self.max_sweeps.to_string(),
                expected: "at least 1",
            });
        }
        if !(self.min_relative_gain.is_finite() && (0.0..1.0).contains(&self.min_relative_gain)) {
            return Err(PhaseError::InvalidConfig {
                field: "min_relative_gain",
                value: self.min_relative_gain.to_string(),
                expected: "a finite number in [0, 1)",
            });
        }
        Ok(())
    }
}

/// Block coordinate descent with `O(K)` incremental candidate scoring,
/// evaluated for several elements at once in SIMD lanes.
///
/// It keeps the running sums `s_k = h_d[k] + sum_m a[k][m] w_{q_m}`. For
/// element `m` with current level `c`, the sum without it is
/// `b_k = s_k - a[k][m] w_c`, and every candidate level `q` gives
///
/// ```text
/// 1 + s_k |b_k + a w_q|^2 = 1 + s_k (|b_k|^2 + |a|^2) + Re(2 s_k conj(b_k) a w_q),
/// ```
///
/// so all `Q` candidates of a device cost one complex product plus a real
/// multiply-add each, and the half-turn symmetry `w_{q+Q/2} = -w_q` halves
/// that (for `Q = 4` the gains are `mean ± Re c`, `mean ∓ Im c`, with no
/// product by `w_q`). Candidates are compared by `prod_k` of those gains
/// (see `scoring`), the current level is kept unless a candidate beats it by
/// [`BcdConfig::min_relative_gain`], and ties among candidates go to the
/// lowest level. The loop stops once `M` consecutive element updates change
/// nothing: the same point and the same sweep count as "repeat full sweeps
/// until one changes nothing", without re-checking the elements already
/// known to be stable. The reported objective is recomputed from scratch
/// (the final terms `a w_q` re-summed, not the running sums).
///
/// # Lanes of elements
///
/// Element updates are sequential (each reads the sums the previous one
/// left), but most of them change nothing: on random M = 100, K = 3
/// problems about half the elements move in the first sweep and one in ten
/// or fewer in each later one (about 84 moves in 460 updates). So the
/// kernel scores a block of
/// consecutive elements at once, one element per SIMD lane, against the
/// current sums, as if none of them changed. Up to the first element that
/// does change, that assumption held and their verdicts are exactly the
/// sequential ones; the first changing element takes the best level its
/// own lane found, and the next block starts right after it. Every lane does
/// the arithmetic of the sequential algorithm, operation for operation
/// (separate multiplies and adds, never fused), so decisions, sweeps and the
/// objective are bit for bit those of the plain algorithm, whatever the lane
/// count; a unit test checks this on every kernel the machine has.
///
/// The kernel is chosen at run time by [`pulp`]: 8 lanes with AVX-512F
/// (x86-64-v4), 4 with AVX2 and FMA (x86-64-v3), otherwise one lane of
/// plain scalar code. No `target-cpu` flag is needed; [`simd_kernel`] says
/// which one this machine runs. What remains sequential is the chain from
/// one change to the next block's verdict, so the solve time is set mostly
/// by how many elements move (see [docs/phase-optimisation.md](https://github.com/ris-uav/ris-uav/blob/main/docs/phase-optimisation.md)).
///
/// Owns its scratch (the coefficients re-laid device-major, one row per
/// field, padded by a block, and buffers of size `K`): no allocation once
/// warm.
#[derive(Debug, Clone, Default)]
pub struct Bcd {
    config: BcdConfig,
    arch: Arch,
    layout: Layout,
}

/// The kernel [`Bcd`] runs on this machine: `"x86-64-v4 (AVX-512F, 8 lanes)"`,
/// `"x86-64-v3 (AVX2 and FMA, 4 lanes)"` or `"scalar (1 lane)"`. Chosen at
/// run time from the CPU's features, once per [`Bcd`].
///
/// ```
/// let kernel = ris_uav_phase::simd_kernel();
/// assert!(!kernel.is_empty());
/// ```
pub fn simd_kernel() -> &'static str {
    kernel_name(Arch::new())
}

/// The name of the kernel `arch` runs (see [`simd_kernel`]).
fn kernel_name(arch: Arch) -> &'static str {
    struct Name;
    impl WithSimd for Name {
        type Output = &'static str;
        #[inline(always)]
        fn with_simd<S: Simd>(self, _: S) -> &'static str {
            match S::F64_LANES {
                8 => "x86-64-v4 (AVX-512F, 8 lanes)",
                4 => "x86-64-v3 (AVX2 and FMA, 4 lanes)",
                2 => "128-bit SIMD (2 lanes)",
                1 => "scalar (1 lane)",
                _ => "SIMD",
            }
        }
    }
    arch.dispatch(Name)
}

/// The cascaded coefficients `a = a[k][m]` with what every candidate score
/// needs, device-major: field row `k` holds elements `0..M` at
/// `k * stride + m`, and `stride = M + lanes` so that a full block can be
/// loaded from any element (the padding is zero and never read as a
/// verdict).
#[derive(Debug, Clone, Default)]
struct Layout {
    stride: usize,
    /// `a w_{q_m}`, the term at the element's current level.
    current_re: Vec<f64>,
    current_im: Vec<f64>,
    /// `2 s_k a`.
    scaled_re: Vec<f64>,
    scaled_im: Vec<f64>,
    /// `s_k |a|^2`.
    energy: Vec<f64>,
    /// The current levels `q_m` (padded with zeros), compared lane-wise.
    levels: Vec<u64>,
    /// The combined coefficients `h_d[k] + sum_m a[k][m] w_{q_m}`: of the
    /// start after `fill`, of the result after `resum` (the running sums of
    /// the sweeps live apart, see `Run`).
    sums: Vec<Complex64>,
}

impl Layout {
    /// Fills every field for the levels `indices` with rows padded by
    /// `lanes`, and the starting sums; returns whether products of gains are
    /// safe from overflow (`scoring`). `K` is the device count, or 0 when
    /// it is only known at run time.
    #[inline(always)]
    fn fill<const K: usize>(
        &mut self,
        problem: &ProblemRef<'_>,
        w: &[Complex64],
        indices: &[usize],
        lanes: usize,
    ) -> bool {
        let (devices, elements) = (problem.devices(), problem.elements());
        let stride = elements + lanes;
        self.stride = stride;
        // Every entry is overwritten below; resizing only grows the scratch.
        for field in [
            &mut self.current_re,
            &mut self.current_im,
            &mut self.scaled_re,
            &mut self.scaled_im,
            &mut self.energy,
        ] {
            field.resize(devices * stride, 0.0);
            for k in 0..devices {
                field[k * stride + elements..(k + 1) * stride].fill(0.0);
            }
        }
        self.levels.resize(stride, 0);
        for (level, &q) in self.levels.iter_mut().zip(indices) {
            *level = q as u64;
        }
        self.levels[elements..].fill(0);
        self.sums.resize(devices, Complex64::new(0.0, 0.0));
        let mut ln_bound = 0.0;
        if K > 0 {
            ln_bound = self.fill_devices::<K>(problem, w, indices, 0, ln_bound);
        } else {
            let mut first = 0;
            while first + 4 <= devices {
                ln_bound = self.fill_devices::<4>(problem, w, indices, first, ln_bound);
                first += 4;
            }
            for first in first..devices {
                ln_bound = self.fill_devices::<1>(problem, w, indices, first, ln_bound);
            }
        }
        products_fit(ln_bound)
    }

    /// [`Layout::fill`] for devices `first..first + B`; returns `ln_bound`
    /// plus their terms of the product bound.
    #[inline(always)]
    fn fill_devices<const B: usize>(
        &mut self,
        problem: &ProblemRef<'_>,
        w: &[Complex64],
        indices: &[usize],
        first: usize,
        mut ln_bound: f64,
    ) -> f64 {
        let (elements, stride) = (problem.elements(), self.stride);
        let (direct, snr) = (problem.direct(), problem.snr_scale());
        let cascaded = problem.cascaded();
        let (current_re, current_im) = (&mut self.current_re[..], &mut self.current_im[..]);
        let (scaled_re, scaled_im) = (&mut self.scaled_re[..], &mut self.scaled_im[..]);
        let energies = &mut self.energy[..];
        let mut energy: [f64; B] = std::array::from_fn(|j| direct[first + j].norm_sqr());
        let mut combined: [Complex64; B] = std::array::from_fn(|j| direct[first + j]);
        let twice: [f64; B] = std::array::from_fn(|j| 2.0 * snr[first + j]);
        // Each device's sums run in element order (`ProblemRef::combined`,
        // bit for bit); the devices advance together so that their addition
        // chains overlap.
        for (m, &q) in indices.iter().enumerate() {
            let weight = w[q];
            for j in 0..B {
                let k = first + j;
                let a = cascaded[k * elements + m];
                let at = k * stride + m;
                let power = a.norm_sqr();
                energy[j] += power;
                let current = a * weight;
                combined[j] += current;
                let scaled = a * twice[j];
                current_re[at] = current.re;
                current_im[at] = current.im;
                scaled_re[at] = scaled.re;
                scaled_im[at] = scaled.im;
                energies[at] = snr[k] * power;
            }
        }
        for j in 0..B {
            self.sums[first + j] = combined[j];
            ln_bound += ln_gain_bound(snr[first + j], elements, energy[j]);
        }
        ln_bound
    }

    /// Re-sums the final terms `a w_q` into the sums from scratch, in
    /// element order: exactly what `ProblemRef::combined` adds.
    #[inline(always)]
    fn resum<const K: usize>(&mut self, problem: &ProblemRef<'_>) {
        let devices = problem.devices();
        if K > 0 {
            self.resum_devices::<K>(problem, 0);
        } else {
            let mut first = 0;
            while first + 4 <= devices {
                self.resum_devices::<4>(problem, first);
                first += 4;
            }
            for first in first..devices {
                self.resum_devices::<1>(problem, first);
            }
        }
    }

    /// [`Layout::resum`] for devices `first..first + B`.
    #[inline(always)]
    fn resum_devices<const B: usize>(&mut self, problem: &ProblemRef<'_>, first: usize) {
        let stride = self.stride;
        let (current_re, current_im) = (&self.current_re[..], &self.current_im[..]);
        let mut sums: [Complex64; B] = std::array::from_fn(|j| problem.direct()[first + j]);
        for m in 0..problem.elements() {
            for (j, sum) in sums.iter_mut().enumerate() {
                let at = (first + j) * stride + m;
                *sum += Complex64::new(current_re[at], current_im[at]);
            }
        }
        self.sums[first..first + B].copy_from_slice(&sums);
    }
}

/// One BCD run: lay out, sweep, re-sum, and return `(sweeps, evaluations,
/// converged)`; generic over the level count `Q` and the device count `K`
/// (0 = read at run time), vectorised by `pulp`.
struct Run<'a, 'p, const Q: usize, const K: usize> {
    layout: &'a mut Layout,
    problem: &'a ProblemRef<'p>,
    w: &'a [Complex64; Q],
    indices: &'a mut [usize],
    config: &'a BcdConfig,
}

impl<const Q: usize, const K: usize> WithSimd for Run<'_, '_, Q, K> {
    type Output = (usize, u64, bool);

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> Self::Output {
        let Self {
            layout,
            problem,
            w,
            indices,
            config,
        } = self;
        let products = layout.fill::<K>(problem, w, indices, S::F64_LANES);
        let mut sweeps = |layout: &mut Layout, sums: &mut [Complex64]| {
            if products {
                sweeps::<S, Product, Q, K>(simd, layout, sums, problem, w, indices, config)
            } else {
                sweeps::<S, LogSum, Q, K>(simd, layout, sums, problem, w, indices, config)
            }
        };
        // The running sums live apart from the layout, in registers when
        // the device count is known at compile time; the final ones are
        // re-summed from scratch afterwards.
        let run = if K > 0 {
            let mut sums: [Complex64; K] = std::array::from_fn(|k| layout.sums[k]);
            sweeps(layout, &mut sums)
        } else {
            let mut sums = std::mem::take(&mut layout.sums);
            let run = sweeps(layout, &mut sums);
            layout.sums = sums;
            run
        };
        layout.resum::<K>(problem);
        run
    }
}

/// The sweeps of Algorithm 2 on lanes of elements.
#[inline(always)]
fn sweeps<S: Simd, Sc: Score, const Q: usize, const K: usize>(
    simd: S,
    layout: &mut Layout,
    sums: &mut [Complex64],
    problem: &ProblemRef<'_>,
    w: &[Complex64; Q],
    indices: &mut [usize],
    config: &BcdConfig,
) -> (usize, u64, bool) {
    let elements = indices.len();
    if elements == 0 {
        return (0, 0, true);
    }
    let devices = if K == 0 { problem.devices() } else { K };
    debug_assert_eq!(devices, problem.devices());
    let snr = &problem.snr_scale()[..devices];
    let lanes = S::F64_LANES;
    let (mut sweep, mut m, mut unchanged, mut evaluations) = (1, 0, 0, 0u64);
    loop {
        let len = lanes.min(elements - m);
        let scores = block_scores::<S, Sc, Q>(simd, layout, sums, snr, w, m);
        let verdict = verdict::<S, Sc, Q>(simd, &scores, layout, m, config.min_relative_gain);
        // Lanes before the first change saw exactly the sums the
        // sequential algorithm would have: their verdict (no change)
        // stands. The common case is a branch, not a data dependency,
        // so that the next block's loads need not wait for this one.
        let changes = verdict.changes & ((1 << len) - 1);
        let stable = if changes == 0 {
            len
        } else {
            changes.trailing_zeros() as usize
        };
        if unchanged + stable >= elements {
            evaluations += (Q * (elements - unchanged)) as u64;
            return (sweep, evaluations, true);
        }
        if changes == 0 {
            unchanged += len;
            evaluations += (Q * len) as u64;
            m += len;
        } else {
            m += stable;
            evaluations += (Q * (stable + 1)) as u64;
            let best = bytemuck::cast_slice::<S::u64s, u64>(std::slice::from_ref(&verdict.best))
                [stable] as usize;
            debug_assert_ne!(best, indices[m]);
            indices[m] = best;
            layout.levels[m] = best as u64;
            change(layout, sums, problem, &w[best], m);
            unchanged = 0;
            m += 1;
        }
        if m == elements {
            m = 0;
            sweep += 1;
            if sweep > config.max_sweeps {
                return (config.max_sweeps, evaluations, false);
            }
        }
    }
}

/// A full block of `f64` from `row[at..]` (the layout pads every row).
#[inline(always)]
fn load<S: Simd>(row: &[f64], at: usize) -> S::f64s {
    S::as_simd_f64s(&row[at..at + S::F64_LANES]).0[0]
}

/// The scores of every level for the elements `m..m + lanes`, each lane
/// computed exactly as the sequential update computes one element's.
#[inline(always)]
fn block_scores<S: Simd, Sc: Score, const Q: usize>(
    simd: S,
    layout: &Layout,
    sums: &[Complex64],
    snr: &[f64],
    w: &[Complex64; Q],
    m: usize,
) -> [S::f64s; Q] {
    let one = simd.splat_f64s(1.0);
    // `max(gain, 1)` is `if gain > 1 { gain } else { 1 }` (NaN gives 1).
    let at_least_one = |gain: S::f64s| simd.max_f64s(gain, one);
    let mut scores = [simd.splat_f64s(Sc::NEUTRAL); Q];
    // Folding into the neutral score is exact (`1 x g = g`, `0 + ln g =
    // ln g`), so the first device's fold is skipped.
    let fold = |k: usize, score: &mut S::f64s, gain: S::f64s| {
        *score = if k == 0 {
            Sc::first_lanes(simd, gain)
        } else {
            Sc::fold_lanes(simd, *score, gain)
        }
    };
    for (k, (&s, sum)) in snr.iter().zip(sums).enumerate() {
        let at = k * layout.stride + m;
        // b = sum - a w_c
        let b_re = simd.sub_f64s(simd.splat_f64s(sum.re), load::<S>(&layout.current_re, at));
        let b_im = simd.sub_f64s(simd.splat_f64s(sum.im), load::<S>(&layout.current_im, at));
        // mean = 1 + s |b|^2 + s |a|^2, in that order of additions.
        let norm = simd.add_f64s(simd.mul_f64s(b_re, b_re), simd.mul_f64s(b_im, b_im));
        let mean = simd.add_f64s(
            simd.add_f64s(one, simd.mul_f64s(simd.splat_f64s(s), norm)),
            load::<S>(&layout.energy, at),
        );
        // c = conj(b) (2 s a), as `Complex64`'s product computes it (its
        // `x - (-y)` and `x + (-y)` are `x + y` and `x - y` bit for bit).
        let (a_re, a_im) = (
            load::<S>(&layout.scaled_re, at),
            load::<S>(&layout.scaled_im, at),
        );
        let c_re = simd.add_f64s(simd.mul_f64s(b_re, a_re), simd.mul_f64s(b_im, a_im));
        let c_im = simd.sub_f64s(simd.mul_f64s(b_re, a_im), simd.mul_f64s(b_im, a_re));
        if Q == 4 {
            // w = {1, j, -1, -j}: exactly the general formula below.
            let gains = [
                simd.add_f64s(mean, c_re),
                simd.sub_f64s(mean, c_im),
                simd.sub_f64s(mean, c_re),
                simd.add_f64s(mean, c_im),
            ];
            for (score, gain) in scores.iter_mut().zip(gains) {
                fold(k, score, at_least_one(gain));
            }
        } else {
            for level in 0..Q / 2 {
                let x = simd.sub_f64s(
                    simd.mul_f64s(c_re, simd.splat_f64s(w[level].re)),
                    simd.mul_f64s(c_im, simd.splat_f64s(w[level].im)),
                );
                fold(k, &mut scores[level], at_least_one(simd.add_f64s(mean, x)));
                fold(
                    k,
                    &mut scores[level + Q / 2],
                    at_least_one(simd.sub_f64s(mean, x)),
                );
            }
        }
    }
    scores
}

/// What a block's scores say: bit `i` of `changes` is set when element
/// `m + i` changes (its best score beats the score of its current level by
/// the margin), and `best[i]` is then its new level, the lowest of the best.
struct Verdict<S: Simd> {
    changes: u64,
    best: S::u64s,
}

/// The [`Verdict`] on the elements `m..m + lanes` (scores are never NaN:
/// every gain is at least 1, so the maximum is the same in any order).
#[inline(always)]
fn verdict<S: Simd, Sc: Score, const Q: usize>(
    simd: S,
    scores: &[S::f64s; Q],
    layout: &Layout,
    m: usize,
    min_relative_gain: f64,
) -> Verdict<S> {
    let larger = |a: S::f64s, b: S::f64s| simd.max_f64s(b, a);
    // A tree of maxima: shorter than a chain, the same value.
    let mut tree = *scores;
    let mut width = Q;
    while width > 1 {
        width /= 2;
        for i in 0..width {
            tree[i] = larger(tree[i], tree[i + width]);
        }
    }
    let top = tree[0];
    let levels = S::as_simd_u64s(&layout.levels[m..m + S::F64_LANES]).0[0];
    let (mut current, mut best) = (scores[0], simd.splat_u64s(0));
    for (level, &score) in scores.iter().enumerate().skip(1).rev() {
        let here = simd.equal_u64s(levels, simd.splat_u64s(level as u64));
        current = simd.select_f64s(here, score, current);
    }
    for (level, &score) in scores.iter().enumerate().rev() {
        let tops = simd.equal_f64s(score, top);
        best = simd.select_u64s(tops, simd.splat_u64s(level as u64), best);
    }
    let threshold = Sc::threshold_lanes(simd, current, min_relative_gain);
    Verdict {
        changes: bits(simd.greater_than_f64s(top, threshold)),
        best,
    }
}

/// A lane mask as bits, lane `i` at bit `i`: AVX-512 masks are bits
/// already, other kernels' masks are all-ones or all-zeros lanes.
#[inline(always)]
fn bits<M: bytemuck::NoUninit>(mask: M) -> u64 {
    let bytes = bytemuck::bytes_of(&mask);
    if let [bits] = bytes {
        u64::from(*bits)
    } else {
        bytes
            .chunks_exact(8)
            .enumerate()
            .fold(0, |bits, (i, lane)| bits | (u64::from(lane[7] >> 7) << i))
    }
}

/// Moves element `m` to the level of weight `w_best` and updates the
/// running sums.
#[inline(always)]
fn change(
    layout: &mut Layout,
    sums: &mut [Complex64],
    problem: &ProblemRef<'_>,
    w_best: &Complex64,
    m: usize,
) {
    let (elements, stride) = (problem.elements(), layout.stride);
    for (k, sum) in sums.iter_mut().enumerate() {
        let a = problem.cascaded()[k * elements + m];
        let at = k * stride + m;
        let current = &mut layout.current_re[at];
        let b = *sum - Complex64::new(*current, layout.current_im[at]);
        let term = a * w_best;
        *current = term.re;
        layout.current_im[at] = term.im;
        *sum = b + term;
    }
}

impl Bcd {
    /// A BCD solver with a validated configuration.
    ///
    /// ```
    /// use num_complex::Complex64 as C;
    /// use rand::SeedableRng;
    /// use ris_uav_phase::{Bcd, BcdConfig, BcdInit, Codebook, ProblemRef, RandomPhases, Solver};
    /// let direct = [C::new(0.2, 0.1), C::new(-0.3, 0.0)]; // two devices, three elements
    /// let cascaded = [C::new(0.5, 0.2), C::new(-0.1, 0.4), C::new(0.3, -0.3),
    ///                 C::new(0.2, 0.2), C::new(0.4, -0.1), C::new(-0.2, 0.1)];
    /// let problem = ProblemRef::new(&direct, &cascaded, &[10.0, 10.0])?;
    /// let codebook = Codebook::new(2)?;
    /// let mut indices = [0; 3];
    /// let mut random = RandomPhases::new(rand_chacha::ChaCha8Rng::seed_from_u64(7));
    /// let start = random.solve_into(&problem, &codebook, &mut indices)?;
    /// // Warm-started from the random phases, BCD only accepts improving flips of eq. 16.
    /// let mut bcd = Bcd::new(BcdConfig { init: BcdInit::Given, ..BcdConfig::default() })?;
    /// assert!(bcd.solve_into(&problem, &codebook, &mut indices)?.objective >= start.objective);
    /// # Ok::<(), ris_uav_phase::PhaseError>(())
    /// ```
    ///
    /// # Errors
    /// As [`BcdConfig::validate`].
    pub fn new(config: BcdConfig) -> Result<Self, PhaseError> {
        config.validate()?;
        Ok(Self {
            config,
            ..Self::default()
        })
    }

    /// The configuration.
    ///
    /// ```
    /// use ris_uav_phase::{Bcd, BcdConfig, BcdInit};
    /// let config = BcdConfig { init: BcdInit::Zeros, max_sweeps: 5, ..BcdConfig::default() };
    /// assert_eq!(Bcd::new(config)?.config(), &config);
    /// assert_eq!(Bcd::default().config(), &BcdConfig::default());
    /// # Ok::<(), ris_uav_phase::PhaseError>(())
    /// ```
    pub fn config(&self) -> &BcdConfig {
        &self.config
    }

    /// Lays the problem out, runs the sweeps of Algorithm 2 on the kernel of
    /// `self.arch` and re-sums the final terms; returns `(sweeps,
    /// evaluations, converged)`.
    fn run(
        &mut self,
        problem: &ProblemRef<'_>,
        w: &[Complex64],
        indices: &mut [usize],
    ) -> (usize, u64, bool) {
        let (arch, config, layout) = (self.arch, &self.config, &mut self.layout);
        macro_rules! run {
            ($q:literal, $k:literal) => {
                arch.dispatch(Run::<$q, $k> {
                    layout,
                    problem,
                    w: w.try_into().expect("length checked"),
                    indices,
                    config,
                })
            };
        }
        // One- and two-bit codebooks with up to four devices get loops
        // unrolled over the devices; everything else runs the same code with
        // the device count read at run time.
        macro_rules! devices {
            ($q:literal) => {
                match problem.devices() {
                    1 => run!($q, 1),
                    2 => run!($q, 2),
                    3 => run!($q, 3),
                    4 => run!($q, 4),
                    _ => run!($q, 0),
                }
            };
        }
        macro_rules! levels {
            ($($q:literal)*) => {
                match w.len() {
                    2 => devices!(2),
                    4 => devices!(4),
                    $($q => run!($q, 0),)*
                    _ => unreachable!("Codebook has 2..=256 levels, a power of two"),
                }
            };
        }
        levels!(8 16 32 64 128 256)
    }
}

impl Bcd {
    /// Starts as configured and runs Algorithm 2 into `indices`, leaving the
    /// final combined coefficients in `self.layout.sums`; returns `(sweeps,
    /// evaluations, converged)`.
    fn solve_sums(
        &mut self,
        problem: &ProblemRef<'_>,
        codebook: &Codebook,
        indices: &mut [usize],
    ) -> Result<(usize, u64, bool), PhaseError> {
        check_len(problem, indices)?;
        match self.config.init {
            BcdInit::Zeros => indices.fill(0),
            BcdInit::Align(target) => {
                let device = target.resolve(problem)?;
                align_into(problem, codebook, device, indices);
            }
            BcdInit::Given => problem.check_indices(codebook, indices)?,
        }
        Ok(self.run(problem, codebook.weights(), indices))
    }
}

impl Solver for Bcd {
    fn name(&self) -> &'static str {
        "bcd"
    }

    fn solve_into(
        &mut self,
        problem: &ProblemRef<'_>,
        codebook: &Codebook,
        indices: &mut [usize],
    ) -> Result<SolveStats, PhaseError> {
        let (sweeps, evaluations, converged) = self.solve_sums(problem, codebook, indices)?;
        Ok(SolveStats {
            objective: objective_of_sums(problem.snr_scale(), &self.layout.sums),
            sweeps,
            evaluations,
            converged,
        })
    }

    fn solve_with_rates(
        &mut self,
        problem: &ProblemRef<'_>,
        codebook: &Codebook,
        indices: &mut [usize],
        rates: &mut [f64],
    ) -> Result<SolveStats, PhaseError> {
        check_rates_len(problem, rates)?;
        let (sweeps, evaluations, converged) = self.solve_sums(problem, codebook, indices)?;
        // The sums re-summed from scratch are `ProblemRef::combined`'s; the
        // objective adds the same rates in the same order as
        // `objective_of_sums` (from 0.0, device by device), so each rate is
        // computed once.
        for ((rate_k, &snr), &sum) in rates
            .iter_mut()
            .zip(problem.snr_scale())
            .zip(&self.layout.sums)
        {
            *rate_k = rate(snr, sum);
        }
        Ok(SolveStats {
            objective: rates.iter().fold(0.0, |total, &r| total + r),
            sweeps,
            evaluations,
            converged,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Algorithm 2 written plainly: every gain from the codebook weight by a
    /// full complex product, every device in a run-time loop, a sequential
    /// argmax, and the margin rule of [`BcdConfig::min_relative_gain`].
    /// Returns the indices and the sweep count.
    #[allow(clippy::needless_range_loop)] // indices as in the paper's loops
    fn reference(
        problem: &ProblemRef<'_>,
        codebook: &Codebook,
        config: &BcdConfig,
        indices: &mut [usize],
    ) -> usize {
        let (devices, elements) = (problem.devices(), problem.elements());
        let w = codebook.weights();
        let a = |k: usize, m: usize| problem.cascaded()[k * elements + m];
        let snr = problem.snr_scale();
        let products = crate::scoring::products_are_safe(problem);
        let mut sums: Vec<_> = (0..devices)
            .map(|k| problem.combined(k, codebook, indices))
            .collect();
        let mut scores = vec![0.0; w.len()];
        let mut unchanged = 0;
        for sweep in 1..=config.max_sweeps {
            for m in 0..elements {
                let current = indices[m];
                let bases: Vec<_> = (0..devices)
                    .map(|k| sums[k] - a(k, m) * w[current])
                    .collect();
                for (level, score) in scores.iter_mut().enumerate() {
                    *score = if products { 1.0 } else { 0.0 };
                    for k in 0..devices {
                        let b = bases[k];
                        let mean = 1.0 + snr[k] * b.norm_sqr() + snr[k] * a(k, m).norm_sqr();
                        let c = b.conj() * (a(k, m) * (2.0 * snr[k]));
                        let x = c.re * w[level].re - c.im * w[level].im;
                        let gain = (mean + x).max(1.0);
                        *score = if products {
                            *score * gain
                        } else {
                            *score + gain.ln()
                        };
                    }
                }
                let mut best = 0;
                for level in 1..w.len() {
                    if scores[level] > scores[best] {
                        best = level;
                    }
                }
                let threshold = if products {
                    scores[current] * (1.0 + config.min_relative_gain)
                } else {
                    scores[current] + config.min_relative_gain.ln_1p()
                };
                if best != current && scores[best] > threshold {
                    indices[m] = best;
                    for k in 0..devices {
                        sums[k] = bases[k] + a(k, m) * w[best];
                    }
                    unchanged = 0;
                } else {
                    unchanged += 1;
                    if unchanged == elements {
                        return sweep;
                    }
                }
            }
        }
        config.max_sweeps
    }

    fn cn(rng: &mut ChaCha8Rng, sd: f64) -> Complex64 {
        Complex64::new(rng.random_range(-sd..sd), rng.random_range(-sd..sd))
    }

    /// Every kernel this machine has: pulp's scalar fallback, and AVX2 and
    /// AVX-512 where the CPU has them.
    fn kernels() -> Vec<Arch> {
        let mut arches = vec![Arch::Scalar];
        #[cfg(target_arch = "x86_64")]
        {
            arches.extend(pulp::x86::V3::try_new().map(Arch::V3));
            arches.extend(pulp::x86::V4::try_new().map(Arch::V4));
        }
        arches
    }

    /// The lanes of elements on every kernel, and the specialised paths
    /// (quarter-turn levels without products, loops unrolled for K <= 4,
    /// the stored current terms), make exactly the decisions of the plain
    /// algorithm: same indices, sweeps and objective on random instances,
    /// every codebook up to 4 bits, 1 to 6 devices, products and log sums.
    #[test]
    fn specialised_paths_match_the_plain_algorithm() {
        let mut rng = ChaCha8Rng::seed_from_u64(41);
        for case in 0..600 {
            let devices = 1 + case % 6;
            let elements = [1, 2, 7, 30, 64][case / 6 % 5];
            let bits = 1 + (case / 30 % 4) as u32;
            let huge = case % 11 == 0;
            let direct: Vec<_> = (0..devices).map(|_| cn(&mut rng, 3.0)).collect();
            let cascaded: Vec<_> = (0..devices * elements).map(|_| cn(&mut rng, 1.0)).collect();
            let snr: Vec<f64> = (0..devices)
                .map(|_| {
                    if huge {
                        // 1e306 overflows some gains to inf - inf = NaN,
                        // which every kernel must floor at 1 as `max` does.
                        if case % 22 == 0 { 1e306 } else { 1e250 }
                    } else {
                        rng.random_range(0.01..2.0)
                    }
                })
                .collect();
            let problem = ProblemRef::new(&direct, &cascaded, &snr).unwrap();
            let codebook = Codebook::new(bits).unwrap();
            for max_sweeps in [1, 2, 100] {
                let config = BcdConfig {
                    init: BcdInit::Zeros,
                    max_sweeps,
                    ..BcdConfig::default()
                };
                let mut plain = vec![0; elements];
                let sweeps = reference(&problem, &codebook, &config, &mut plain);
                for arch in kernels() {
                    let mut bcd = Bcd::new(config).unwrap();
                    bcd.arch = arch;
                    let mut fast = vec![0; elements];
                    let stats = bcd.solve_into(&problem, &codebook, &mut fast).unwrap();
                    let kernel = kernel_name(arch);
                    assert_eq!(fast, plain, "case {case}, {max_sweeps} sweeps, {kernel}");
                    assert_eq!(stats.sweeps, sweeps, "case {case}, {kernel}");
                    let objective = problem.objective(&codebook, &plain).unwrap();
                    assert_eq!(
                        stats.objective.to_bits(),
                        objective.to_bits(),
                        "case {case}, {kernel}"
                    );
                }
            }
        }
    }
}
