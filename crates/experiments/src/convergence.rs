//! [`ConvergenceExperiment`] (Fig. 3): the training curve of the DRL+BCD agent,
//! mean and spread over training seeds.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use rayon::prelude::*;
use ris_uav_env::PhaseMethod;
use ris_uav_scenario::ScenarioConfig;
use serde::{Deserialize, Serialize};

use crate::figures::mean_std;
use crate::plot::{Axes, LineStyle, Series, line_chart};
use crate::shard::selected;
use crate::training::train_agent;
use crate::{ExperimentError, Method, Runner, Shard, TrainingConfig, io};

/// PPO runs on one world with BCD phases, one per training seed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConvergenceExperiment {
    /// The world (the paper preset for Fig. 3).
    pub scenario: ScenarioConfig,
    /// The training budget and hyperparameters (the `ppo.seed` is replaced).
    pub training: TrainingConfig,
    /// Training seeds (the grid that shards split).
    pub seeds: Vec<u64>,
}

/// One PPO iteration of one training run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainingRow {
    /// The run's seed.
    pub seed: u64,
    /// Iteration, 1-based.
    pub iteration: u64,
    /// Environment steps so far.
    pub env_steps: u64,
    /// Mean training return of the episodes that ended in this iteration (the
    /// cumulative reward per episode: served devices plus any shaping).
    pub mean_return: Option<f64>,
    /// Mean return of the run's last 20 episodes.
    pub rolling_return: Option<f64>,
}

/// The rows of some (or all) training seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConvergenceResult {
    /// The experiment.
    pub experiment: ConvergenceExperiment,
    /// The shard computed (`None`: all seeds).
    pub shard: Option<Shard>,
    /// Rows in seed order, then iteration order.
    pub rows: Vec<TrainingRow>,
}

/// File of the rows as JSON (with the experiment).
pub const TRAINING_JSON: &str = "training.json";
/// File of the rows as CSV.
pub const TRAINING_CSV: &str = "training.csv";

impl ConvergenceExperiment {
    /// Trains the seeds of `shard` (all for `None`) in parallel.
    pub fn run(
        &self,
        shard: Option<Shard>,
        runner: &Runner,
    ) -> Result<ConvergenceResult, ExperimentError> {
        self.training.validate()?;
        self.scenario.validate()?;
        if self.seeds.is_empty() {
            return Err(ExperimentError::Invalid {
                field: "seeds",
                value: "[]".into(),
                expected: "at least one training seed",
            });
        }
        let seeds = &self.seeds[selected(shard, self.seeds.len())];
        let bar = runner.progress(seeds.len() as u64, "fig3");
        bar.set_message("training runs");
        let rows: Vec<Vec<TrainingRow>> = runner.pool()?.install(|| {
            seeds
                .par_iter()
                .map(|&seed| {
                    let t = train_agent(&self.scenario, PhaseMethod::Bcd, &self.training, seed)?;
                    bar.inc(1);
                    Ok(t.log
                        .iter()
                        .map(|s| TrainingRow {
                            seed,
                            iteration: s.iteration,
                            env_steps: s.env_steps,
                            mean_return: s.mean_return,
                            rolling_return: s.rolling_return,
                        })
                        .collect())
                })
                .collect::<Result<_, ExperimentError>>()
        })?;
        bar.finish_and_clear();
        Ok(ConvergenceResult {
            experiment: self.clone(),
            shard,
            rows: rows.into_iter().flatten().collect(),
        })
    }
}

fn opt(v: Option<f64>) -> String {
    v.map(|v| v.to_string()).unwrap_or_default()
}

impl ConvergenceResult {
    /// The rows as CSV: `seed,iteration,env_steps,mean_return,rolling_return`.
    pub fn to_csv(&self) -> String {
        let mut out = String::from("seed,iteration,env_steps,mean_return,rolling_return\n");
        for r in &self.rows {
            let _ = writeln!(
                out,
                "{},{},{},{},{}",
                r.seed,
                r.iteration,
                r.env_steps,
                opt(r.mean_return),
                opt(r.rolling_return)
            );
        }
        out
    }

    /// Writes `training.json` and `training.csv` into `dir`.
    pub fn write(&self, dir: &Path) -> Result<(), ExperimentError> {
        io::create_dir(dir)?;
        io::write_json(&dir.join(TRAINING_JSON), self)?;
        io::write_text(&dir.join(TRAINING_CSV), &self.to_csv())
    }

    /// Reads the `training.json` of `dir`.
    pub fn read(dir: &Path) -> Result<ConvergenceResult, ExperimentError> {
        io::read_json(&dir.join(TRAINING_JSON))
    }

    /// Combines shards (same experiment, every seed exactly once) into the
    /// unsharded result.
    pub fn merge(parts: Vec<ConvergenceResult>) -> Result<ConvergenceResult, ExperimentError> {
        let first = parts.first().ok_or_else(|| ExperimentError::Merge {
            reason: "no results given".into(),
        })?;
        let experiment = first.experiment.clone();
        let mut per_seed: Vec<Option<Vec<TrainingRow>>> = vec![None; experiment.seeds.len()];
        for part in parts {
            if part.experiment != experiment {
                return Err(ExperimentError::Merge {
                    reason: "the shards come from different Fig. 3 configs".into(),
                });
            }
            for r in part.rows {
                let k = experiment
                    .seeds
                    .iter()
                    .position(|&s| s == r.seed)
                    .ok_or_else(|| ExperimentError::Merge {
                        reason: format!("training seed {} is not in the experiment", r.seed),
                    })?;
                per_seed[k].get_or_insert_with(Vec::new).push(r);
            }
        }
        let mut rows = Vec::new();
        for (k, run) in per_seed.into_iter().enumerate() {
            let mut run = run.ok_or_else(|| ExperimentError::Merge {
                reason: format!("training seed {} is missing", experiment.seeds[k]),
            })?;
            run.sort_by_key(|r| r.iteration);
            if run.windows(2).any(|w| w[0].iteration == w[1].iteration) {
                return Err(ExperimentError::Merge {
                    reason: format!(
                        "training seed {} appears in two shards",
                        experiment.seeds[k]
                    ),
                });
            }
            rows.extend(run);
        }
        Ok(ConvergenceResult {
            experiment,
            shard: None,
            rows,
        })
    }

    /// Per iteration: `(iteration, env_steps, runs, mean, std)` of the mean
    /// training return over the seeds that finished an episode in it.
    pub fn curve(&self) -> Vec<(u64, u64, usize, f64, f64)> {
        let last = self.rows.iter().map(|r| r.iteration).max().unwrap_or(0);
        (1..=last)
            .filter_map(|it| {
                let at: Vec<&TrainingRow> =
                    self.rows.iter().filter(|r| r.iteration == it).collect();
                let returns: Vec<f64> = at.iter().filter_map(|r| r.mean_return).collect();
                let steps = at.first()?.env_steps;
                (!returns.is_empty()).then(|| {
                    let (m, s) = mean_std(&returns);
                    (it, steps, returns.len(), m, s)
                })
            })
            .collect()
    }

    /// Writes `fig3.csv` (`iteration,env_steps,runs,mean_return,std_return`) and
    /// `fig3.svg` and `fig3.png` (mean with a ±1 std band) into `dir`.
    pub fn write_figure(&self, dir: &Path) -> Result<Vec<PathBuf>, ExperimentError> {
        io::create_dir(dir)?;
        let curve = self.curve();
        let mut csv = String::from("iteration,env_steps,runs,mean_return,std_return\n");
        for (it, steps, runs, m, s) in &curve {
            let _ = writeln!(csv, "{it},{steps},{runs},{m},{s}");
        }
        let csv_path = dir.join("fig3.csv");
        io::write_text(&csv_path, &csv)?;
        let series = Series {
            label: format!(
                "DRL + BCD, mean ± std over {} training seeds",
                self.experiment.seeds.len()
            ),
            points: curve.iter().map(|c| (c.0 as f64, c.3)).collect(),
            spread: curve.iter().map(|c| c.4).collect(),
            style: LineStyle::Solid,
            color: Method::DrlBcd.color(),
        };
        let y = if self.experiment.training.shaping > 0.0 {
            "cumulative training reward per episode (served + shaping)"
        } else {
            "cumulative reward per episode (served devices)"
        };
        let plots = line_chart(
            &dir.join("fig3"),
            Axes {
                title: "Fig. 3: DRL agent convergence",
                x: "PPO iteration",
                y,
                y_counts: false,
            },
            &[series],
        )?;
        Ok([vec![csv_path], plots].concat())
    }
}
