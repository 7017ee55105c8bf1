//! Fig. 3: the training curves of a sweep's own DRL + BCD agents at the base
//! point (the paper's formulation and ours), mean and 95 % interval over the
//! training seeds.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use ris_uav_scenario::ScenarioConfig;
use ris_uav_stats::Interval;

use crate::plot::{Axes, Series, line_chart};
use crate::record::{CURVE_METHODS, TrainingCurve, TrainingRow};
use crate::{ExperimentError, Method, SweepResult, io};

/// Fig. 3's title and axes.
const FIG3_AXES: Axes<'static> = Axes {
    title: "Fig. 3: DRL agent convergence",
    x: "PPO iteration",
    y: "training return per episode",
    y_counts: false,
};

/// A curve's legend label (the reward it was trained on, the seeds it
/// averages) and whether it has a band (more than one seed).
fn curve_label(method: Method, shaping: f64, seeds: usize) -> (String, bool) {
    let reward = if method == Method::DrlBcdOurs || shaping == 0.0 {
        "served".to_string()
    } else {
        format!("served + {shaping} shaping")
    };
    let band = if seeds > 1 { ", 95 % band" } else { "" };
    (
        format!(
            "{} [{reward}], mean of {seeds} seed{}{band}",
            method.label(),
            if seeds == 1 { "" } else { "s" }
        ),
        seeds > 1,
    )
}

/// File of every curve of a sweep as CSV.
pub const TRAINING_CSV: &str = "training.csv";

/// One line of Fig. 3: per iteration `(iteration, env_steps, interval of the
/// seeds' mean returns)`.
pub type Curve = Vec<(u64, u64, Interval)>;

/// The swept value of the sweep's base point (the base preset itself), if the
/// sweep passes through it.
pub fn base_value(result: &SweepResult) -> Result<Option<f64>, ExperimentError> {
    let base = ScenarioConfig::preset(&result.experiment.sweep.base)?;
    Ok(result
        .experiment
        .sweep
        .points()?
        .into_iter()
        .find(|(_, c)| *c == base)
        .map(|(v, _)| v))
}

/// The mean training return of `method`'s agents at `value`, per iteration,
/// over the seeds that finished an episode in it.
pub fn curve(result: &SweepResult, method: Method, value: f64) -> Curve {
    let runs: Vec<&TrainingCurve> = result
        .curves
        .iter()
        .filter(|c| c.method == method && c.value == value)
        .collect();
    let last = runs
        .iter()
        .flat_map(|c| c.rows.iter().map(|r| r.iteration))
        .max()
        .unwrap_or(0);
    (1..=last)
        .filter_map(|it| {
            let at: Vec<&TrainingRow> = runs
                .iter()
                .filter_map(|c| c.rows.iter().find(|r| r.iteration == it))
                .collect();
            let returns: Vec<f64> = at.iter().filter_map(|r| r.mean_return).collect();
            let steps = at.first()?.env_steps;
            Interval::of(&returns).map(|i| (it, steps, i))
        })
        .collect()
}

/// Writes `training.csv` (every curve of the sweep:
/// `method,training_seed,value,iteration,env_steps,mean_return,rolling_return`)
/// and, if the sweep passes through its base point, `fig3.csv`
/// (`method,iteration,env_steps,runs,mean_return,ci95_low,ci95_high`) and
/// `fig3.svg` / `fig3.png` (the mean over training seeds with its 95 % band)
/// into `dir`; returns the paths.
pub fn write_convergence_figure(
    result: &SweepResult,
    dir: &Path,
) -> Result<Vec<PathBuf>, ExperimentError> {
    io::create_dir(dir)?;
    let opt = |v: Option<f64>| v.map(|v| v.to_string()).unwrap_or_default();
    let mut csv =
        String::from("method,training_seed,value,iteration,env_steps,mean_return,rolling_return\n");
    for c in &result.curves {
        for r in &c.rows {
            let _ = writeln!(
                csv,
                "{},{},{},{},{},{},{}",
                c.method.name(),
                c.training_seed.map(|s| s.to_string()).unwrap_or_default(),
                c.value,
                r.iteration,
                r.env_steps,
                opt(r.mean_return),
                opt(r.rolling_return)
            );
        }
    }
    let training = dir.join(TRAINING_CSV);
    io::write_text(&training, &csv)?;
    let Some(value) = base_value(result)? else {
        return Ok(vec![training]);
    };
    let mut fig = String::from("method,iteration,env_steps,runs,mean_return,ci95_low,ci95_high\n");
    let mut series = Vec::new();
    let shaping = result.experiment.training.shaping;
    for method in CURVE_METHODS {
        let line = curve(result, method, value);
        if line.is_empty() {
            continue;
        }
        for (it, steps, i) in &line {
            let _ = writeln!(
                fig,
                "{},{it},{steps},{},{},{},{}",
                method.name(),
                i.n,
                i.mean,
                opt(Some(i.low).filter(|v| v.is_finite())),
                opt(Some(i.high).filter(|v| v.is_finite()))
            );
        }
        let seeds = line.iter().map(|c| c.2.n).max().unwrap_or(0);
        let (label, _) = curve_label(method, shaping, seeds);
        series.push(Series {
            label,
            points: line.iter().map(|c| (c.0 as f64, c.2.mean)).collect(),
            spread: if seeds > 1 {
                line.iter()
                    .map(|c| c.2.half_width())
                    .map(|w| if w.is_finite() { w } else { 0.0 })
                    .collect()
            } else {
                Vec::new()
            },
            bars: false,
            style: method.line_style(),
            color: method.color(),
        });
    }
    let fig_csv = dir.join("fig3.csv");
    io::write_text(&fig_csv, &fig)?;
    let plots = line_chart(&dir.join("fig3"), FIG3_AXES, &series)?;
    Ok([vec![training, fig_csv], plots].concat())
}

/// Draws Fig. 3 again from its CSV `csv` (what [`write_convergence_figure`]
/// wrote: `method,iteration,env_steps,runs,mean_return,ci95_low,ci95_high`)
/// into `<stem>.svg` and `<stem>.png`, for results kept without their
/// episodes; `shaping` is the training's progress weight, which the legend
/// names. Returns the paths.
pub fn redraw_convergence_figure(
    csv: &Path,
    shaping: f64,
    stem: &Path,
) -> Result<Vec<PathBuf>, ExperimentError> {
    let text = io::read_text(csv)?;
    let bad = |line: &str| ExperimentError::Invalid {
        field: "fig3 csv",
        value: line.to_string(),
        expected: "method,iteration,env_steps,runs,mean_return,ci95_low,ci95_high",
    };
    /// A method's `(iteration, mean, half-width)` points and its most runs.
    type Line = (Method, Vec<(f64, f64, f64)>, usize);
    let mut lines: Vec<Line> = Vec::new();
    for line in text.lines().skip(1).filter(|l| !l.is_empty()) {
        let cells: Vec<&str> = line.split(',').collect();
        let [name, iteration, _, runs, mean, low, high] = cells[..] else {
            return Err(bad(line));
        };
        let method = Method::from_name(name)?;
        let number = |c: &str| c.parse::<f64>().map_err(|_| bad(line));
        let runs: usize = runs.parse().map_err(|_| bad(line))?;
        let half = match (low.parse::<f64>(), high.parse::<f64>()) {
            (Ok(l), Ok(h)) => 0.5 * (h - l),
            _ => 0.0,
        };
        let point = (number(iteration)?, number(mean)?, half);
        match lines.iter_mut().find(|l| l.0 == method) {
            Some(l) => {
                l.1.push(point);
                l.2 = l.2.max(runs);
            }
            None => lines.push((method, vec![point], runs)),
        }
    }
    let series: Vec<Series> = lines
        .into_iter()
        .map(|(method, points, seeds)| {
            let (label, spread) = curve_label(method, shaping, seeds);
            Series {
                label,
                spread: if spread {
                    points.iter().map(|p| p.2).collect()
                } else {
                    Vec::new()
                },
                points: points.iter().map(|p| (p.0, p.1)).collect(),
                bars: false,
                style: method.line_style(),
                color: method.color(),
            }
        })
        .collect();
    if let Some(dir) = stem.parent() {
        io::create_dir(dir)?;
    }
    line_chart(stem, FIG3_AXES, &series)
}
