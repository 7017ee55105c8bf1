//! `findings.md`: what several UAVs, the RIS and keeping apart buy, written
//! by `ris-uav reproduce future` from its sweeps, each finding with its
//! means, 95 % intervals and a verdict that the intervals decide.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use ris_uav_stats::Interval;

use crate::figures::groups;
use crate::record::MethodName;
use crate::sweep::EPISODES_JSON;
use crate::{ExperimentError, Method, SweepFigure, SweepResult, io};

/// The file [`write_findings`] writes.
pub const FINDINGS_MD: &str = "findings.md";

/// One side of a comparison: a method at a point of a sweep.
struct Side<'a> {
    result: &'a SweepResult,
    method: Method,
    value: f64,
}

impl Side<'_> {
    /// The figure's values, one group per training seed, each in test-seed
    /// order.
    fn groups(&self, figure: SweepFigure) -> Vec<Vec<f64>> {
        groups(
            self.result,
            &self.result.arms(),
            figure,
            &MethodName::from(self.method),
            self.value,
        )
    }
}

/// The whole (unsharded or merged) sweep result of `dir`, if there is one
/// (a shard's slice is no result to state findings from).
pub(crate) fn complete(dir: &Path) -> Result<Option<SweepResult>, ExperimentError> {
    if !dir.join(EPISODES_JSON).exists() {
        return Ok(None);
    }
    let r = SweepResult::read(dir)?;
    Ok(r.shard.is_none().then_some(r))
}

/// `mean [low, high]` with two decimals.
fn show(i: &Interval) -> String {
    if i.low.is_finite() {
        format!("{:.2} [{:.2}, {:.2}]", i.mean, i.low, i.high)
    } else {
        format!("{:.2}", i.mean)
    }
}

/// The per-scenario differences `a - b`, one group per training seed: seeds
/// pair with seeds, and a side without training pairs with each of the
/// other's seeds. `None` when the sides do not cover the same scenarios.
fn paired(a: &[Vec<f64>], b: &[Vec<f64>]) -> Option<Vec<Vec<f64>>> {
    let diff = |x: &Vec<f64>, y: &Vec<f64>| -> Option<Vec<f64>> {
        (x.len() == y.len()).then(|| x.iter().zip(y).map(|(p, q)| p - q).collect())
    };
    match (a.len(), b.len()) {
        (n, m) if n == m => a.iter().zip(b).map(|(x, y)| diff(x, y)).collect(),
        (_, 1) => a.iter().map(|x| diff(x, &b[0])).collect(),
        (1, _) => b.iter().map(|y| diff(&a[0], y)).collect(),
        _ => None,
    }
}

/// One table row comparing `a` with `b` on `figure`: both intervals, the
/// paired difference and the verdict (decided only when the two intervals
/// are apart). Nothing when a side is missing.
fn row(md: &mut String, what: &str, a: &Side<'_>, b: &Side<'_>, figure: SweepFigure) {
    let (ga, gb) = (a.groups(figure), b.groups(figure));
    let (Some(ia), Some(ib)) = (Interval::crossed(&ga), Interval::crossed(&gb)) else {
        return;
    };
    let diff = paired(&ga, &gb)
        .and_then(|d| Interval::crossed(&d))
        .map_or_else(
            || "-".to_string(),
            |d| format!("{:+.2} [{:+.2}, {:+.2}]", d.mean, d.low, d.high),
        );
    let verdict = if ia.low > ib.high {
        "decided: more"
    } else if ia.high < ib.low {
        "decided: less"
    } else {
        "undecided (intervals overlap)"
    };
    let _ = writeln!(
        md,
        "| {what} | {} | {} | {} | {diff} | {verdict} |",
        a.method.label(),
        show(&ia),
        show(&ib)
    );
}

const HEADER: &str =
    "| finding | method | A | B | A - B (paired) | A vs B |\n|---|---|---|---|---|---|\n";

/// The controllers and the planner of a sweep (not the bound), in its order.
fn compared(result: &SweepResult) -> Vec<Method> {
    result
        .experiment
        .methods
        .iter()
        .copied()
        .filter(|&m| m != Method::UpperBound)
        .collect()
}

/// Each further UAV: `U = k + 1` (A) against `U = k` (B).
fn more_uavs(md: &mut String, result: &SweepResult, ris: &str, figure: SweepFigure, unit: &str) {
    let values = &result.experiment.sweep.values;
    for m in compared(result) {
        for w in values.windows(2) {
            row(
                md,
                &format!("{unit}: U = {} vs {} ({ris})", w[1], w[0]),
                &Side {
                    result,
                    method: m,
                    value: w[1],
                },
                &Side {
                    result,
                    method: m,
                    value: w[0],
                },
                figure,
            );
        }
    }
}

/// Writes `out/findings.md` from the future-work sweeps in `out` (those
/// present and whole: a shard's slice is no result). Returns its path, or
/// `None` when `out` holds none.
pub fn write_findings(out: &Path) -> Result<Option<PathBuf>, ExperimentError> {
    let read = |name: &str| complete(&out.join(name));
    let (uavs, no_ris) = (read("uavs")?, read("uavs-no-ris")?);
    let (aoi, aoi_regime) = (read("aoi-elements")?, read("aoi-elements-ris-regime")?);
    let separation = read("separation")?;
    if [&uavs, &no_ris, &aoi, &aoi_regime, &separation]
        .iter()
        .all(|r| r.is_none())
    {
        return Ok(None);
    }
    let mut md = String::from(
        "# The paper's future work: what several UAVs, the RIS and keeping apart buy\n\n\
         Written by `ris-uav reproduce future` / `ris-uav merge` from the results beside this\n\
         file. Each number is a mean over training seeds × test scenarios with its 95 %\n\
         confidence interval in brackets (both count as chance; a method without training has\n\
         only the scenarios). A - B is the mean of the per-scenario differences (the same test\n\
         scenarios on both sides). A finding is decided only when the intervals of A and B are\n\
         apart; otherwise it is undecided.\n",
    );
    if let Some(r) = &uavs {
        let _ = write!(
            md,
            "\n## 1. Each further UAV (multi-uav, M = 100 and M = 0)\n\n\
             Served devices of 100 and mean AoI (slots, lower is fresher) with U + 1 UAVs (A)\n\
             against U (B). The multi-UAV controller is one policy per training seed, trained\n\
             with 3 UAVs and flown at every U.\n\n{HEADER}"
        );
        more_uavs(
            &mut md,
            r,
            "with the RIS",
            SweepFigure::ServedVsUavs,
            "served",
        );
        if let Some(n) = &no_ris {
            more_uavs(
                &mut md,
                n,
                "without the RIS",
                SweepFigure::ServedVsUavs,
                "served",
            );
        }
        more_uavs(
            &mut md,
            r,
            "with the RIS",
            SweepFigure::AoiVsUavs,
            "mean AoI",
        );
    }
    if let (Some(r), Some(n)) = (&uavs, &no_ris) {
        let _ = write!(
            md,
            "\n## 2. What the RIS adds to a fleet (M = 100 (A) vs M = 0 (B))\n\n{HEADER}"
        );
        for figure in [SweepFigure::ServedVsUavs, SweepFigure::AoiVsUavs] {
            let unit = if figure == SweepFigure::AoiVsUavs {
                "mean AoI"
            } else {
                "served"
            };
            for m in compared(r) {
                for &u in &r.experiment.sweep.values {
                    row(
                        &mut md,
                        &format!("{unit}: U = {u}"),
                        &Side {
                            result: r,
                            method: m,
                            value: u,
                        },
                        &Side {
                            result: n,
                            method: m,
                            value: u,
                        },
                        figure,
                    );
                }
            }
        }
        if r.experiment.methods.contains(&Method::MarlBcdOurs) {
            let _ = write!(
                md,
                "\n## 3. The multi-UAV controller (A) against GreedyDeadline (B), served\n\n{HEADER}"
            );
            for (result, ris) in [(r, "with the RIS"), (n, "without the RIS")] {
                for &u in &result.experiment.sweep.values {
                    row(
                        &mut md,
                        &format!("served: U = {u} ({ris})"),
                        &Side {
                            result,
                            method: Method::MarlBcdOurs,
                            value: u,
                        },
                        &Side {
                            result,
                            method: Method::GreedyDeadlineBcd,
                            value: u,
                        },
                        SweepFigure::ServedVsUavs,
                    );
                }
            }
        }
    }
    let regimes = [(&aoi, "paper physics"), (&aoi_regime, "ris-regime physics")];
    if regimes.iter().any(|(r, _)| r.is_some()) {
        let _ = write!(
            md,
            "\n## 4. What the RIS does to the freshness of the data (2 UAVs, AoI objective)\n\n\
             Mean AoI at M = 100 (A) against M = 0 (B): a negative difference is the RIS\n\
             lowering the age.\n\n{HEADER}"
        );
        for (r, regime) in regimes {
            let Some(r) = r else { continue };
            let values = &r.experiment.sweep.values;
            let (Some(&lo), Some(&hi)) = (values.first(), values.last()) else {
                continue;
            };
            for m in compared(r) {
                row(
                    &mut md,
                    &format!("mean AoI: M = {hi} vs {lo} ({regime})"),
                    &Side {
                        result: r,
                        method: m,
                        value: hi,
                    },
                    &Side {
                        result: r,
                        method: m,
                        value: lo,
                    },
                    SweepFigure::AoiVsElements,
                );
            }
        }
    }
    if let Some(r) = &separation {
        let _ = write!(
            md,
            "\n## 5. What keeping apart costs (3 UAVs, M = 100)\n\n\
             Served devices and blocked moves (moves the separation shield turned into\n\
             hovering, per episode) at each d_min (A) against d_min = 0 (B).\n\n{HEADER}"
        );
        let values = &r.experiment.sweep.values;
        if let Some((&base, rest)) = values.split_first() {
            for figure in [
                SweepFigure::ServedVsSeparation,
                SweepFigure::BlockedVsSeparation,
            ] {
                let unit = if figure == SweepFigure::ServedVsSeparation {
                    "served"
                } else {
                    "blocked moves"
                };
                for m in compared(r) {
                    for &d in rest {
                        row(
                            &mut md,
                            &format!("{unit}: d_min = {d} m vs {base} m"),
                            &Side {
                                result: r,
                                method: m,
                                value: d,
                            },
                            &Side {
                                result: r,
                                method: m,
                                value: base,
                            },
                            figure,
                        );
                    }
                }
            }
        }
    }
    let path = out.join(FINDINGS_MD);
    io::write_text(&path, &md)?;
    Ok(Some(path))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{EpisodeRecord, FutureProfile};
    use ris_uav_env::EpisodeMetrics;

    /// A sweep of `name` with GreedyDeadline only, at `U = 1, 2`, whose
    /// scenarios served `served[point][scenario]` devices.
    fn result(name: &str, served: [[u32; 3]; 2]) -> SweepResult {
        let mut experiment = FutureProfile::quick().sweep(name).unwrap();
        experiment.methods = vec![Method::GreedyDeadlineBcd];
        experiment.sweep.values = vec![1.0, 2.0];
        experiment.test_seeds.count = 3;
        let mut records = Vec::new();
        for (p, row) in served.iter().enumerate() {
            for (j, &n) in row.iter().enumerate() {
                let mut metrics = EpisodeMetrics::default();
                metrics.served = n;
                records.push(EpisodeRecord {
                    method: Method::GreedyDeadlineBcd.into(),
                    training_seed: None,
                    value: experiment.sweep.values[p],
                    seed: experiment.test_seeds.first + j as u64,
                    metrics,
                    fleet: None,
                });
            }
        }
        SweepResult {
            experiment,
            shard: None,
            records,
            curves: Vec::new(),
            extra_methods: Vec::new(),
        }
    }

    /// A finding is decided when the two intervals are apart, and undecided
    /// when they overlap even if every scenario moves the same way; the
    /// paired difference is reported either way.
    #[test]
    fn findings_are_decided_by_apart_intervals() {
        let out = std::env::temp_dir().join(format!("ris-uav-findings-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        result("uavs", [[10, 11, 12], [20, 21, 22]])
            .write(&out.join("uavs"))
            .unwrap();
        result("uavs-no-ris", [[10, 20, 30], [12, 22, 32]])
            .write(&out.join("uavs-no-ris"))
            .unwrap();
        let md = std::fs::read_to_string(write_findings(&out).unwrap().unwrap()).unwrap();
        let line = |what: &str| {
            md.lines()
                .find(|l| l.starts_with(&format!("| {what} |")))
                .unwrap_or_else(|| panic!("no row {what}: {md}"))
                .to_string()
        };
        let with = line("served: U = 2 vs 1 (with the RIS)");
        assert!(with.contains("| 21.00 [18.52, 23.48] | 11.00 [8.52, 13.48] | +10.00 [+10.00, +10.00] | decided: more |"), "{with}");
        let without = line("served: U = 2 vs 1 (without the RIS)");
        assert!(
            without.contains("+2.00 [+2.00, +2.00] | undecided (intervals overlap) |"),
            "{without}"
        );
        // The RIS at U = 1: 11 against 20 devices, intervals overlapping.
        let ris = line("served: U = 1");
        assert!(
            ris.contains("| 11.00 [8.52, 13.48] | 20.00 [-4.84, 44.84] | -9.00"),
            "{ris}"
        );
        assert!(ris.ends_with("undecided (intervals overlap) |"), "{ris}");
        // Absent experiments leave their sections out.
        assert!(!md.contains("## 4.") && !md.contains("## 5."));
        std::fs::remove_dir_all(&out).unwrap();
        assert!(write_findings(&out).unwrap().is_none());
    }

    /// Seeds pair with seeds; one untrained group pairs with every seed;
    /// scenario counts must agree.
    #[test]
    fn differences_pair_scenarios() {
        let a = vec![vec![3.0, 5.0], vec![4.0, 6.0]];
        let b = vec![vec![1.0, 1.0]];
        assert_eq!(
            paired(&a, &b).unwrap(),
            vec![vec![2.0, 4.0], vec![3.0, 5.0]]
        );
        assert_eq!(
            paired(&b, &a).unwrap(),
            vec![vec![-2.0, -4.0], vec![-3.0, -5.0]]
        );
        assert_eq!(
            paired(&a, &a).unwrap(),
            vec![vec![0.0, 0.0], vec![0.0, 0.0]]
        );
        assert!(paired(&a, &[vec![1.0]]).is_none());
        assert!(paired(&a, &[vec![1.0, 2.0], vec![1.0, 2.0], vec![1.0, 2.0]]).is_none());
    }
}
