//! The sweep figures (Figs. 5-8): per-(method, point) means over the test
//! scenarios, as CSV and SVG.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use ris_uav_env::EpisodeMetrics;
use serde::{Deserialize, Serialize};

use crate::plot::{Axes, Series, line_chart};
use crate::{ExperimentError, Method, SweepResult, io};

/// A figure drawn from a sweep's episodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SweepFigure {
    /// Fig. 5: served devices versus `M`.
    Fig5,
    /// Fig. 6: served share versus `I`.
    Fig6,
    /// Fig. 7: served share versus the data size `Z`.
    Fig7,
    /// Fig. 8: energy efficiency (P2, bits/kJ) versus `M`.
    Fig8,
}

impl SweepFigure {
    /// `fig5` .. `fig8`: the file stem and the sweep preset's name.
    pub fn name(self) -> &'static str {
        match self {
            SweepFigure::Fig5 => "fig5",
            SweepFigure::Fig6 => "fig6",
            SweepFigure::Fig7 => "fig7",
            SweepFigure::Fig8 => "fig8",
        }
    }

    /// The plotted quantity of one episode.
    pub fn metric(self, m: &EpisodeMetrics) -> f64 {
        match self {
            SweepFigure::Fig5 => f64::from(m.served),
            SweepFigure::Fig6 | SweepFigure::Fig7 => 100.0 * m.served_share,
            SweepFigure::Fig8 => m.energy_efficiency_bits_per_kj,
        }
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
        }
    }
}

/// Mean and sample standard deviation of one (method, point).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PointSummary {
    /// The method.
    pub method: Method,
    /// The swept value.
    pub value: f64,
    /// Episodes averaged.
    pub episodes: usize,
    /// Mean of the figure's metric.
    pub mean: f64,
    /// Sample standard deviation (0 for one episode).
    pub std: f64,
}

/// Mean and sample standard deviation of `values`.
pub fn mean_std(values: &[f64]) -> (f64, f64) {
    let n = values.len();
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    let var = if n > 1 {
        values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64
    } else {
        0.0
    };
    (mean, var.sqrt())
}

/// The figure's metric per (method, point), in method then point order.
pub fn summarise(result: &SweepResult, figure: SweepFigure) -> Vec<PointSummary> {
    let e = &result.experiment;
    let mut out = Vec::new();
    for &method in &e.methods {
        if figure == SweepFigure::Fig8 && !method.has_every_metric() {
            continue;
        }
        for &value in &e.sweep.values {
            let values: Vec<f64> = result
                .records
                .iter()
                .filter(|r| r.method == method && r.value == value)
                .map(|r| figure.metric(&r.metrics))
                .collect();
            if values.is_empty() {
                continue;
            }
            let (mean, std) = mean_std(&values);
            out.push(PointSummary {
                method,
                value,
                episodes: values.len(),
                mean,
                std,
            });
        }
    }
    out
}

/// Writes `<fig>.csv` (`method,value,episodes,mean,std`), `<fig>.svg` and
/// `<fig>.png` into `dir`; returns the three paths.
pub fn write_sweep_figure(
    result: &SweepResult,
    figure: SweepFigure,
    dir: &Path,
) -> Result<Vec<PathBuf>, ExperimentError> {
    io::create_dir(dir)?;
    let rows = summarise(result, figure);
    let mut csv = String::from("method,value,episodes,mean,std\n");
    for r in &rows {
        let _ = writeln!(
            csv,
            "{},{},{},{},{}",
            r.method.name(),
            r.value,
            r.episodes,
            r.mean,
            r.std
        );
    }
    let csv_path = dir.join(format!("{}.csv", figure.name()));
    io::write_text(&csv_path, &csv)?;
    let series: Vec<Series> = result
        .experiment
        .methods
        .iter()
        .map(|&m| Series {
            label: m.label().to_string(),
            points: rows
                .iter()
                .filter(|r| r.method == m)
                .map(|r| (r.value, r.mean))
                .collect(),
            spread: Vec::new(),
            style: m.line_style(),
            color: m.color(),
        })
        .filter(|s| !s.points.is_empty())
        .collect();
    let plots = line_chart(&dir.join(figure.name()), figure.axes(), &series)?;
    Ok([vec![csv_path], plots].concat())
}
