//! Summaries of per-seed rows: the mean, sample standard deviation and 95 %
//! confidence interval of the mean (Student's t) of every numeric column.

use serde::Serialize;
use serde_json::{Map, Value};

/// Columns that label a row rather than measure it.
const LABELS: [&str; 1] = ["seed"];

/// One column's summary over the rows that have a number in it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ColumnSummary {
    /// Rows with a number in this column.
    pub n: usize,
    /// Their mean.
    pub mean: f64,
    /// Their sample standard deviation (`n - 1` in the denominator; `NaN` for
    /// one row).
    pub sd: f64,
    /// The 95 % confidence interval of the mean, `mean -+ t sd / sqrt(n)` with
    /// `t` Student's 97.5 % quantile for `n - 1` degrees of freedom (`NaN` for
    /// one row).
    pub ci95: [f64; 2],
}

impl ColumnSummary {
    /// The summary of `values`; `None` if there are none.
    pub fn of(values: &[f64]) -> Option<Self> {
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
        Some(ColumnSummary {
            n,
            mean,
            sd,
            ci95: [mean - half, mean + half],
        })
    }
}

/// The summary of every numeric column of `rows` (in the first row's column
/// order), skipping labels such as the seed.
pub fn summarise(rows: &[Map<String, Value>]) -> Vec<(String, ColumnSummary)> {
    let Some(first) = rows.first() else {
        return Vec::new();
    };
    first
        .keys()
        .filter(|k| !LABELS.contains(&k.as_str()))
        .filter_map(|k| {
            let values: Vec<f64> = rows
                .iter()
                .filter_map(|r| r.get(k).and_then(Value::as_f64))
                .collect();
            ColumnSummary::of(&values).map(|s| (k.clone(), s))
        })
        .collect()
}

/// The summary as four rows with the columns of `rows`: `seed` reads `mean`,
/// `sd`, `ci95_low` and `ci95_high`; numeric columns hold those statistics;
/// a text column keeps its value when every row has the same one, else is empty.
pub fn summary_rows(rows: &[Map<String, Value>]) -> Vec<Map<String, Value>> {
    let Some(first) = rows.first() else {
        return Vec::new();
    };
    let columns = summarise(rows);
    type Statistic = fn(&ColumnSummary) -> f64;
    let stats: [(&str, Statistic); 4] = [
        ("mean", |s| s.mean),
        ("sd", |s| s.sd),
        ("ci95_low", |s| s.ci95[0]),
        ("ci95_high", |s| s.ci95[1]),
    ];
    stats
        .iter()
        .map(|(label, stat)| {
            first
                .keys()
                .map(|k| {
                    let value = if LABELS.contains(&k.as_str()) {
                        Value::String((*label).to_string())
                    } else if let Some((_, s)) = columns.iter().find(|(c, _)| c == k) {
                        serde_json::Number::from_f64(stat(s)).map_or(Value::Null, Value::Number)
                    } else if rows.iter().all(|r| r.get(k) == first.get(k)) {
                        first.get(k).cloned().unwrap_or(Value::Null)
                    } else {
                        Value::Null
                    };
                    (k.clone(), value)
                })
                .collect()
        })
        .collect()
}

/// Student's t distribution's 97.5 % quantile for `df` degrees of freedom
/// (`df >= 1`): the `t` with `P(T <= t) = 0.975`, by bisection on the CDF.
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
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    if d.abs() < tiny {
        d = tiny;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..1000 {
        let m = f64::from(m);
        let m2 = 2.0 * m;
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 + aa * d;
        d = if d.abs() < tiny { tiny } else { d };
        c = 1.0 + aa / c;
        c = if c.abs() < tiny { tiny } else { c };
        d = 1.0 / d;
        h *= d * c;
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 + aa * d;
        d = if d.abs() < tiny { tiny } else { d };
        c = 1.0 + aa / c;
        c = if c.abs() < tiny { tiny } else { c };
        d = 1.0 / d;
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

    /// Mean, sd and interval of a hand-computed column; text columns kept when
    /// constant; a column missing in some rows summarised over the others.
    #[test]
    fn summaries_by_hand() {
        let rows: Vec<Map<String, Value>> =
            [(0, 1.0, Some(4.0)), (1, 2.0, None), (2, 6.0, Some(8.0))]
                .iter()
                .map(|&(seed, x, y)| {
                    let mut m = Map::new();
                    m.insert("seed".into(), seed.into());
                    m.insert("policy".into(), "greedy".into());
                    m.insert("x".into(), x.into());
                    m.insert("y".into(), y.map_or(Value::Null, Value::from));
                    m
                })
                .collect();
        let s = summarise(&rows);
        assert_eq!(
            s.iter().map(|(k, _)| k.as_str()).collect::<Vec<_>>(),
            ["x", "y"]
        );
        let x = s[0].1;
        assert_eq!((x.n, x.mean), (3, 3.0));
        // Deviations -2, -1, 3: variance 14 / 2 = 7.
        assert!((x.sd - 7f64.sqrt()).abs() < 1e-12);
        let half = 4.302_652_729_911_275 * 7f64.sqrt() / 3f64.sqrt();
        assert!((x.ci95[1] - 3.0 - half).abs() < 1e-9 && (3.0 - x.ci95[0] - half).abs() < 1e-9);
        assert_eq!((s[1].1.n, s[1].1.mean), (2, 6.0));
        let table = summary_rows(&rows);
        assert_eq!(table.len(), 4);
        assert_eq!(table[0]["seed"], "mean");
        assert_eq!(table[0]["policy"], "greedy");
        assert_eq!(table[0]["x"], 3.0);
        assert_eq!(table[3]["seed"], "ci95_high");
        assert!(ColumnSummary::of(&[]).is_none());
        assert!(ColumnSummary::of(&[5.0]).unwrap().sd.is_nan());
    }
}
