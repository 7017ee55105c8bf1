//! [`Shard`]: a disjoint, contiguous slice of an experiment's grid.

use std::ops::Range;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::ExperimentError;

/// Slice `index` of `count` (0-based: a Slurm array task `k` of `n` is `k/n`).
///
/// A grid of `L` cells (in the grid's fixed order) is cut into `count`
/// contiguous ranges `[⌊k L / n⌋, ⌊(k + 1) L / n⌋)`: disjoint, covering, and
/// sizes differing by at most one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Shard {
    /// This slice, `0..count`.
    pub index: usize,
    /// Number of slices, at least 1.
    pub count: usize,
}

impl Shard {
    /// Shard `index` of `count`, checked.
    pub fn new(index: usize, count: usize) -> Result<Shard, ExperimentError> {
        if count == 0 || index >= count {
            return Err(ExperimentError::Invalid {
                field: "shard",
                value: format!("{index}/{count}"),
                expected: "k/n with n >= 1 and 0 <= k < n",
            });
        }
        Ok(Shard { index, count })
    }

    /// The cells of a grid of `len` cells that this shard computes.
    pub fn range(&self, len: usize) -> Range<usize> {
        let at = |k: usize| (k as u128 * len as u128 / self.count as u128) as usize;
        at(self.index)..at(self.index + 1)
    }
}

impl FromStr for Shard {
    type Err = ExperimentError;

    /// Parses `k/n`.
    fn from_str(s: &str) -> Result<Shard, ExperimentError> {
        let bad = || ExperimentError::Invalid {
            field: "shard",
            value: s.to_string(),
            expected: "k/n with n >= 1 and 0 <= k < n",
        };
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let k = k.trim().parse().map_err(|_| bad())?;
        let n = n.trim().parse().map_err(|_| bad())?;
        Shard::new(k, n)
    }
}

/// The whole grid (no sharding) or one shard of it.
pub fn selected(shard: Option<Shard>, len: usize) -> Range<usize> {
    shard.map_or(0..len, |s| s.range(len))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_grid() {
        for len in [0, 1, 7, 100, 101] {
            for n in 1..=9 {
                let mut next = 0;
                for k in 0..n {
                    let r = Shard::new(k, n).unwrap().range(len);
                    assert_eq!(r.start, next);
                    assert!(r.len() <= len / n + 1);
                    next = r.end;
                }
                assert_eq!(next, len);
            }
        }
    }

    #[test]
    fn parses_k_over_n() {
        assert_eq!(
            "2/5".parse::<Shard>().unwrap(),
            Shard { index: 2, count: 5 }
        );
        for bad in ["5/5", "1/0", "1", "a/b", "-1/3"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }
}
