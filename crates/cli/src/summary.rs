//! Summaries of per-seed rows: the mean, sample standard deviation and 95 %
//! confidence interval of the mean (Student's t, [`Interval::of`]) of every
//! numeric column.

use ris_uav_stats::Interval;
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
        Interval::of(values).map(|i| ColumnSummary {
            n: i.n,
            mean: i.mean,
            sd: i.sd,
            ci95: [i.low, i.high],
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

#[cfg(test)]
mod tests {
    use super::*;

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
