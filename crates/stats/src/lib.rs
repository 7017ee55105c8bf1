//! Means and 95 % confidence intervals of episode metrics over seeds, for
//! the experiments and the command line.
//!
//! Two designs occur: episodes of one policy on `n` test scenarios
//! ([`Interval::of`], Student's t), and episodes of `s` independently trained
//! agents on the same `n` test scenarios ([`Interval::crossed`]), where both
//! the training seed and the test scenario are random draws.
//!
//! ```
//! use ris_uav_stats::Interval;
//!
//! let one = Interval::of(&[1.0, 2.0, 6.0]).unwrap();
//! assert_eq!(one.mean, 3.0);
//! // Two agents on the same three scenarios.
//! let two = Interval::crossed(&[vec![1.0, 2.0, 6.0], vec![2.0, 3.0, 7.0]]).unwrap();
//! assert_eq!(two.mean, 3.5);
//! assert!(two.low < 3.5 && 3.5 < two.high);
//! ```

use serde::{Deserialize, Serialize};

/// A mean with its sample standard deviation and 95 % confidence interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Interval {
    /// Values averaged (episodes).
    pub n: usize,
    /// Their mean.
    pub mean: f64,
    /// Their sample standard deviation (`n - 1` in the denominator; `NaN` for
    /// one value).
    pub sd: f64,
    /// Lower end of the 95 % confidence interval of the mean (`NaN` when it
    /// cannot be estimated: one value).
    pub low: f64,
    /// Upper end, see [`low`](Self::low).
    pub high: f64,
}

impl Interval {
    /// The interval's half-width (`NaN` when there is none).
    pub fn half_width(&self) -> f64 {
        0.5 * (self.high - self.low)
    }

    /// Mean, sd and the Student's t interval `mean -+ t sd / sqrt(n)` (`t` the
    /// 97.5 % quantile for `n - 1` degrees of freedom) of independent values;
    /// `None` if there are none.
    pub fn of(values: &[f64]) -> Option<Interval> {
        let n = values.len();
        if n == 0 {
            return None;
        }
        let mean = values.iter().sum::<f64>() / n as f64;
        let (sd, half) = if n > 1 {
            let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
            let sd = var.sqrt();
            (sd, student_t_975(n as f64 - 1.0) * sd / (n as f64).sqrt())
        } else {
            (f64::NAN, f64::NAN)
        };
        Some(Interval {
            n,
            mean,
            sd,
            low: mean - half,
            high: mean + half,
        })
    }

    /// The grand mean of `groups[k][j]`, the value of training seed `k` on test
    /// scenario `j` (every group the same scenarios in the same order), with an
    /// interval that counts both sources of chance.
    ///
    /// Model: `y_kj = mu + a_k + b_j + e_kj` with independent seed effects
    /// `a`, scenario effects `b` and residuals `e`. With `s` seeds and `n`
    /// scenarios, the mean squares `MS_seed = n sum_k (ybar_k. - ybar)^2 / (s - 1)`
    /// and `MS_scen = s sum_j (ybar_.j - ybar)^2 / (n - 1)` give the
    /// variance estimate `V = (MS_seed + MS_scen) / (s n)` of the grand mean
    /// (conservative: its expectation exceeds the true variance by
    /// `sigma_e^2 / (s n)`), and the interval is `ybar -+ t sqrt(V)` with
    /// Satterthwaite's degrees of freedom; `V` is at least the variance of a
    /// mean of `s n` independent values, `sd^2 / (s n)`. One seed reduces it to
    /// [`Interval::of`] over the scenarios, one scenario to [`Interval::of`]
    /// over the seeds. With 2-3 seeds and the seed effect dominant, the
    /// coverage is somewhat below 95 % (about 93 % in this module's
    /// simulation test with 3 seeds). `None` when there is no value or the
    /// groups differ in length.
    pub fn crossed(groups: &[Vec<f64>]) -> Option<Interval> {
        let s = groups.len();
        let n = groups.first()?.len();
        if n == 0 || groups.iter().any(|g| g.len() != n) {
            return None;
        }
        let all: Vec<f64> = groups.iter().flatten().copied().collect();
        if s == 1 || n == 1 {
            return Interval::of(&all);
        }
        let mut out = Interval::of(&all)?;
        let grand = out.mean;
        let (sf, nf) = (s as f64, n as f64);
        let seed_means = groups.iter().map(|g| g.iter().sum::<f64>() / nf);
        let ms_seed = nf * seed_means.map(|m| (m - grand).powi(2)).sum::<f64>() / (sf - 1.0);
        let ms_scen = sf
            * (0..n)
                .map(|j| (groups.iter().map(|g| g[j]).sum::<f64>() / sf - grand).powi(2))
                .sum::<f64>()
            / (nf - 1.0);
        let (va, vb) = (ms_seed / (sf * nf), ms_scen / (sf * nf));
        // The variance of the mean of independent values is a lower bound of
        // the grand mean's (seed and scenario effects only add to it): it
        // keeps a small sample whose seed and scenario means happen to agree
        // from a zero-width interval.
        let iid = out.sd * out.sd / (sf * nf);
        let (var, df) = if va + vb >= iid {
            let v = va + vb;
            (v, v * v / (va * va / (sf - 1.0) + vb * vb / (nf - 1.0)))
        } else {
            (iid, sf * nf - 1.0)
        };
        let half = if var > 0.0 {
            student_t_975(df) * var.sqrt()
        } else {
            0.0
        };
        out.low = grand - half;
        out.high = grand + half;
        Some(out)
    }
}

/// Student's t distribution's 97.5 % quantile for `df` degrees of freedom
/// (`df > 0`, not necessarily whole): the `t` with `P(T <= t) = 0.975`, by
/// bisection on the CDF.
pub fn student_t_975(df: f64) -> f64 {
    // P(|T| > t) = I_{df / (df + t^2)}(df / 2, 1 / 2) = 0.05.
    let tail = |t: f64| regularized_beta(df / (df + t * t), df / 2.0, 0.5);
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    while tail(hi) > 0.05 {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if tail(mid) > 0.05 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The regularized incomplete beta function `I_x(a, b)` (continued fraction,
/// Numerical Recipes' `betai`).
fn regularized_beta(x: f64, a: f64, b: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln();
    if x < (a + 1.0) / (a + b + 2.0) {
        ln_front.exp() * beta_fraction(x, a, b) / a
    } else {
        1.0 - ln_front.exp() * beta_fraction(1.0 - x, b, a) / b
    }
}

/// The continued fraction of the incomplete beta function (modified Lentz).
fn beta_fraction(x: f64, a: f64, b: f64) -> f64 {
    let tiny = 1e-300;
    let guard = |v: f64| if v.abs() < tiny { tiny } else { v };
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 / guard(1.0 - qab * x / qap);
    let mut h = d;
    for m in 1..1000 {
        let m = f64::from(m);
        let m2 = 2.0 * m;
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 / guard(1.0 + aa * d);
        c = guard(1.0 + aa / c);
        h *= d * c;
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 / guard(1.0 + aa * d);
        c = guard(1.0 + aa / c);
        let delta = d * c;
        h *= delta;
        if (delta - 1.0).abs() < 1e-15 {
            break;
        }
    }
    h
}

/// `ln Gamma(x)` for `x > 0` (Lanczos, g = 7, 9 terms).
fn ln_gamma(x: f64) -> f64 {
    const G: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection: Gamma(x) Gamma(1 - x) = pi / sin(pi x).
        return (std::f64::consts::PI / (std::f64::consts::PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let t = x + 7.5;
    let sum = G[1..]
        .iter()
        .enumerate()
        .fold(G[0], |s, (i, g)| s + g / (x + i as f64 + 1.0));
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + sum.ln()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The quantile in closed form for 1 and 2 degrees of freedom, the
    /// textbook table's values, and the normal quantile in the limit.
    #[test]
    fn student_quantiles_are_exact() {
        let cauchy = (std::f64::consts::PI * 0.475).tan();
        assert!((student_t_975(1.0) - cauchy).abs() < 1e-9);
        let p: f64 = 0.975;
        let two = (2.0 * p - 1.0) / (2.0 * p * (1.0 - p)).sqrt();
        assert!((student_t_975(2.0) - two).abs() < 1e-9);
        for (df, t) in [(4.0, 2.776), (9.0, 2.262), (29.0, 2.045), (99.0, 1.984)] {
            assert!(
                (student_t_975(df) - t).abs() < 5e-4,
                "{df}: {}",
                student_t_975(df)
            );
        }
        assert!((student_t_975(1e7) - 1.959_964).abs() < 1e-5);
    }

    /// Mean, sd and interval of a hand-computed sample; none for no values,
    /// no interval for one.
    #[test]
    fn one_way_by_hand() {
        let x = Interval::of(&[1.0, 2.0, 6.0]).unwrap();
        assert_eq!((x.n, x.mean), (3, 3.0));
        // Deviations -2, -1, 3: variance 14 / 2 = 7.
        assert!((x.sd - 7f64.sqrt()).abs() < 1e-12);
        let half = 4.302_652_729_911_275 * 7f64.sqrt() / 3f64.sqrt();
        assert!((x.high - 3.0 - half).abs() < 1e-9 && (3.0 - x.low - half).abs() < 1e-9);
        assert!((x.half_width() - half).abs() < 1e-9);
        assert!(Interval::of(&[]).is_none());
        let single = Interval::of(&[5.0]).unwrap();
        assert!(single.sd.is_nan() && single.low.is_nan());
    }

    /// Two seeds on two scenarios, by hand: y = [[1, 3], [3, 7]]. Grand mean
    /// 3.5; seed means 2, 5: MS_seed = 2 (2.25 + 2.25) / 1 = 9; scenario
    /// means 2, 5: MS_scen = 9; V = 18 / 4 = 4.5, df = 4.5^2 / (2 * 2.25^2) = 2.
    #[test]
    fn crossed_by_hand() {
        let c = Interval::crossed(&[vec![1.0, 3.0], vec![3.0, 7.0]]).unwrap();
        assert_eq!((c.n, c.mean), (4, 3.5));
        let half = student_t_975(2.0) * 4.5f64.sqrt();
        assert!((c.high - 3.5 - half).abs() < 1e-9 && (3.5 - c.low - half).abs() < 1e-9);
    }

    /// One seed is the scenario interval; one scenario the seed interval;
    /// equal values give a zero-width interval; seed and scenario means that
    /// agree by chance give the interval of independent values, not zero
    /// width; ragged groups give none.
    #[test]
    fn crossed_reduces_to_one_way() {
        let lucky = Interval::crossed(&[vec![1.0, 2.0], vec![2.0, 1.0]]).unwrap();
        assert_eq!(lucky, Interval::of(&[1.0, 2.0, 2.0, 1.0]).unwrap());
        let scen = [1.0, 2.0, 6.0];
        assert_eq!(Interval::crossed(&[scen.to_vec()]), Interval::of(&scen));
        let one = Interval::crossed(&[vec![1.0], vec![2.0], vec![6.0]]);
        assert_eq!(one, Interval::of(&scen));
        let flat = Interval::crossed(&[vec![2.0, 2.0], vec![2.0, 2.0]]).unwrap();
        assert_eq!((flat.low, flat.high), (2.0, 2.0));
        assert!(Interval::crossed(&[vec![1.0, 2.0], vec![1.0]]).is_none());
        assert!(Interval::crossed(&[]).is_none());
    }

    /// Independent seed and scenario effects (3 seeds, 20 scenarios, effect
    /// sds 2 and 1, residual 0.5): the interval covers the true mean in about
    /// 93 % of 2 000 simulated experiments (at least 91 %; Satterthwaite's
    /// degrees of freedom are slightly liberal at 2-3), where the interval over
    /// the episodes as if independent covers it in about a third.
    #[test]
    fn crossed_interval_covers_the_mean() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut normal = move || {
            // Box-Muller.
            let (u, v): (f64, f64) = (rng.random_range(1e-12..1.0), rng.random());
            (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
        };
        let (mut crossed, mut naive) = (0, 0);
        for _ in 0..2000 {
            let a: Vec<f64> = (0..3).map(|_| 2.0 * normal()).collect();
            let b: Vec<f64> = (0..20).map(|_| normal()).collect();
            let groups: Vec<Vec<f64>> = a
                .iter()
                .map(|ak| b.iter().map(|bj| ak + bj + 0.5 * normal()).collect())
                .collect();
            let c = Interval::crossed(&groups).unwrap();
            crossed += usize::from(c.low <= 0.0 && 0.0 <= c.high);
            let all: Vec<f64> = groups.concat();
            let i = Interval::of(&all).unwrap();
            naive += usize::from(i.low <= 0.0 && 0.0 <= i.high);
        }
        assert!(crossed >= 1820, "crossed covered {crossed} of 2000");
        assert!(naive < 1000, "naive covered {naive} of 2000");
    }
}

/// The crate README's example, compiled and run as a doctest so it stays true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
