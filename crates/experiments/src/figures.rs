//! The sweep figures (Figs. 5-8): per-(method, point) means over training
//! seeds × test scenarios with 95 % confidence intervals, as CSV, SVG and PNG.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use ris_uav_env::EpisodeMetrics;
use ris_uav_stats::Interval;
use serde::{Deserialize, Serialize};

use crate::plot::{Axes, Series, line_chart, panel_chart};
use crate::record::{EpisodeRecord, MethodName};
use crate::spec::MethodSpec;
use crate::sweep::Arm;
use crate::{ExperimentError, Method, SweepResult, io};

/// A figure drawn from a sweep's episodes: the paper's Figs. 5-8 and the
/// figures of its future work (`ris-uav reproduce future`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum SweepFigure {
    /// Fig. 5: served devices versus `M`.
    Fig5,
    /// Fig. 6: served share versus `I`.
    Fig6,
    /// Fig. 7: served share versus the data size `Z`.
    Fig7,
    /// Fig. 8: energy efficiency (P2, bits/kJ) versus `M`.
    Fig8,
    /// Served devices versus the number of UAVs `U`.
    ServedVsUavs,
    /// Mean Age of Information versus `U`.
    AoiVsUavs,
    /// Mean Age of Information versus `M`.
    AoiVsElements,
    /// Served devices versus the minimum separation `d_min`.
    ServedVsSeparation,
    /// Moves the separation shield turned into hovering versus `d_min`.
    BlockedVsSeparation,
}

impl SweepFigure {
    /// The file stem: `fig5` .. `fig8` (also the sweep presets' names),
    /// `served-vs-uavs`, `aoi-vs-uavs`, `aoi-vs-elements`,
    /// `served-vs-separation`, `blocked-vs-separation`.
    pub fn name(self) -> &'static str {
        match self {
            SweepFigure::Fig5 => "fig5",
            SweepFigure::Fig6 => "fig6",
            SweepFigure::Fig7 => "fig7",
            SweepFigure::Fig8 => "fig8",
            SweepFigure::ServedVsUavs => "served-vs-uavs",
            SweepFigure::AoiVsUavs => "aoi-vs-uavs",
            SweepFigure::AoiVsElements => "aoi-vs-elements",
            SweepFigure::ServedVsSeparation => "served-vs-separation",
            SweepFigure::BlockedVsSeparation => "blocked-vs-separation",
        }
    }

    /// The plotted quantity of one episode's metrics (the blocked moves,
    /// which are the fleet's, read 0 here: see [`value`](Self::value)).
    pub fn metric(self, m: &EpisodeMetrics) -> f64 {
        match self {
            SweepFigure::Fig5 | SweepFigure::ServedVsUavs | SweepFigure::ServedVsSeparation => {
                f64::from(m.served)
            }
            SweepFigure::Fig6 | SweepFigure::Fig7 => 100.0 * m.served_share,
            SweepFigure::Fig8 => m.energy_efficiency_bits_per_kj,
            SweepFigure::AoiVsUavs | SweepFigure::AoiVsElements => m.mean_aoi_slots,
            SweepFigure::BlockedVsSeparation => 0.0,
        }
    }

    /// The plotted quantity of one record: [`metric`](Self::metric), and
    /// the fleet's blocked moves from [`EpisodeRecord::fleet`].
    pub fn value(self, r: &EpisodeRecord) -> f64 {
        match self {
            SweepFigure::BlockedVsSeparation => {
                r.fleet.as_ref().map_or(0.0, |f| f64::from(f.blocked_moves))
            }
            _ => self.metric(&r.metrics),
        }
    }

    /// Whether the figure plots a metric only a method with every metric
    /// has (the bound has only served devices).
    fn needs_every_metric(self) -> bool {
        matches!(
            self,
            SweepFigure::Fig8
                | SweepFigure::AoiVsUavs
                | SweepFigure::AoiVsElements
                | SweepFigure::BlockedVsSeparation
        )
    }

    /// Title and axis titles with units.
    pub fn axes(self) -> Axes<'static> {
        match self {
            SweepFigure::Fig5 => Axes {
                title: "Fig. 5: served devices vs RIS elements",
                x: "RIS elements M",
                y: "served devices (of I)",
                y_counts: true,
            },
            SweepFigure::Fig6 => Axes {
                title: "Fig. 6: served share vs number of devices",
                x: "devices I",
                y: "served devices (%)",
                y_counts: false,
            },
            SweepFigure::Fig7 => Axes {
                title: "Fig. 7: served share vs data size",
                x: "data size Z (bits)",
                y: "served devices (%)",
                y_counts: false,
            },
            SweepFigure::Fig8 => Axes {
                title: "Fig. 8: energy efficiency vs RIS elements",
                x: "RIS elements M",
                y: "energy efficiency (bits/kJ)",
                y_counts: false,
            },
            SweepFigure::ServedVsUavs => Axes {
                title: "Served devices vs number of UAVs",
                x: "UAVs U",
                y: "served devices (of I)",
                y_counts: true,
            },
            SweepFigure::AoiVsUavs => Axes {
                title: "Mean Age of Information vs number of UAVs",
                x: "UAVs U",
                y: "mean AoI (slots)",
                y_counts: false,
            },
            SweepFigure::AoiVsElements => Axes {
                title: "Mean Age of Information vs RIS elements",
                x: "RIS elements M",
                y: "mean AoI (slots)",
                y_counts: false,
            },
            SweepFigure::ServedVsSeparation => Axes {
                title: "Served devices vs minimum separation",
                x: "minimum separation d_min (m)",
                y: "served devices (of I)",
                y_counts: true,
            },
            SweepFigure::BlockedVsSeparation => Axes {
                title: "Blocked moves vs minimum separation",
                x: "minimum separation d_min (m)",
                y: "moves turned into hovering per episode",
                y_counts: false,
            },
        }
    }
}

/// One (method, point) of a sweep figure: the mean over training seeds ×
/// test scenarios and its 95 % confidence interval
/// ([`Interval::crossed`]: both the training seed and the scenario count as
/// chance; a method without training has only the scenarios).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointSummary {
    /// The method.
    pub method: MethodName,
    /// The swept value.
    pub value: f64,
    /// Training seeds averaged (1 for a method without training).
    pub training_seeds: usize,
    /// The mean, sd and interval of the figure's metric over the episodes.
    pub interval: Interval,
}

/// The mean of one trained (method, point, training seed) over the test
/// scenarios.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeedMean {
    /// The method.
    pub method: MethodName,
    /// The swept value.
    pub value: f64,
    /// The agent's training seed.
    pub training_seed: u64,
    /// Episodes averaged.
    pub episodes: usize,
    /// Mean of the figure's metric.
    pub mean: f64,
}

/// The figure's metric of `method` at `value`, grouped by arm (training seed,
/// in the grid's order `arms`), each group in test-seed order.
pub(crate) fn groups(
    result: &SweepResult,
    arms: &[Arm],
    figure: SweepFigure,
    method: &MethodName,
    value: f64,
) -> Vec<Vec<f64>> {
    arms.iter()
        .filter(|a| a.method == *method)
        .map(|a| {
            result
                .records
                .iter()
                .filter(|r| {
                    r.method == *method && r.training_seed == a.training_seed && r.value == value
                })
                .map(|r| figure.value(r))
                .collect::<Vec<f64>>()
        })
        .filter(|g| !g.is_empty())
        .collect()
}

/// The methods a figure plots, built-in and the user's alike (Fig. 8 and the
/// AoI and blocked-move figures leave out a method without every metric,
/// such as the bound, which has only served devices).
fn plotted(result: &SweepResult, figure: SweepFigure) -> Vec<MethodSpec> {
    result
        .methods()
        .into_iter()
        .filter(|m| !figure.needs_every_metric() || m.every_metric)
        .collect()
}

/// The figure's metric per (method, point), in method then point order.
pub fn summarise(result: &SweepResult, figure: SweepFigure) -> Vec<PointSummary> {
    let mut out = Vec::new();
    let arms = result.arms();
    for method in plotted(result, figure) {
        for &value in &result.experiment.sweep.values {
            let g = groups(result, &arms, figure, &method.name, value);
            if let Some(interval) = Interval::crossed(&g) {
                out.push(PointSummary {
                    method: method.name.clone(),
                    value,
                    training_seeds: if method.is_trained() { g.len() } else { 1 },
                    interval,
                });
            }
        }
    }
    out
}

/// The figure's metric per trained (method, point, training seed).
pub fn seed_means(result: &SweepResult, figure: SweepFigure) -> Vec<SeedMean> {
    let mut out = Vec::new();
    let arms = result.arms();
    for method in plotted(result, figure).iter().filter(|m| m.is_trained()) {
        for &value in &result.experiment.sweep.values {
            let seeds = arms.iter().filter(|a| a.method == method.name);
            for (g, arm) in groups(result, &arms, figure, &method.name, value)
                .iter()
                .zip(seeds)
            {
                out.push(SeedMean {
                    method: method.name.clone(),
                    value,
                    training_seed: arm.training_seed.unwrap_or_default(),
                    episodes: g.len(),
                    mean: g.iter().sum::<f64>() / g.len() as f64,
                });
            }
        }
    }
    out
}

/// A number for a CSV cell: empty when it is not finite (no sd or interval
/// from one value).
pub(crate) fn cell(v: f64) -> String {
    if v.is_finite() {
        v.to_string()
    } else {
        String::new()
    }
}

/// Writes `<fig>.csv` (`method,value,training_seeds,episodes,mean,sd,ci95_low,ci95_high`),
/// `<fig>-seeds.csv` (`method,value,training_seed,episodes,mean`: each DRL
/// agent's mean), `<fig>.svg` and `<fig>.png` (means with 95 % error bars)
/// into `dir`; returns the paths.
pub fn write_sweep_figure(
    result: &SweepResult,
    figure: SweepFigure,
    dir: &Path,
) -> Result<Vec<PathBuf>, ExperimentError> {
    io::create_dir(dir)?;
    let rows = summarise(result, figure);
    let mut csv = String::from("method,value,training_seeds,episodes,mean,sd,ci95_low,ci95_high\n");
    for r in &rows {
        csv.push_str(&summary_line(r));
    }
    let csv_path = dir.join(format!("{}.csv", figure.name()));
    io::write_text(&csv_path, &csv)?;
    let mut seeds = String::from("method,value,training_seed,episodes,mean\n");
    for r in seed_means(result, figure) {
        let _ = writeln!(
            seeds,
            "{},{},{},{},{}",
            r.method, r.value, r.training_seed, r.episodes, r.mean
        );
    }
    let seeds_path = dir.join(format!("{}-seeds.csv", figure.name()));
    io::write_text(&seeds_path, &seeds)?;
    let series = series_of(result, figure, &rows);
    let plots = line_chart(&dir.join(figure.name()), figure.axes(), &series)?;
    Ok([vec![csv_path, seeds_path], plots].concat())
}

/// A [`PointSummary`] as a line of a figure's CSV:
/// `method,value,training_seeds,episodes,mean,sd,ci95_low,ci95_high`.
fn summary_line(r: &PointSummary) -> String {
    let i = &r.interval;
    format!(
        "{},{},{},{},{},{},{},{}\n",
        r.method,
        r.value,
        r.training_seeds,
        i.n,
        i.mean,
        cell(i.sd),
        cell(i.low),
        cell(i.high)
    )
}

/// The lines of a figure: each plotted method's means with their 95 %
/// error bars, from the summary `rows`.
fn series_of(result: &SweepResult, figure: SweepFigure, rows: &[PointSummary]) -> Vec<Series> {
    plotted(result, figure)
        .into_iter()
        .map(|m| {
            let of: Vec<&PointSummary> = rows.iter().filter(|r| r.method == m.name).collect();
            Series {
                label: m.label,
                points: of.iter().map(|r| (r.value, r.interval.mean)).collect(),
                spread: of
                    .iter()
                    .map(|r| r.interval.half_width())
                    .map(|w| if w.is_finite() { w } else { 0.0 })
                    .collect(),
                bars: true,
                style: m.style,
                color: m.color,
            }
        })
        .filter(|s| !s.points.is_empty())
        .collect()
}

/// Writes two sweeps' `figure` side by side, on one y axis, into
/// `<stem>.csv` (`panel,method,value,training_seeds,episodes,mean,sd,ci95_low,ci95_high`,
/// the panel by its label), `<stem>.svg` and `<stem>.png`: the same
/// methods with and without the RIS, or in two channel regimes. Returns
/// the paths.
pub fn write_pair_figure(
    panels: [(&SweepResult, &str); 2],
    figure: SweepFigure,
    stem: &Path,
) -> Result<Vec<PathBuf>, ExperimentError> {
    let mut csv =
        String::from("panel,method,value,training_seeds,episodes,mean,sd,ci95_low,ci95_high\n");
    let axes = figure.axes();
    let mut drawn = Vec::new();
    for (result, label) in panels {
        let rows = summarise(result, figure);
        for r in &rows {
            let _ = write!(csv, "{label},");
            csv.push_str(&summary_line(r));
        }
        drawn.push((label, series_of(result, figure, &rows)));
    }
    let titles: Vec<String> = drawn
        .iter()
        .map(|(label, _)| format!("{}, {label}", axes.title))
        .collect();
    let charts: Vec<(Axes<'_>, Vec<Series>)> = drawn
        .into_iter()
        .zip(&titles)
        .map(|((_, series), title)| {
            (
                Axes {
                    title: title.as_str(),
                    ..axes
                },
                series,
            )
        })
        .collect();
    if let Some(dir) = stem.parent() {
        io::create_dir(dir)?;
    }
    let csv_path = stem.with_extension("csv");
    io::write_text(&csv_path, &csv)?;
    let plots = panel_chart(stem, &charts)?;
    Ok([vec![csv_path], plots].concat())
}

/// Draws `figure` again from its summary CSV `csv` (what
/// [`write_sweep_figure`] wrote: `method,value,training_seeds,episodes,mean,sd,ci95_low,ci95_high`)
/// into `<stem>.svg` and `<stem>.png`, for results kept without their
/// episodes (the published ones). Built-in methods get their label and looks;
/// another method its name as label, a solid grey line. Returns the paths.
pub fn redraw_sweep_figure(
    csv: &Path,
    figure: SweepFigure,
    stem: &Path,
) -> Result<Vec<PathBuf>, ExperimentError> {
    let text = io::read_text(csv)?;
    let mut series: Vec<Series> = Vec::new();
    let bad = |line: &str| ExperimentError::Invalid {
        field: "figure csv",
        value: line.to_string(),
        expected: "method,value,training_seeds,episodes,mean,sd,ci95_low,ci95_high",
    };
    for line in text.lines().skip(1).filter(|l| !l.is_empty()) {
        let cells: Vec<&str> = line.split(',').collect();
        let [name, value, _, _, mean, _, low, high] = cells[..] else {
            return Err(bad(line));
        };
        let number = |c: &str| c.parse::<f64>().map_err(|_| bad(line));
        let (value, mean) = (number(value)?, number(mean)?);
        let half = match (low.parse::<f64>(), high.parse::<f64>()) {
            (Ok(l), Ok(h)) => 0.5 * (h - l),
            _ => 0.0,
        };
        let spec = match Method::from_name(name) {
            Ok(m) => crate::SweepMethod::spec(&m),
            Err(_) => MethodSpec::new(name.to_string(), name.to_string()),
        };
        match series.iter_mut().find(|s| s.label == spec.label) {
            Some(s) => {
                s.points.push((value, mean));
                s.spread.push(half);
            }
            None => series.push(Series {
                label: spec.label,
                points: vec![(value, mean)],
                spread: vec![half],
                bars: true,
                style: spec.style,
                color: spec.color,
            }),
        }
    }
    if let Some(dir) = stem.parent() {
        io::create_dir(dir)?;
    }
    line_chart(stem, figure.axes(), &series)
}
