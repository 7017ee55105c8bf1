//! `claims.md`: the paper's six headline claims beside the numbers a
//! reproduction measured, per regime, with the 95 % intervals that decide them.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use ris_uav_stats::Interval;

use crate::convergence::{base_value, curve};
use crate::figures::{PointSummary, summarise};
use crate::record::CURVE_METHODS;
use crate::{
    EPISODES_JSON, ExperimentError, Method, REGIMES, SweepFigure, SweepResult, TrajectoryResult, io,
};

/// The file [`write_claims`] writes.
pub const CLAIMS_MD: &str = "claims.md";

/// What a reproduction of one regime holds (absent experiments are `None`).
struct Regime {
    preset: &'static str,
    elements: Option<SweepResult>,
    devices: Option<SweepResult>,
    data_size: Option<SweepResult>,
    trajectory: Option<TrajectoryResult>,
}

impl Regime {
    fn read(out: &Path, preset: &'static str) -> Result<Option<Regime>, ExperimentError> {
        let dir = out.join(preset);
        if !dir.is_dir() {
            return Ok(None);
        }
        let sweep = |name: &str| -> Result<Option<SweepResult>, ExperimentError> {
            let d = dir.join(name);
            if !d.join(EPISODES_JSON).exists() {
                return Ok(None);
            }
            let r = SweepResult::read(&d)?;
            // A shard's slice is not a result to state claims from.
            Ok(r.shard.is_none().then_some(r))
        };
        let trajectory = dir.join("trajectory");
        Ok(Some(Regime {
            preset,
            elements: sweep("elements")?,
            devices: sweep("devices")?,
            data_size: sweep("data-size")?,
            trajectory: if trajectory.join(crate::trajectory::TRAJECTORY_JSON).exists() {
                Some(TrajectoryResult::read(&trajectory)?)
            } else {
                None
            },
        }))
    }
}

/// `mean [low, high]` with two decimals.
fn show(i: &Interval) -> String {
    if i.low.is_finite() {
        format!("{:.2} [{:.2}, {:.2}]", i.mean, i.low, i.high)
    } else {
        format!("{:.2}", i.mean)
    }
}

/// Whether interval `a` lies above `b`: "yes" when apart, "no" when below
/// and apart, "undecided" when they overlap.
fn above(a: &Interval, b: &Interval) -> &'static str {
    if a.low > b.high {
        "yes"
    } else if a.high < b.low {
        "no"
    } else {
        "undecided (intervals overlap)"
    }
}

/// The interval of `method` at `value` among a figure's summary `rows`.
fn at(rows: &[PointSummary], method: Method, value: f64) -> Option<Interval> {
    rows.iter()
        .find(|p| p.method == method && p.value == value)
        .map(|p| p.interval)
}

/// The first and last swept values.
fn ends(result: &SweepResult) -> Option<(f64, f64)> {
    let v = &result.experiment.sweep.values;
    Some((*v.first()?, *v.last()?))
}

/// Controllers a claim compares: every method except the reference levels.
fn controllers(result: &SweepResult) -> impl Iterator<Item = Method> + '_ {
    result
        .experiment
        .methods
        .iter()
        .copied()
        .filter(|m| !m.is_reference())
}

/// Claim 1 (Fig. 3): per curve method, the return at iteration 1 and at the
/// end, and the first iteration whose 20-iteration mean reaches 95 % of the
/// final level (the mean of the last 10 % of iterations).
fn claim1(r: &Regime, md: &mut String) -> Result<(), ExperimentError> {
    let Some(result) = &r.elements else {
        return Ok(());
    };
    let Some(value) = base_value(result)? else {
        return Ok(());
    };
    for method in CURVE_METHODS {
        let line = curve(result, method, value);
        let Some(last) = line.last() else { continue };
        let means: Vec<f64> = line.iter().map(|c| c.2.mean).collect();
        let tail = (means.len() / 10).max(1);
        let level = means[means.len() - tail..].iter().sum::<f64>() / tail as f64;
        let window = 20.min(means.len());
        let settle = (window..=means.len())
            .find(|&k| means[k - window..k].iter().sum::<f64>() / window as f64 >= 0.95 * level)
            .map(|k| line[k - 1].0);
        let _ = writeln!(
            md,
            "| {} | {} | {:.2} at iteration 1, {} at iteration {}; 95 % of the final level {:.2} from iteration {} | {} | settles after ~500 iterations |",
            r.preset,
            method.label(),
            line[0].2.mean,
            show(&last.2),
            last.0,
            level,
            settle.map_or("never".into(), |s| s.to_string()),
            settle.map_or("n/a".into(), |s| format!(
                "{:.2}x the paper's 500",
                s as f64 / 500.0
            )),
        );
    }
    Ok(())
}

/// Claim 2 (Fig. 4): served devices without and with the RIS.
fn claim2(r: &Regime, md: &mut String) -> Result<(), ExperimentError> {
    let Some(t) = &r.trajectory else {
        return Ok(());
    };
    for (panels, who) in [
        (&t.panels, "DRL + BCD (paper's formulation)"),
        (&t.ours, "DRL + BCD (ours)"),
    ] {
        if panels.is_empty() {
            continue;
        }
        let served: Vec<String> = panels
            .iter()
            .map(|p| {
                format!(
                    "{} of {} at M = {}",
                    p.metrics.served, p.metrics.devices, p.elements
                )
            })
            .collect();
        let diff = match panels.as_slice() {
            [without, with] => i64::from(with.metrics.served) - i64::from(without.metrics.served),
            _ => 0,
        };
        let _ = writeln!(
            md,
            "| {} | {who}, one scenario | {} | with − without: {diff:+} | 6 of 10 with RIS vs 3 without (+3) |",
            r.preset,
            served.join(", "),
        );
    }
    Ok(())
}

/// A growth claim (3 and 6): per method, the metric at the first and last
/// swept value (`M = 0` is the world without RIS), their ratio, and whether
/// the last lies above the first.
fn growth(
    r: &Regime,
    figure: SweepFigure,
    paper: &str,
    md: &mut String,
) -> Result<(), ExperimentError> {
    let Some(result) = &r.elements else {
        return Ok(());
    };
    let Some((lo, hi)) = ends(result) else {
        return Ok(());
    };
    let rows = summarise(result, figure);
    for method in controllers(result) {
        let (Some(a), Some(b)) = (at(&rows, method, lo), at(&rows, method, hi)) else {
            continue;
        };
        let _ = writeln!(
            md,
            "| {} | {} | {} at M = {lo}, {} at M = {hi} | {:.2}x; grows: {} | {paper} |",
            r.preset,
            method.label(),
            show(&a),
            show(&b),
            b.mean / a.mean,
            above(&b, &a),
        );
    }
    Ok(())
}

/// Claim 4 (Fig. 6): at every I, the DRL methods against the best other
/// controller.
fn claim4(r: &Regime, md: &mut String) -> Result<(), ExperimentError> {
    let Some(result) = &r.devices else {
        return Ok(());
    };
    let rows = summarise(result, SweepFigure::Fig6);
    for method in [Method::DrlBcd, Method::DrlBcdOurs] {
        for &value in &result.experiment.sweep.values {
            let Some(a) = at(&rows, method, value) else {
                continue;
            };
            let next = controllers(result)
                .filter(|&m| m != method)
                .filter_map(|m| at(&rows, m, value).map(|i| (m, i)))
                .max_by(|x, y| x.1.mean.total_cmp(&y.1.mean));
            let Some((m, b)) = next else { continue };
            let _ = writeln!(
                md,
                "| {} | {} at I = {value} | {} % vs {} {} % | {:.2}x; leads: {} | ~90 % at I = 10, > 1.5x the next method |",
                r.preset,
                method.label(),
                show(&a),
                m.label(),
                show(&b),
                a.mean / b.mean,
                above(&a, &b),
            );
        }
    }
    Ok(())
}

/// Claim 5 (Fig. 7): the share at the smallest and largest Z, and the gap of
/// the DRL methods to the best of the paper's baselines.
fn claim5(r: &Regime, md: &mut String) -> Result<(), ExperimentError> {
    let Some(result) = &r.data_size else {
        return Ok(());
    };
    let Some((lo, hi)) = ends(result) else {
        return Ok(());
    };
    let rows = summarise(result, SweepFigure::Fig7);
    let best_baseline = |v: f64| {
        Method::PAPER[1..]
            .iter()
            .filter_map(|&m| at(&rows, m, v))
            .max_by(|x, y| x.mean.total_cmp(&y.mean))
    };
    let (Some(b_lo), Some(b_hi)) = (best_baseline(lo), best_baseline(hi)) else {
        return Ok(());
    };
    for method in [
        Method::DrlBcd,
        Method::DrlBcdOurs,
        Method::GreedyDeadlineBcd,
    ] {
        let (Some(a), Some(b)) = (at(&rows, method, lo), at(&rows, method, hi)) else {
            continue;
        };
        let _ = writeln!(
            md,
            "| {} | {} | {} % at Z = {lo}, {} % at Z = {hi}; falls: {} | gap to the best paper baseline: {:+.2} points at Z = {lo}, {:+.2} at Z = {hi} | falls with Z; the gap widens at 90 bits |",
            r.preset,
            method.label(),
            show(&a),
            show(&b),
            above(&a, &b),
            a.mean - b_lo.mean,
            b.mean - b_hi.mean,
        );
    }
    Ok(())
}

/// Writes `out/claims.md` from the unsharded results of the regimes found
/// in `out` (`out/<preset>/` for each of [`REGIMES`]); returns its path, or
/// `None` when no regime has results.
pub fn write_claims(out: &Path) -> Result<Option<PathBuf>, ExperimentError> {
    let mut regimes = Vec::new();
    for preset in REGIMES {
        if let Some(r) = Regime::read(out, preset)? {
            regimes.push(r);
        }
    }
    if regimes.is_empty() {
        return Ok(None);
    }
    let mut md = String::from(
        "# The paper's claims and our numbers\n\n\
         Written by `ris-uav reproduce` / `ris-uav merge` from the results beside this file.\n\
         Each number is a mean over training seeds × test scenarios, with its 95 % confidence\n\
         interval in brackets (both the training seed and the test scenario count as chance;\n\
         docs/reproduction.md explains the interval). \"above\", \"grows\", \"leads\" and\n\
         \"falls\" are decided by the intervals: yes or no when they are apart, undecided when\n\
         they overlap.\n",
    );
    let header =
        "| preset | method | ours | ratio or difference | paper |\n|---|---|---|---|---|\n";
    type Claim = dyn Fn(&Regime, &mut String) -> Result<(), ExperimentError>;
    let sections: [(&str, &Claim); 6] = [
        (
            "1. Convergence: the reward rises and settles after ~500 iterations (Fig. 3)",
            &claim1,
        ),
        (
            "2. With RIS (M = 50) the UAV serves 6 of 10 devices vs 3 without (Fig. 4)",
            &claim2,
        ),
        (
            "3. Served devices grow with M; DRL + BCD ~7x the no-RIS case at M = 100 (Fig. 5)\n\n\
             M = 0 is the world without RIS (an agent of that point is trained and played without \
             one), so the ratio column is the claim's ratio",
            &|r, md| growth(r, SweepFigure::Fig5, "grows with M; ~7x at M = 100", md),
        ),
        (
            "4. DRL + BCD serves ~9 of 10 at I = 10 and stays > 50 % above the next method (Fig. 6)",
            &claim4,
        ),
        (
            "5. The served share falls with the data size; the gap widens at 90 bits (Fig. 7)",
            &claim5,
        ),
        (
            "6. Energy efficiency grows with M, ~5x at M = 100 vs none (Fig. 8)",
            &|r, md| growth(r, SweepFigure::Fig8, "~5x at M = 100 vs M = 0", md),
        ),
    ];
    for (title, claim) in sections {
        let _ = write!(md, "\n## {title}\n\n{header}");
        for r in &regimes {
            claim(r, &mut md)?;
        }
    }
    let path = out.join(CLAIMS_MD);
    io::write_text(&path, &md)?;
    Ok(Some(path))
}
